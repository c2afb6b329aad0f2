#include "report.h"

#include "aamrt/avatar_stream.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace aam {

Vec cumulativeShare(const Vec& all_variances)
{
    Vec out(all_variances.size());
    double total = all_variances.sum(), sum = 0;
    for (Eigen::Index k = 0; k < all_variances.size(); ++k) {
        sum += all_variances[k];
        out[k] = total > 0 ? sum / total : 0;
    }
    return out;
}

namespace {

std::vector<double> toList(const Vec& v)
{
    return std::vector<double>(v.data(), v.data() + v.size());
}

std::vector<std::vector<double>> toRows(const Mat& m)
{
    std::vector<std::vector<double>> rows;
    for (Eigen::Index r = 0; r < m.rows(); ++r)
        rows.push_back(toList(m.row(r).transpose()));
    return rows;
}

nlohmann::json modesJson(const LinearModel& m)
{
    Vec sd = m.all_variances.array().sqrt();
    return {{"modes_kept", m.modes()},
            {"modes_found", m.all_variances.size()},
            {"variance_explained", m.modes() ? cumulativeShare(m.all_variances)[m.modes() - 1] : 0.0},
            {"total_variance", m.all_variances.sum()},
            {"sd", toList(sd)},
            {"cumulative_variance", toList(cumulativeShare(m.all_variances))}};
}

std::string modeTable(const std::string& title, const std::string& unit, const LinearModel& m)
{
    std::ostringstream out;
    Vec cum = cumulativeShare(m.all_variances);
    out << title << " (" << m.modes() << " of " << m.all_variances.size() << " modes kept";
    char buf[128];
    if (m.modes()) {
        std::snprintf(buf, sizeof buf, ", %.2f%% of the variance", 100 * cum[m.modes() - 1]);
        out << buf;
    }
    out << ")\n";
    std::snprintf(buf, sizeof buf, "  %4s  %14s  %12s\n", "mode", ("sd (" + unit + ")").c_str(), "cumulative");
    out << buf;
    for (Eigen::Index k = 0; k < m.all_variances.size(); ++k) {
        std::snprintf(buf, sizeof buf, "  %4d  %14.5g  %11.2f%%%s\n", int(k + 1), std::sqrt(m.all_variances[k]),
                      100 * cum[k], k < m.modes() ? "" : "  (not kept)");
        out << buf;
        if (k >= m.modes() + 2 && k + 1 < m.all_variances.size()) {
            out << "  ...\n";
            break;
        }
    }
    return out.str();
}

const char* samplingName(const AamModel& model)
{
    return model.frame.sampling == Sampling::Dense ? "dense" : "subdivide";
}

}  // namespace

std::uint32_t streamFingerprint(const AamModel& model)
{
    const Vec sd = model.appearanceSd();
    std::vector<float> mode_sd(sd.data(), sd.data() + sd.size());
    return aamrt::modelFingerprint(mode_sd.data(), int(mode_sd.size()));
}

std::string hex8(std::uint32_t value)
{
    char text[9];
    std::snprintf(text, sizeof text, "%08x", unsigned(value));
    return text;
}

// Below this the views barely turn and do not pin the depth (docs/pose3d.md: cap12_edit).
constexpr double kLooseDepthCondition = 0.05;

nlohmann::json shape3dJson(const Shape3dModel& s)
{
    if (s.empty())
        return nullptr;
    nlohmann::json sources = nlohmann::json::array();
    for (const Shape3dSource& source : s.sources)
        sources.push_back({{"name", source.name}, {"views", source.views}, {"reprojection_px", source.rms_px}});
    return {{"version", Shape3dModel::kVersion},
            {"points", s.pointCount()},
            {"depth_over_width", s.depthOverWidth()},
            {"modes", s.modeCount()},
            {"mode_sd_px", toList(s.mode_sd)},  // of unit-norm modes' weights
            {"reprojection_px", s.rms_px},
            {"rigid_reprojection_px", s.rigid_rms_px},
            {"depth_condition", s.depth_condition},
            {"symmetric", s.symmetric},
            {"views", s.viewCount()},
            {"fit_weight", s.fit_weight},
            {"mirror_yaw_deg", s.mirror_yaw_deg < 0 ? nlohmann::json() : nlohmann::json(s.mirror_yaw_deg)},
            {"mirror_roll_deg", s.mirror_roll_deg < 0 ? nlohmann::json() : nlohmann::json(s.mirror_roll_deg)},
            {"c_per_degree", s.c_per_degree.size() ? nlohmann::json(toRows(s.c_per_degree)) : nlohmann::json()},
            {"sources", sources}};
}

