#include "sheets.h"

#include "error.h"
#include "image_io.h"
#include "float_renderer.h"
#include "report.h"
#include "sheet_style.h"

#include <filesystem>
#include <opencv2/imgproc.hpp>

namespace aam {

namespace {

using sheet::asRgb;
using sheet::kBackground;
using sheet::kInk;
using sheet::label;

// The face for one cell of a sheet: mode k of `kind` moved by `amount` standard deviations.
cv::Mat modeCell(const AamModel& model, ModeKind kind, int k, double amount, int cell)
{
    Pose pose = defaultPose(model, cell, cell, 0.08);
    Shape shape = model.shape.mean;
    Vec texture = model.texture.mean;
    switch (kind) {
    case ModeKind::Shape:
        shape += model.shape.basis.col(k) * amount * std::sqrt(model.shape.variances[k]);
        break;
    case ModeKind::Texture:
        texture += model.texture.basis.col(k) * amount * std::sqrt(model.texture.variances[k]);
        break;
    case ModeKind::Appearance: {
        Vec c = Vec::Zero(model.appearanceModes());
        c[k] = amount * model.appearanceSd()[k];
        shape = model.shapeFor(c);
        texture = model.textureFor(c);
        break;
    }
    }
    const double grey = 255;
    return asRgb(renderShapeTexture(model, shape, texture, pose, cell, cell, cv::Scalar::all(grey)));
}

int modeCount(const AamModel& model, ModeKind kind)
{
    switch (kind) {
    case ModeKind::Shape: return model.shape.modes();
    case ModeKind::Texture: return model.texture.modes();
    case ModeKind::Appearance: return model.appearanceModes();
    }
    return 0;
}

const char* kindName(ModeKind kind)
{
    switch (kind) {
    case ModeKind::Shape: return "Shape modes";
    case ModeKind::Texture: return "Texture (grey-level) modes";
    case ModeKind::Appearance: return "Appearance modes";
    }
    return "";
}

}  // namespace

cv::Mat meanFace(const AamModel& model, int size)
{
    return asRgb(renderFloat(model, Vec::Zero(model.appearanceModes()), defaultPose(model, size, size), size, size,
                             cv::Scalar::all(255)));
}

cv::Mat modeSheet(const AamModel& model, ModeKind kind, int cell, double sd_multiple)
{
    const int modes = modeCount(model, kind);
    const int left = 90, top = 56, gap = 6;
    // Many modes wrap into side-by-side blocks of at most 8 rows, so sheets stay viewable.
    const int blocks = std::max(1, (modes + 7) / 8);
    const int rows_per_block = std::max(1, (modes + blocks - 1) / blocks);
    const int block_width = left + 3 * (cell + gap);
    cv::Mat sheet(top + rows_per_block * (cell + gap) + gap, std::max(1, blocks) * block_width + gap, CV_8UC3,
                  kBackground);
    label(sheet, kindName(kind) + std::string(" of the model (") + std::to_string(modes) + ")", {10, 22}, 0.6);
    char buf[64];
    for (int b = 0; b < blocks; ++b) {
        int x0 = b * block_width;
        std::snprintf(buf, sizeof buf, "-%g sd", sd_multiple);
        label(sheet, buf, {x0 + left + cell / 2 - 25, top - 8});
        label(sheet, "mean", {x0 + left + cell + gap + cell / 2 - 20, top - 8});
        std::snprintf(buf, sizeof buf, "+%g sd", sd_multiple);
        label(sheet, buf, {x0 + left + 2 * (cell + gap) + cell / 2 - 25, top - 8});
    }
    for (int k = 0; k < modes; ++k) {
        int x0 = (k / rows_per_block) * block_width, y0 = top + (k % rows_per_block) * (cell + gap);
        label(sheet, "mode " + std::to_string(k + 1), {x0 + 10, y0 + cell / 2});
        const double amounts[3] = {-sd_multiple, 0, sd_multiple};
        for (int j = 0; j < 3; ++j) {
            cv::Mat face = modeCell(model, kind, k, amounts[j], cell);
            face.copyTo(sheet(cv::Rect(x0 + left + j * (cell + gap), y0, cell, cell)));
        }
    }
    return sheet;
}

cv::Mat variancePlot(const AamModel& model, int width, int height)
{
    cv::Mat plot(height, width, CV_8UC3, cv::Scalar::all(255));
    const int left = 70, right = 200, top = 40, bottom = 60;
    const int pw = width - left - right, ph = height - top - bottom;
    const struct {
        const LinearModel* m;
        const char* name;
        cv::Scalar colour;  // RGB
    } series[] = {{&model.shape, "shape", {200, 40, 40}},
                  {&model.texture, "texture", {40, 120, 200}},
                  {&model.appearance, "appearance", {40, 160, 60}}};
    int max_modes = 1;
    for (const auto& s : series)
        max_modes = std::max<int>(max_modes, int(s.m->all_variances.size()));
    auto px = [&](double mode, double share) {
        return cv::Point(left + int(std::lround(pw * mode / max_modes)), top + int(std::lround(ph * (1 - share))));
    };
    for (int g = 0; g <= 10; ++g) {
        cv::line(plot, px(0, g / 10.0), px(max_modes, g / 10.0), cv::Scalar::all(225), 1);
        label(plot, std::to_string(g * 10) + "%", {left - 50, px(0, g / 10.0).y + 5}, 0.45);
    }
    for (int m = 0; m <= max_modes; m += std::max(1, max_modes / 10)) {
        cv::line(plot, px(m, 0), px(m, 1), cv::Scalar::all(225), 1);
        label(plot, std::to_string(m), {px(m, 0).x - 6, top + ph + 20}, 0.45);
    }
    cv::rectangle(plot, px(0, 1), px(max_modes, 0), kInk, 1);
    label(plot, "number of modes", {left + pw / 2 - 60, height - 15});
    label(plot, "Cumulative share of variance", {left, 25}, 0.6);
    int legend_y = top + 20;
    for (const auto& s : series) {
        Vec cum = cumulativeShare(s.m->all_variances);
        cv::Point prev = px(0, 0);
        for (Eigen::Index k = 0; k < cum.size(); ++k) {
            cv::Point p = px(double(k + 1), cum[k]);
            cv::line(plot, prev, p, s.colour, 2, cv::LINE_AA);
            cv::circle(plot, p, k < s.m->modes() ? 4 : 2, s.colour, cv::FILLED, cv::LINE_AA);
            prev = p;
        }
        char buf[64];
        std::snprintf(buf, sizeof buf, "%s: %d kept", s.name, s.m->modes());
        cv::line(plot, {width - right + 15, legend_y - 5}, {width - right + 35, legend_y - 5}, s.colour, 3);
        label(plot, buf, {width - right + 40, legend_y}, 0.45);
        legend_y += 22;
    }
    return plot;
}

std::vector<std::string> writeSheets(const AamModel& model, const std::string& folder)
{
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
    if (ec)
        failAt(folder, 0, "cannot create the folder: " + ec.message());
    std::vector<std::string> written;
    auto put = [&](const std::string& name, const cv::Mat& image) {
        std::string path = (std::filesystem::path(folder) / name).string();
        writePng(path, image);
        written.push_back(path);
    };
    put("mean.png", meanFace(model, 320));
    put("shape_modes.png", modeSheet(model, ModeKind::Shape));
    put("texture_modes.png", modeSheet(model, ModeKind::Texture));
    put("appearance_modes.png", modeSheet(model, ModeKind::Appearance));
    put("variance.png", variancePlot(model));
    return written;
}

}  // namespace aam
