// Conformance of the fixed-point runtime with the float reference renderer (renderFloat) on
// models trained from the bundled Cootes photos: grey and colour, dense and subdivided sampling,
// at 240x240 and 160x120, over the +-3 sd sweep of every mode and every training photo's c.
// Desktop only (needs the trainer).
#include "aam_model.h"
#include "aamrt/model.h"
#include "aamrt/renderer.h"
#include "dataset.h"
#include "exporter.h"
#include "float_renderer.h"
#include "synthetic_model.h"
#include "trainer.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <unistd.h>
#include <map>

namespace {

const aam::AamModel& trained(bool color, aam::Sampling sampling)
{
    static std::map<std::pair<bool, int>, aam::AamModel> cache;
    const auto key = std::pair{color, int(sampling)};
    auto it = cache.find(key);
    if (it == cache.end()) {
        static const auto images = aam::readDataset({std::string(AAM_DATA_DIR) + "/cootes/train"}, true);
        aam::TrainOptions options;
        options.color = color;
        options.sampling = sampling;
        options.mesh_path = std::string(AAM_DATA_DIR) + "/cootes/triangles.txt";
        aam::TrainReport report;
        it = cache.emplace(key, aam::train(images, options, report)).first;
    }
    return it->second;
}

std::string describe(bool color, aam::Sampling sampling)
{
    return std::string(color ? "colour" : "grey") + (sampling == aam::Sampling::Dense ? " dense" : " subdivided");
}

}  // namespace

TEST_CASE("runtime renders match the float renderer at >= 40 dB over the sweep and the training c",
          "[runtime][conformance]")
{
    for (bool color : {false, true})
        for (aam::Sampling sampling : {aam::Sampling::Dense, aam::Sampling::Subdivide}) {
            const aam::AamModel& model = trained(color, sampling);
            const auto bytes = aam::exportAamq(model);
            for (auto [w, h] : {std::pair{240, 240}, std::pair{160, 120}}) {
                const aam::QuantizationReport r = aam::measureQuantization(model, bytes, w, h);
                INFO(describe(color, sampling) << " at " << w << "x" << h << ": worst " << r.worst << " "
                                               << r.min_psnr_db << " dB, mean " << r.mean_psnr_db << " dB");
                CHECK(r.cases.size() == 1 + 6 * std::size_t(model.appearanceModes()) + model.training_params.size());
                CHECK(model.training_params.size() == 18);
                CHECK(r.min_psnr_db >= 40.0);
                WARN(describe(color, sampling) << " " << w << "x" << h << ": min " << r.min_psnr_db << " dB ("
                                               << r.worst << "), mean " << r.mean_psnr_db << " dB");
            }
        }
}

TEST_CASE("16-bit texture codes are closer to the float render than 8-bit ones", "[runtime][conformance]")
{
    const aam::AamModel& model = trained(true, aam::Sampling::Dense);
    aam::ExportOptions wide;
    wide.texture_bits = 16;
    wide.mean_bits = 16;
    const auto narrow_report = aam::measureQuantization(model, aam::exportAamq(model), 240, 240, {-3, 3}, false);
    const auto wide_report = aam::measureQuantization(model, aam::exportAamq(model, wide), 240, 240, {-3, 3}, false);
    CHECK(wide_report.mean_psnr_db > narrow_report.mean_psnr_db);
    CHECK(wide_report.min_psnr_db >= 40.0);
}

TEST_CASE("the exported model is at most a third of the float model file", "[runtime][conformance]")
{
    const auto dir = std::filesystem::temp_directory_path() / ("aam-conformance-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    // Subdivided models too: their blend tables (runs, a triangle table, 6-byte entries since
    // format version 2) are what decides their share.
    for (bool color : {false, true})
        for (aam::Sampling sampling : {aam::Sampling::Dense, aam::Sampling::Subdivide}) {
            const aam::AamModel& model = trained(color, sampling);
            const auto path = (dir / "model.aam").string();
            aam::saveModel(path, model);
            const auto float_bytes = std::filesystem::file_size(path);
            const auto bytes = aam::exportAamq(model);
            INFO(describe(color, sampling) << ": " << bytes.size() << " vs " << float_bytes << " bytes");
            CHECK(bytes.size() * 3 <= float_bytes);
            // And the loaded model carries the float model's dimensions and expressions.
            aamtest::AlignedBytes aligned(bytes);
            aamrt::Model q;
            REQUIRE(q.load(aligned.data.get(), aligned.size) == aamrt::Status::Ok);
            CHECK(q.modeCount() == model.appearanceModes());
            CHECK(q.sampleCount() == model.sampleCount());
            CHECK(q.channels() == model.channels);
            CHECK(q.expressionCount() == int(model.expressions.size()));
            for (int j = 0; j < q.modeCount(); ++j)
                CHECK(q.modeSd(j) == Approx(model.appearanceSd()[j]).epsilon(1e-6));
        }
    std::filesystem::remove_all(dir);
}

TEST_CASE("expressions travel into the .aamq by name", "[runtime][conformance]")
{
    aam::AamModel model = trained(false, aam::Sampling::Dense);
    aam::Vec smile = aam::Vec::Zero(model.appearanceModes());
    smile[0] = 1.25 * model.appearanceSd()[0];
    model.expressions.push_back({"smile", smile});
    model.expressions.push_back({"a-name-that-is-exactly-31-bytes", aam::Vec::Zero(model.appearanceModes())});
    const auto bytes = aam::exportAamq(model);
    aamtest::AlignedBytes aligned(bytes);
    aamrt::Model q;
    REQUIRE(q.load(aligned.data.get(), aligned.size) == aamrt::Status::Ok);
    REQUIRE(q.findExpression("smile") == 0);
    std::vector<float> c(std::size_t(q.modeCount()));
    REQUIRE(q.expressionParams(0, c.data()));
    CHECK(c[0] == Approx(smile[0]));
    CHECK(q.findExpression("a-name-that-is-exactly-31-bytes") == 1);
    model.expressions.push_back({"a-name-that-is-thirty-two-bytes", aam::Vec::Zero(model.appearanceModes())});
    model.expressions.back().name += "!";
    CHECK_THROWS_WITH(aam::exportAamq(model), Catch::Contains("must be 1 to 31 bytes"));
    model.expressions.pop_back();
    aam::ExportOptions bad;
    bad.texture_bits = 12;
    CHECK_THROWS_WITH(aam::exportAamq(model, bad), Catch::Contains("8 or 16"));
}