std::string shape3dSummary(const Shape3dModel& s)
{
    if (s.empty())
        return "";
    std::ostringstream out;
    char buf[256];
    std::snprintf(buf, sizeof buf, "  3D shape (section version %d): depth %.2f of the width, %d non-rigid modes",
                  Shape3dModel::kVersion, s.depthOverWidth(), s.modeCount());
    out << buf;
    // A mode has unit norm over all the points: its sd over sqrt(n) is how far 1 sd moves a point.
    if (s.modeCount() > 0) {
        out << " (1 sd moves a point";
        for (Eigen::Index k = 0; k < s.mode_sd.size(); ++k) {
            std::snprintf(buf, sizeof buf, " %.2f", s.mode_sd[k] / std::sqrt(double(s.pointCount())));
            out << buf;
        }
        out << " px rms)";
    }
    out << ", mean " << (s.symmetric ? "held left-right symmetric" : "not symmetric (the views did not take it)")
        << "\n";
    std::snprintf(buf, sizeof buf,
                  "    reprojection %.2f px (rigid %.2f px; reference-frame pixels), depth condition %.3f%s\n", s.rms_px,
                  s.rigid_rms_px, s.depth_condition,
                  s.depth_condition < kLooseDepthCondition ? " (little turn in the views: the depth is loose)" : "");
    out << buf << "    from " << s.viewCount() << " views:";
    for (std::size_t i = 0; i < s.sources.size(); ++i) {
        // The name apart: a landmark file's path may be longer than the buffer.
        std::snprintf(buf, sizeof buf, " (%d, %.2f px)", s.sources[i].views, s.sources[i].rms_px);
        out << (i ? ", " : " ") << s.sources[i].name << buf;
    }
    out << "\n";
    if (s.mirror_yaw_deg >= 0) {
        std::snprintf(buf, sizeof buf, "    its views mirrored turn and roll the other way within %.2f and %.2f degrees%s\n",
                      s.mirror_yaw_deg, s.mirror_roll_deg,
                      s.mirror_yaw_deg > Shape3dModel::kLooseMirrorDegrees
                          ? " (more than 3: the face frame is loose, its yaw 0 not quite straight on; views that turn "
                            "more pin it, e.g. --3d-from a tracked video)"
                          : "");
        out << buf;
    }
    if (s.fit_weight > 0)
        out << "    its fits keep the 2D shape near the 3D shape's projections (the 2D+3D constraint, weight "
            << s.fit_weight << "; --shape3d-weight 0 turns it off)\n";
    else
        out << "    its fits leave the 2D+3D constraint off unless asked (--shape3d-weight K)\n";
    if (s.c_per_degree.size() > 0) {
        // How far c moves with a 10-degree turn: what leaves it as the turn.
        std::snprintf(buf, sizeof buf,
                      "    the expression apart from the pose: c's change with the head's angles learnt (10 degrees of "
                      "yaw, pitch, roll move c by %.1f, %.1f, %.1f in c's units)\n",
                      10 * s.c_per_degree.col(0).norm(), 10 * s.c_per_degree.col(1).norm(), 10 * s.c_per_degree.col(2).norm());
        out << buf;
    } else {
        out << "    c's change with the head's angles not learnt (trained before it was: aam-track --frontal-c refuses)\n";
    }
    return out.str();
}

nlohmann::json modelSummaryJson(const AamModel& model)
{
    return {{"format_version", AamModel::kFormatVersion},
            {"channels", model.channels},
            {"color", model.channels == 3},
            {"points", model.pointCount()},
            {"triangles", model.frame.triangles.size()},
            {"sampling", samplingName(model)},
            {"subdivisions", model.frame.subdivisions},
            {"samples", model.sampleCount()},
            {"reference_frame", {{"width", model.frame.width}, {"height", model.frame.height}}},
            {"shape_modes", model.shape.modes()},
            {"texture_modes", model.texture.modes()},
            {"appearance_modes", model.appearanceModes()},
            {"shape_weight", model.shape_weight},
            {"alpha", model.alpha},
            {"beta", model.beta},
            {"appearance_sd", toList(model.appearanceSd())},
            {"fingerprint", hex8(streamFingerprint(model))},
            {"training_images", model.training_params.size()},
            {"expressions", [&] {
                 std::vector<std::string> names;
                 for (const auto& e : model.expressions)
                     names.push_back(e.name);
                 return names;
             }()},
            {"shape3d", shape3dJson(model.shape3d)}};
}

