// aam inspect MODEL [--json]: a trainer's .aam or an exported .aamq, told apart by their first bytes.
#include "commands.h"

#include "aamrt/avatar_stream.h"
#include "aamrt/format.h"
#include "aamrt/model.h"
#include "aamrt/renderer.h"
#include "error.h"
#include "file_io.h"
#include "report.h"
#include "aamq_file.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace {

bool isExportedModel(const std::string& path)
{
    const std::vector<std::uint8_t> head = aam::readFileBytes(path, sizeof aamrt::format::kMagic);
    return head.size() == sizeof aamrt::format::kMagic &&
           std::memcmp(head.data(), aamrt::format::kMagic, head.size()) == 0;
}

std::vector<std::string> expressionNames(const aamrt::Model& model)
{
    std::vector<std::string> names;
    for (int e = 0; e < model.expressionCount(); ++e)
        names.push_back(model.expressionName(e));
    return names;
}

std::vector<float> modeSds(const aamrt::Model& model)
{
    std::vector<float> sd;
    for (int j = 0; j < model.modeCount(); ++j)
        sd.push_back(model.modeSd(j));
    return sd;
}

// The head pose the training faces stand at (degrees), for a file with HEAD_3D; null without.
nlohmann::json headJson(const aamrt::Model& m)
{
    if (!m.hasHead3d())
        return nullptr;
    const aamrt::HeadPose head = aamrt::referenceHeadPose(m);
    constexpr double kDegrees = 180.0 / 3.14159265358979323846;
    return {{"reference_yaw", head.yaw * kDegrees}, {"reference_pitch", head.pitch * kDegrees},
            {"reference_roll", head.roll * kDegrees}};
}

nlohmann::json exportedSummaryJson(const aamrt::Model& m)
{
    return {{"kind", "aamq"},
            {"channels", m.channels()},
            {"color", m.channels() == 3},
            {"points", m.pointCount()},
            {"triangles", m.triangleCount()},
            {"sampling", m.subdivided() ? "subdivide" : "dense"},
            {"samples", m.sampleCount()},
            {"reference_frame", {{"width", m.referenceWidth()}, {"height", m.referenceHeight()}}},
            {"appearance_modes", m.modeCount()},
            {"bits", {{"shape_basis", m.shapeBasisBits()}, {"texture_basis", m.textureBasisBits()},
                      {"texture_mean", m.textureMeanBits()}}},
            {"file_bytes", m.fileBytes()},
            {"appearance_sd", modeSds(m)},
            {"fingerprint", aam::hex8(aamrt::modelFingerprint(m))},
            {"expressions", expressionNames(m)},
            {"head3d", headJson(m)},
            {"c_by_angles", m.hasCByAngles()}};
}

std::string exportedSummary(const aamrt::Model& m)
{
    std::ostringstream out;
    out << "exported device model (.aamq), format version " << aamrt::format::kVersion << ", " << m.fileBytes()
        << " bytes\n"
        << "  " << (m.channels() == 3 ? "colour (RGB)" : "grey-level") << ", " << m.pointCount() << " landmarks, "
        << m.triangleCount() << " triangles\n"
        << "  reference frame " << m.referenceWidth() << "x" << m.referenceHeight() << ", "
        << (m.subdivided() ? "subdivide" : "dense") << " sampling, " << m.sampleCount() << " sample points\n"
        << "  appearance modes " << m.modeCount() << "; bits: shape basis " << m.shapeBasisBits() << ", texture basis "
        << m.textureBasisBits() << ", texture mean " << m.textureMeanBits() << "\n"
        << "  " << m.expressionCount() << " named expressions";
    for (const std::string& name : expressionNames(m))
        out << " " << name;
    if (const nlohmann::json head = headJson(m); !head.is_null()) {
        char line[160];
        std::snprintf(line, sizeof line,
                      "\n  head pose: HEAD_3D (the board turns the head); the training faces stand at yaw %.1f, "
                      "pitch %.1f, roll %.1f degrees",
                      head["reference_yaw"].get<double>(), head["reference_pitch"].get<double>(),
                      head["reference_roll"].get<double>());
        out << line;
        out << (m.hasCByAngles() ? "\n  the expression apart from the pose: C_BY_ANGLES (c's change with the head's angles: "
                                   "the board puts the turn back into an expression sent apart)"
                                 : "\n  the expression apart from the pose: not in the file");
    } else {
        out << "\n  head pose: none (drawn in 2D)";
    }
    out << "\n  fingerprint " << aam::hex8(aamrt::modelFingerprint(m)) << "\n  appearance sd:";
    for (float sd : modeSds(m))
        out << " " << sd;
    out << "\n";
    return out.str();
}

int inspectExported(const std::string& path, bool json)
{
    aamrt::host::HostedModel hosted;
    if (!aamrt::host::loadAamqFile("aam inspect", path.c_str(), aamrt::host::HostedUse::Decode, hosted))
        return 1;
    const aamrt::Model& model = hosted.model;
    std::cout << (json ? exportedSummaryJson(model).dump(2) + "\n" : exportedSummary(model));
    return 0;
}

int inspectTrained(const std::string& path, bool json)
{
    const aam::AamModel model = aam::loadModel(path);
    if (json) {
        nlohmann::json j = aam::modelSummaryJson(model);
        j["kind"] = "aam";
        std::cout << j.dump(2) << "\n";
    } else {
        std::cout << aam::modelSummary(model);
    }
    return 0;
}

aam::cli::CommandSetup inspectSetup = [](CLI::App& app) {
    auto path = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    app.add_option("model", *path, "model file: the trainer's .aam or an exported .aamq")->required();
    app.add_flag("--json", *json, "print a JSON object");
    return [path, json] {
        // A folder is left to loadModel, which names it.
        std::error_code ec;
        if (!std::filesystem::is_directory(*path, ec) && isExportedModel(*path))
            return inspectExported(*path, *json);
        return inspectTrained(*path, *json);
    };
};

AAM_COMMAND(20, "inspect", "summarise a model file (.aam or exported .aamq)", inspectSetup);

}  // namespace
