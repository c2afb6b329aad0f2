#include "evaluation.h"

#include "detect.h"
#include "error.h"
#include "model3d.h"

#include <opencv2/imgproc.hpp>
#include <algorithm>
#include <chrono>
#include <numeric>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace aam::fit {

namespace {

double parseNumber(const std::string& text, const std::string& what)
{
    std::size_t used = 0;
    double v = 0;
    try {
        v = std::stod(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used == 0 || used != text.size() || !std::isfinite(v))
        fail(what + ": '" + text + "' is not a number");
    return v;
}

std::vector<std::string> split(const std::string& text, char separator)
{
    std::vector<std::string> parts;
    std::string part;
    std::istringstream in(text);
    while (std::getline(in, part, separator))
        parts.push_back(part);
    if (!text.empty() && text.back() == separator)
        parts.push_back("");
    return parts;
}

void centre(const Shape& s, const std::vector<int>& points, double& x, double& y)
{
    x = y = 0;
    for (int k : points) {
        x += s[2 * k];
        y += s[2 * k + 1];
    }
    x /= double(points.size());
    y /= double(points.size());
}

}  // namespace

Perturbation parsePerturbation(const std::string& text)
{
    const auto parts = split(text, ',');
    if (parts.size() != 3)
        fail("--perturb wants SHIFT,SCALE,DEGREES (e.g. 0.05,0.05,5), got '" + text + "'");
    Perturbation p{parseNumber(parts[0], "--perturb shift"), parseNumber(parts[1], "--perturb scale"),
                   parseNumber(parts[2], "--perturb degrees")};
    if (p.shift < 0 || p.scale < 0 || p.scale >= 1 || p.degrees < 0 || p.degrees > 180)
        fail("--perturb: shift and scale must be shares (0 <= scale < 1) and degrees 0..180, got '" + text + "'");
    return p;
}

Shape perturbedStart(const Shape& mean, const Shape& truth, const Perturbation& p, std::mt19937& rng)
{
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const cv::Rect2d box = boundingBox(truth);
    // Drawn in this order (dx, dy, size, angle): tools/bench/facemark_baseline.cpp replays it.
    const double dx = unit(rng) * p.shift * box.width, dy = unit(rng) * p.shift * box.height;
    const double size = 1 + unit(rng) * p.scale;
    const double angle = unit(rng) * p.degrees * M_PI / 180;
    const double cx = box.x + box.width / 2 + dx, cy = box.y + box.height / 2 + dy;
    const cv::Rect2d moved(cx - size * box.width / 2, cy - size * box.height / 2, size * box.width, size * box.height);
    const Shape placed = placeInBox(mean, moved);
    const double c = std::cos(angle), s = std::sin(angle);
    Shape out(placed.size());
    for (int k = 0; k < pointCount(placed); ++k) {
        const double x = placed[2 * k] - cx, y = placed[2 * k + 1] - cy;
        out[2 * k] = cx + c * x - s * y;
        out[2 * k + 1] = cy + s * x + c * y;
    }
    return out;
}

double meanPointError(const Shape& a, const Shape& b)
{
    double sum = 0;
    for (int k = 0; k < pointCount(a); ++k)
        sum += std::hypot(a[2 * k] - b[2 * k], a[2 * k + 1] - b[2 * k + 1]);
    return sum / pointCount(a);
}

EyeGroups parseEyeGroups(const std::string& text, int point_count)
{
    const auto groups = split(text, ',');
    if (groups.size() != 2)
        fail("--eyes wants two point ranges A-B,C-D (0-based), got '" + text + "'");
    EyeGroups eyes;
    for (int g = 0; g < 2; ++g) {
        const auto ends = split(groups[std::size_t(g)], '-');
        if (ends.size() != 2)
            fail("--eyes: '" + groups[std::size_t(g)] + "' is not a range A-B");
        const double a = parseNumber(ends[0], "--eyes"), b = parseNumber(ends[1], "--eyes");
        if (a != std::floor(a) || b != std::floor(b) || a < 0 || b < a || b >= point_count)
            fail("--eyes: '" + groups[std::size_t(g)] + "' is not a range of point indices 0.." +
                 std::to_string(point_count - 1));
        for (int k = int(a); k <= int(b); ++k)
            (g == 0 ? eyes.first : eyes.second).push_back(k);
    }
    return eyes;
}

EyeGroups defaultEyeGroups(int point_count)
{
    if (point_count == 58)
        return parseEyeGroups("10-17,18-25", 58);
    if (point_count == 68)
        return parseEyeGroups("36-41,42-47", 68);
    fail("no built-in eye points for a " + std::to_string(point_count) + "-point scheme: give them with --eyes A-B,C-D");
}

double eyeDistance(const Shape& truth, const EyeGroups& eyes)
{
    double x1, y1, x2, y2;
    centre(truth, eyes.first, x1, y1);
    centre(truth, eyes.second, x2, y2);
    return std::hypot(x1 - x2, y1 - y2);
}

std::string cedCsv(std::vector<double> errors)
{
    std::sort(errors.begin(), errors.end());
    std::string out = "error,fraction\n";
    char line[64];
    for (std::size_t i = 0; i < errors.size(); ++i) {
        std::snprintf(line, sizeof line, "%.6f,%.6f\n", errors[i], double(i + 1) / double(errors.size()));
        out += line;
    }
    return out;
}

cv::Mat cedPlot(std::vector<double> errors, double threshold, const std::string& title, int width, int height)
{
    std::sort(errors.begin(), errors.end());
    cv::Mat plot(height, width, CV_8UC3, cv::Scalar::all(255));
    const int left = 60, right = 20, top = 40, bottom = 50;
    const int pw = width - left - right, ph = height - top - bottom;
    const double xmax = std::max(2 * threshold, errors.empty() ? threshold : std::min(errors.back(), 4 * threshold));
    auto px = [&](double e, double share) {
        return cv::Point(left + int(std::lround(pw * std::min(e, xmax) / xmax)),
                         top + int(std::lround(ph * (1 - share))));
    };
    const cv::Scalar ink(30, 30, 30), grid(225, 225, 225);
    auto label = [&](const std::string& text, cv::Point at, double size = 0.45) {
        cv::putText(plot, text, at, cv::FONT_HERSHEY_SIMPLEX, size, ink, 1, cv::LINE_AA);
    };
    char buf[64];
    for (int g = 0; g <= 10; ++g) {
        cv::line(plot, px(0, g / 10.0), px(xmax, g / 10.0), grid, 1);
        label(std::to_string(g * 10) + "%", {left - 45, px(0, g / 10.0).y + 5});
    }
    for (int g = 0; g <= 8; ++g) {
        const double e = xmax * g / 8;
        cv::line(plot, px(e, 0), px(e, 1), grid, 1);
        std::snprintf(buf, sizeof buf, "%.3g", e);
        label(buf, {px(e, 0).x - 12, top + ph + 18});
    }
    cv::rectangle(plot, px(0, 1), px(xmax, 0), ink, 1);
    cv::line(plot, px(threshold, 0), px(threshold, 1), cv::Scalar(200, 60, 60), 1, cv::LINE_AA);
    cv::Point prev = px(0, 0);
    for (std::size_t i = 0; i < errors.size(); ++i) {
        const double share = double(i + 1) / double(errors.size());
        const cv::Point flat = px(errors[i], double(i) / double(errors.size())), up = px(errors[i], share);
        cv::line(plot, prev, flat, cv::Scalar(40, 120, 200), 2, cv::LINE_AA);
        cv::line(plot, flat, up, cv::Scalar(40, 120, 200), 2, cv::LINE_AA);
        prev = up;
    }
    cv::line(plot, prev, px(xmax, errors.empty() ? 0 : 1), cv::Scalar(40, 120, 200), 2, cv::LINE_AA);
    label(title, {left, 25}, 0.55);
    label("point-to-point error / eye distance", {left + pw / 2 - 130, height - 12});
    return plot;
}

namespace {

double mean(const std::vector<FitTrial>& fits, double FitTrial::*field)
{
    double sum = 0;
    for (const FitTrial& f : fits)
        sum += f.*field;
    return fits.empty() ? 0 : sum / double(fits.size());
}

// The 3D shape's measures are -1 in every fit of a model without one: then -1, not a mean.
double meanIfMeasured(const std::vector<FitTrial>& fits, double FitTrial::*field)
{
    return fits.empty() || fits.front().*field < 0 ? -1 : mean(fits, field);
}

void addTimes(FitTimes& sum, const FitTimes& t)
{
    sum.warp += t.warp;
    sum.error += t.error;
    sum.solve += t.solve;
    sum.update += t.update;
    sum.shape3d += t.shape3d;
    sum.total += t.total;
}

// The marks against the 3D shape: how near its projections come, and whether the marks' mirror
// image turns and rolls the other way (FitTrial's fields of the same names).
struct Shape3dCheck {
    double limit_px = -1, mirror_yaw_deg = -1, mirror_roll_deg = -1;
};

Shape3dCheck checkShape3d(const pose3d::Shape3d& shape, const Shape& marks)
{
    const pose3d::View view = pose3d::fitView(shape, marks);
    const pose3d::MirrorCheck mirror = pose3d::mirrorCheck(shape, marks, view);
    return {meanPointError(pose3d::project(shape, view), marks), mirror.yaw_deg, mirror.roll_deg};
}

}  // namespace

double Evaluation::meanErrorPx() const { return mean(fits, &FitTrial::error_px); }
double Evaluation::meanErrorNormalised() const { return mean(fits, &FitTrial::error_normalised); }
double Evaluation::meanModelLimitPx() const { return mean(fits, &FitTrial::model_limit_px); }
double Evaluation::meanShape3dLimitPx() const { return meanIfMeasured(fits, &FitTrial::shape3d_limit_px); }
double Evaluation::meanMirrorYawDeg() const { return meanIfMeasured(fits, &FitTrial::mirror_yaw_deg); }
double Evaluation::meanMirrorRollDeg() const { return meanIfMeasured(fits, &FitTrial::mirror_roll_deg); }

double Evaluation::shareWithin(double normalised_error) const
{
    const auto n = std::count_if(fits.begin(), fits.end(),
                                 [&](const FitTrial& f) { return f.error_normalised < normalised_error; });
    return fits.empty() ? 0 : double(n) / double(fits.size());
}

double Evaluation::shareJudgedConverged() const
{
    const auto n = std::count_if(fits.begin(), fits.end(), [](const FitTrial& f) { return f.converged; });
    return fits.empty() ? 0 : double(n) / double(fits.size());
}

namespace {

double median(const std::vector<FitTrial>& fits, double FitTrial::*field)
{
    std::vector<double> t;
    for (const FitTrial& f : fits)
        t.push_back(f.*field);
    std::sort(t.begin(), t.end());
    if (t.empty())
        return 0;
    return t.size() % 2 ? t[t.size() / 2] : 0.5 * (t[t.size() / 2 - 1] + t[t.size() / 2]);
}

double worst(const std::vector<FitTrial>& fits, double FitTrial::*field)
{
    double w = 0;
    for (const FitTrial& f : fits)
        w = std::max(w, f.*field);
    return w;
}

}  // namespace

double Evaluation::medianMs() const { return median(fits, &FitTrial::milliseconds); }
double Evaluation::worstMs() const { return worst(fits, &FitTrial::milliseconds); }
double Evaluation::medianResidual() const { return median(fits, &FitTrial::residual); }
double Evaluation::worstResidual() const { return worst(fits, &FitTrial::residual); }

std::vector<double> Evaluation::normalisedErrors() const
{
    std::vector<double> e;
    for (const FitTrial& f : fits)
        e.push_back(f.error_normalised);
    return e;
}

Evaluation evaluateFits(const FitModel& fm, const std::vector<AnnotatedImage>& set, const EvaluationProtocol& protocol,
                        const std::function<void(int, int)>& progress)
{
    using Clock = std::chrono::steady_clock;
    const AamModel& model = *fm.model;
    const bool automatic = protocol.start == EvaluationProtocol::Start::Automatic;
    const int trials = automatic ? 1 : std::max(1, protocol.trials);
    std::mt19937 rng(protocol.seed);
    Evaluation ev;
    int done = 0;
    const pose3d::Shape3d shape3d = model.shape3d.empty() ? pose3d::Shape3d{} : pose3d::shapeOf(model.shape3d);
    for (const AnnotatedImage& a : set) {
        const cv::Mat photo = loadImage(a.image_path, model.channels);
        const double eye = eyeDistance(a.points, protocol.eyes);
        if (!(eye > 0))
            fail(a.landmark_path + ": the eyes' centres coincide; cannot normalise the error");
        const double limit = meanPointError(nearestModelShape(fm, a.points), a.points);
        const Shape3dCheck check3d = model.shape3d.empty() ? Shape3dCheck{} : checkShape3d(shape3d, a.points);
        const cv::Mat grey = protocol.regressor ? greyOf(photo) : cv::Mat();  // what the regressor reads
        // The tracking case starts from where a fit of this photo ended (the previous frame).
        Shape previous;
        if (protocol.start == EvaluationProtocol::Start::Tracking)
            previous = fitFrom(fm, buildPyramid(fm, photo, a.image_path),
                               perturbedStart(model.frame.mean_shape, a.points, {0, 0, 0}, rng), protocol.options)
                           .points;
        for (int t = 0; t < trials; ++t) {
            Shape start;
            FitOptions options = protocol.options;
            if (protocol.start == EvaluationProtocol::Start::Box) {
                start = perturbedStart(model.frame.mean_shape, a.points, protocol.perturb, rng);
            } else if (protocol.start == EvaluationProtocol::Start::Tracking) {
                start = perturbedStart(previous, previous, protocol.perturb, rng);
                options.first_level = int(fm.levels.size()) - 1;
            }
            const auto begin = Clock::now();
            const ImagePyramid pyramid = buildPyramid(fm, photo, a.image_path);
            const FitResult r = automatic ? fitAutomatic(fm, pyramid, options) : fitFrom(fm, pyramid, start, options);
            const Shape points = protocol.regressor ? applyPointRegressor(*protocol.regressor, grey, r.points) : r.points;
            FitTrial f;
            f.milliseconds = std::chrono::duration<double, std::milli>(Clock::now() - begin).count();
            f.image = a.name;
            f.trial = t;
            f.error_px = meanPointError(points, a.points);
            f.error_normalised = f.error_px / eye;
            f.model_limit_px = limit;
            f.shape3d_limit_px = check3d.limit_px;
            f.mirror_yaw_deg = check3d.mirror_yaw_deg;
            f.mirror_roll_deg = check3d.mirror_roll_deg;
            f.residual = r.residual;
            f.iterations = r.iterations;
            f.converged = r.converged;
            ev.fits.push_back(f);
            addTimes(ev.steps, r.times);
        }
        if (progress)
            progress(++done, int(set.size()));
    }
    return ev;
}

}  // namespace aam::fit