std::string modelSummary(const AamModel& model)
{
    std::ostringstream out;
    out << "aam model, format version " << AamModel::kFormatVersion << "\n"
        << "  " << (model.channels == 3 ? "colour (RGB)" : "grey-level") << ", " << model.pointCount()
        << " landmarks, " << model.frame.triangles.size() << " triangles\n"
        << "  reference frame " << model.frame.width << "x" << model.frame.height << ", " << samplingName(model)
        << " sampling";
    if (model.frame.sampling == Sampling::Subdivide)
        out << " (" << model.frame.subdivisions << " rounds)";
    out << ", " << model.sampleCount() << " sample points\n"
        << "  modes: shape " << model.shape.modes() << ", texture " << model.texture.modes() << ", appearance "
        << model.appearanceModes() << " (shape weight r = " << model.shape_weight << ")\n"
        << "  photometric de-normalisation: alpha " << model.alpha << ", beta " << model.beta << "\n"
        << "  trained on " << model.training_params.size() << " photos; " << model.expressions.size()
        << " named expressions";
    for (const auto& e : model.expressions)
        out << " " << e.name;
    out << "\n  fingerprint " << hex8(streamFingerprint(model)) << " (its avatar streams and exported .aamq carry it)";
    out << "\n  appearance sd:";
    Vec sd = model.appearanceSd();
    for (Eigen::Index k = 0; k < sd.size(); ++k)
        out << " " << sd[k];
    out << "\n";
    out << (model.shape3d.empty() ? "  no 3D shape (aam train --3d)\n" : shape3dSummary(model.shape3d));
    return out.str();
}

nlohmann::json reportJson(const AamModel& model, const TrainOptions& options, const TrainReport& report)
{
    nlohmann::json timings = nlohmann::json::object();
    double total = 0;
    for (const auto& t : report.timings) {
        timings[t.stage] = t.seconds;
        total += t.seconds;
    }
    timings["total"] = total;
    return {{"model", modelSummaryJson(model)},
            {"images", report.images},
            {"face_width", options.face_width},
            {"procrustes",
             {{"iterations", report.procrustes_iterations},
              {"converged", report.procrustes_converged},
              {"tolerance", options.procrustes_tolerance},
              {"residual_px", report.procrustes_residual}}},
            {"photometric",
             {{"iterations", report.photometric_iterations},
              {"converged", report.photometric_converged},
              {"tolerance", options.photometric_tolerance},
              {"last_change", report.photometric_change}}},
            {"shape", modesJson(model.shape)},
            {"texture", modesJson(model.texture)},
            {"appearance", modesJson(model.appearance)},
            {"timings_s", timings}};
}

std::string reportTable(const AamModel& model, const TrainReport& report)
{
    std::ostringstream out;
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "%d photos, %d points, %d triangles; %d sample points (%s)\n"
                  "Procrustes: %d iterations, %s, residual %.3f px (reference frame)\n"
                  "Photometric normalisation: %d iterations, %s\n\n",
                  report.images, report.points, report.triangles, report.samples, samplingName(model),
                  report.procrustes_iterations, report.procrustes_converged ? "converged" : "NOT converged",
                  report.procrustes_residual, report.photometric_iterations,
                  report.photometric_converged ? "converged" : "NOT converged");
    out << buf;
    out << modeTable("Shape modes (Table 1)", "px", model.shape) << "\n";
    out << modeTable("Texture modes (Table 2)", "norm.", model.texture) << "\n";
    out << modeTable("Appearance modes (Table 3)", "norm.", model.appearance) << "\n";
    double total = 0;
    out << "Timings:";
    for (const auto& t : report.timings) {
        std::snprintf(buf, sizeof buf, " %s %.2f s;", t.stage.c_str(), t.seconds);
        out << buf;
        total += t.seconds;
    }
    std::snprintf(buf, sizeof buf, " total %.2f s\n", total);
    out << buf;
    return out.str();
}

}  // namespace aam
