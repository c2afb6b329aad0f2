#include "exporter.h"

#include "aamq_writer.h"
#include "aamrt/model.h"
#include "aamrt/format.h"
#include "aamq_file.h"
#include "aamrt/renderer.h"
#include "error.h"
#include "float_renderer.h"
#include "expression_apart.h"
#include "head_depth.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>

namespace aam {

namespace {

void requireBits(const char* what, int bits)
{
    if (bits != 8 && bits != 16)
        fail(std::string("export: ") + what + " must be 8 or 16 bits, not " + std::to_string(bits));
}

// Q15 weights summing exactly to 32768 (the largest absorbs the rounding).
std::array<std::uint16_t, 3> q15(const std::array<double, 3>& w)
{
    std::array<int, 3> q{};
    int sum = 0, largest = 0;
    for (int k = 0; k < 3; ++k) {
        q[std::size_t(k)] = int(std::lround(std::clamp(w[std::size_t(k)], 0.0, 1.0) * 32768.0));
        sum += q[std::size_t(k)];
        if (w[std::size_t(k)] > w[std::size_t(largest)])
            largest = k;
    }
    q[std::size_t(largest)] += 32768 - sum;
    return {std::uint16_t(q[0]), std::uint16_t(q[1]), std::uint16_t(q[2])};
}

// Pixels that differ between renders on two backgrounds are background, not face.
cv::Mat faceMask(const cv::Mat& on_black, const cv::Mat& on_white)
{
    cv::Mat diff;
    cv::absdiff(on_black, on_white, diff);
    cv::Mat mask(diff.rows, diff.cols, CV_8UC1);
    for (int y = 0; y < diff.rows; ++y)
        for (int x = 0; x < diff.cols; ++x) {
            const std::uint8_t* d = diff.ptr<std::uint8_t>(y) + x * diff.channels();
            bool background = true;
            for (int c = 0; c < diff.channels(); ++c)
                background = background && d[c] == 255;
            mask.at<std::uint8_t>(y, x) = background ? 0 : 255;
        }
    return mask;
}

// C_BY_ANGLES's floats (format.h): J per radian, mode-major (the float model keeps it per degree).
std::vector<float> cByAnglesSection(const AamModel& model)
{
    constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;
    const Mat& j = model.shape3d.c_per_degree;
    std::vector<float> out;
    for (Eigen::Index mode = 0; mode < j.rows(); ++mode)
        for (Eigen::Index angle = 0; angle < 3; ++angle)
            out.push_back(float(j(mode, angle) * kDegreesPerRadian));
    return out;
}

// HEAD_3D's floats (format.h): the rotation row-major, the pivot, zeros, the depths.
std::vector<float> head3dSection(const pose3d::HeadDepth& d)
{
    std::vector<float> v(aamrt::format::kHead3dHeaderFloats, 0.0f);
    for (int r = 0; r < 3; ++r)
        for (int col = 0; col < 3; ++col)
            v[std::size_t(3 * r + col)] = float(d.rotation(r, col));
    v[9] = float(d.pivot);
    for (Eigen::Index i = 0; i < d.mean.size(); ++i)
        v.push_back(float(d.mean[i]));
    for (Eigen::Index mode = 0; mode < d.per_sd.cols(); ++mode)
        for (Eigen::Index i = 0; i < d.per_sd.rows(); ++i)
            v.push_back(float(d.per_sd(i, mode)));
    return v;
}

}  // namespace

std::vector<std::uint8_t> exportAamq(const AamModel& model, const ExportOptions& options, ExportSummary* summary)
{
    if (options.shape_bits != 8 && options.shape_bits != 16 && options.shape_bits != 32)
        fail("export: --shape-bits must be 8, 16 or 32, not " + std::to_string(options.shape_bits));
    requireBits("--texture-bits", options.texture_bits);
    requireBits("--mean-bits", options.mean_bits);
    const ReferenceFrame& f = model.frame;
    const int m = model.appearanceModes(), n = model.pointCount(), ch = model.channels;
    if (m < 1)
        fail("export: the model has no appearance modes");
    if (f.width < 1 || f.height < 1 || f.width > 4096 || f.height > 4096)
        fail("export: reference frame " + std::to_string(f.width) + "x" + std::to_string(f.height) +
             " is outside 1..4096 pixels");
    if (n >= 65536)
        fail("export: more than 65535 points");
    const Vec sd = model.appearanceSd();
    for (int j = 0; j < m; ++j)
        if (!(sd[j] > 0 && std::isfinite(sd[j])))
            fail("export: appearance mode " + std::to_string(j) + " has standard deviation " + std::to_string(sd[j]));

    aamq::Content c;
    c.channels = ch;
    c.points = n;
    c.modes = m;
    c.samples = model.sampleCount();
    c.ref_width = f.width;
    c.ref_height = f.height;
    c.subdivided = f.sampling == Sampling::Subdivide;
    c.shape_bits = options.shape_bits;
    c.texture_bits = options.texture_bits;
    c.mean_bits = options.mean_bits;
    for (int j = 0; j < m; ++j)
        c.mode_sd.push_back(float(sd[j]));

    // Shape: x = mean + A_s c = mean + sum_j (A_s[:, j] sd_j) u_j with u = c / sd.
    const Mat shape_per_sd = model.shapeFromC() * sd.asDiagonal();
    aamq::quantizeColumns(shape_per_sd.data(), int(shape_per_sd.rows()), m, options.shape_bits, c.shape_scale,
                          c.shape_basis);
    for (int i = 0; i < 2 * n; ++i)
        c.shape_mean.push_back(std::int32_t(std::lround(model.shape.mean[i] * 65536.0)));
    // Texture with the de-normalisation folded in: g' = (alpha g_mean + beta) + alpha A_g c.
    const Mat texture_per_sd = model.alpha * (model.textureFromC() * sd.asDiagonal());
    aamq::quantizeColumns(texture_per_sd.data(), int(texture_per_sd.rows()), m, options.texture_bits, c.texture_scale,
                          c.texture_basis);
    for (Eigen::Index i = 0; i < model.texture.mean.size(); ++i) {
        const double v = model.alpha * model.texture.mean[i] + model.beta;
        c.texture_mean.push_back(options.mean_bits == 8 ? std::uint16_t(std::clamp(std::lround(v), 0L, 255L))
                                                        : std::uint16_t(std::clamp(std::lround(v * 256.0), 0L, 65535L)));
    }
    for (const Triangle& t : f.triangles)
        c.triangles.push_back({std::uint16_t(t[0]), std::uint16_t(t[1]), std::uint16_t(t[2])});
    double minx = 1e300, miny = 1e300, maxx = -1e300, maxy = -1e300;
    for (int k = 0; k < n; ++k) {
        const double x = f.mean_shape[2 * k], y = f.mean_shape[2 * k + 1];
        c.ref_shape.push_back(float(x));
        c.ref_shape.push_back(float(y));
        minx = std::min(minx, x), maxx = std::max(maxx, x), miny = std::min(miny, y), maxy = std::max(maxy, y);
    }
    const PoseAnchor anchor = poseAnchor(model);  // the float renderer's and the tracker's
    c.anchor_x = float(anchor.x), c.anchor_y = float(anchor.y);
    c.box_width = float(maxx - minx), c.box_height = float(maxy - miny);

    for (const ReferencePixel& p : referenceRaster(model)) {
        const auto w = q15(p.weight);
        int single = -1;
        for (int k = 0; k < 3; ++k)
            if (w[std::size_t(k)] == 32768)
                single = k;
        if (single >= 0)
            c.copy_pixels.push_back({std::uint16_t(p.x), std::uint16_t(p.y), std::uint32_t(p.sample[std::size_t(single)])});
        else
            c.blend_pixels.push_back({std::uint16_t(p.x),
                                      std::uint16_t(p.y),
                                      {std::uint32_t(p.sample[0]), std::uint32_t(p.sample[1]), std::uint32_t(p.sample[2])},
                                      w});
    }
    for (const NamedParams& e : model.expressions) {
        if (e.name.empty() || e.name.size() > 31)
            fail("export: expression name \"" + e.name + "\" must be 1 to 31 bytes");
        if (e.c.size() != m)
            fail("export: expression \"" + e.name + "\" has " + std::to_string(e.c.size()) + " values, the model " +
                 std::to_string(m) + " modes");
        aamq::Expression x{e.name, {}};
        for (int j = 0; j < m; ++j) {
            if (!std::isfinite(e.c[j]))
                fail("export: expression \"" + e.name + "\" has a value that is not finite");
            x.c.push_back(float(e.c[j]));
        }
        c.expressions.push_back(std::move(x));
    }
    ExportSummary written;
    if (options.head3d && !model.shape3d.empty()) {
        const pose3d::HeadDepth depth = pose3d::headDepth(model);
        c.head3d = head3dSection(depth);
        written.head3d_explained = depth.explained;
        if (options.c_by_angles && pose3d::hasCByAngles(model))
            c.c_by_angles = cByAnglesSection(model);
    }
    std::vector<std::uint8_t> bytes = aamq::write(c);

    // Proof that the runtime accepts what was written.
    aamrt::host::HostedModel loaded;
    char why[320];
    if (!aamrt::host::loadAamqBytes(bytes.data(), bytes.size(), aamrt::host::HostedUse::Decode, loaded, why, sizeof why))
        fail(std::string("export: the runtime refuses the exported model: ") + why);
    if (summary)
        *summary = written;
    return bytes;
}

QuantizationReport measureQuantization(const AamModel& model, const std::vector<std::uint8_t>& aamq, int width,
                                       int height, const std::vector<double>& sweep_sd, bool training_params)
{
    aamrt::host::HostedModel hosted;
    char why[320];
    if (!aamrt::host::loadAamqBytes(aamq.data(), aamq.size(), aamrt::host::HostedUse::Render, hosted, why, sizeof why))
        fail(std::string("quantization report: ") + why);
    aamrt::Renderer& renderer = hosted.renderer;

    const int m = model.appearanceModes(), ch = model.channels;
    std::vector<std::pair<std::string, Vec>> cases;
    cases.push_back({"mean", Vec::Zero(m)});
    const Vec sd = model.appearanceSd();
    for (int j = 0; j < m; ++j)
        for (double s : sweep_sd) {
            Vec c = Vec::Zero(m);
            c[j] = s * sd[j];
            char name[64];
            std::snprintf(name, sizeof name, "mode %d %+g sd", j + 1, s);
            cases.push_back({name, c});
        }
    if (training_params)
        for (const NamedParams& p : model.training_params)
            cases.push_back({"train " + p.name, p.c});

    const Pose pose = defaultPose(model, width, height);
    const aamrt::Pose qpose = aamrt::defaultPose(hosted.model, width, height);
    const aamrt::PixelFormat format = ch == 1 ? aamrt::PixelFormat::Gray8 : aamrt::PixelFormat::Rgb888;
    QuantizationReport report;
    report.min_psnr_db = std::numeric_limits<double>::infinity();
    double sum = 0;
    for (const auto& [name, c] : cases) {
        const cv::Mat float_black = renderFloat(model, c, pose, width, height, cv::Scalar::all(0));
        const cv::Mat float_white = renderFloat(model, c, pose, width, height, cv::Scalar::all(255));
        std::vector<float> cf(c.data(), c.data() + c.size());
        cv::Mat q_black(height, width, ch == 1 ? CV_8UC1 : CV_8UC3), q_white = q_black.clone();
        for (auto [img, bg] : {std::pair{&q_black, std::uint8_t(0)}, std::pair{&q_white, std::uint8_t(255)}}) {
            const aamrt::Frame frame{img->data, width, height, int(img->step[0]), format};
            if (renderer.render(cf.data(), int(cf.size()), qpose, frame, {bg, bg, bg}) != aamrt::Status::Ok)
                fail("quantization report: runtime render failed for " + name);
        }
        cv::Mat face = faceMask(float_black, float_white) | faceMask(q_black, q_white);
        double squared = 0, worst = 0;
        long count = 0;
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                if (!face.at<std::uint8_t>(y, x))
                    continue;
                for (int k = 0; k < ch; ++k) {
                    const double e = double(float_black.ptr<std::uint8_t>(y)[x * ch + k]) - q_black.ptr<std::uint8_t>(y)[x * ch + k];
                    squared += e * e;
                    worst = std::max(worst, std::fabs(e));
                    ++count;
                }
            }
        const double mse = count ? squared / double(count) : 0;
        const double psnr = mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : 99.0;
        report.cases.push_back({name, psnr, worst});
        sum += psnr;
        if (psnr < report.min_psnr_db) {
            report.min_psnr_db = psnr;
            report.worst = name;
        }
    }
    report.mean_psnr_db = sum / double(report.cases.size());
    return report;
}

}  // namespace aam
