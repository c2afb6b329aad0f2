#include "model3d.h"

#include "error.h"
#include "spread.h"

#include <cmath>

namespace aam::pose3d {

namespace {

// Reprojection over a source's views, in reference-frame pixels: each view's error brought to
// the reference frame's scale (`to_reference` shape units to reference pixels).
double sourceError(const std::vector<View>& views, std::size_t first, std::size_t count, double to_reference)
{
    double sum = 0;
    for (std::size_t f = first; f < first + count; ++f)
        sum += std::pow(views[f].rms_px * to_reference / views[f].scale, 2);
    return std::sqrt(sum / double(count));
}

// The rigid error of the recovery (reported in the views' own pixels) in reference pixels: the
// views' mean scale is 1, so one factor brings it over.
double toReferenceError(double error_px, const std::vector<View>& views, double to_reference)
{
    double mean_scale = 0;
    for (const View& v : views)
        mean_scale += v.scale / double(views.size());
    return error_px * to_reference / mean_scale;
}

// The mirror check over at most this many views, evenly spread: two view fits each, and a
// video gives thousands of views that say no more about the face frame than a few hundred.
constexpr std::size_t kMirrorCheckViews = 400;

std::vector<Shape> everyNth(const std::vector<Shape>& views, std::size_t at_most)
{
    std::vector<Shape> some;
    for (std::size_t at : evenlySpread(views.size(), at_most))
        some.push_back(views[at]);
    return some;
}

}  // namespace

ViewSource trackedSource(const std::string& path, int point_count)
{
    TrackedPoints tracked = readTrackedLandmarks(path);
    if (tracked.points.empty())
        failAt(path, 0, "has no tracked frame to take a 3D view from");
    if (pointCount(tracked.points[0]) != point_count)
        failAt(path, 0, "has " + std::to_string(pointCount(tracked.points[0])) + " points a frame, the model " +
                            std::to_string(point_count));
    return {path, std::move(tracked.points)};
}

Shape3dModel buildShape3dModel(const AamModel& model, const std::vector<ViewSource>& sources,
                               const RecoveryOptions& options, Recovery* recovery)
{
    std::vector<Shape> views;
    for (const ViewSource& s : sources) {
        for (const Shape& v : s.views)
            if (pointCount(v) != model.pointCount())
                fail(s.name + ": a view has " + std::to_string(pointCount(v)) + " points, the model " +
                     std::to_string(model.pointCount()));
        views.insert(views.end(), s.views.begin(), s.views.end());
    }
    const Recovery r = recoverShape3d(views, mirrorPairs(model.frame.mean_shape), options);
    // The rigid mean posed onto the 2D mean shape gives the reference pose and the scale from
    // the recovery's units to reference-frame pixels.
    Shape3d rigid = r.shape;
    rigid.modes.clear();
    const View reference = fitView(rigid, model.frame.mean_shape);
    const double to_reference = reference.scale;

    Shape3dModel m;
    m.mean = to_reference * r.shape.mean;
    m.modes = Eigen::MatrixXd(3 * m.mean.cols(), Eigen::Index(r.shape.modes.size()));
    for (std::size_t k = 0; k < r.shape.modes.size(); ++k)
        m.modes.col(Eigen::Index(k)) = Eigen::Map<const Eigen::VectorXd>(r.shape.modes[k].data(), m.modes.rows());
    m.mode_sd = to_reference * r.shape.mode_sd;
    m.mirror = r.shape.mirror;
    m.reference_rotation = reference.rotation;
    m.reference_offset = reference.translation;
    m.rms_px = sourceError(r.views, 0, r.views.size(), to_reference);
    m.rigid_rms_px = toReferenceError(r.rigid_rms_px, r.views, to_reference);
    m.depth_condition = r.depth_condition;
    m.symmetric = r.symmetric;
    const MirrorCheck mirror = mirrorCheck(r.shape, everyNth(views, kMirrorCheckViews));
    m.mirror_yaw_deg = mirror.yaw_deg;
    m.mirror_roll_deg = mirror.roll_deg;
    std::size_t first = 0;
    for (const ViewSource& s : sources) {
        if (s.views.empty())
            continue;
        m.sources.push_back({s.name, int(s.views.size()), sourceError(r.views, first, s.views.size(), to_reference)});
        first += s.views.size();
    }
    if (recovery)
        *recovery = r;
    return m;
}

Shape3d shapeOf(const Shape3dModel& model)
{
    Shape3d s;
    s.mean = model.mean;
    for (Eigen::Index k = 0; k < model.modes.cols(); ++k)
        s.modes.push_back(Eigen::Map<const Points3>(model.modes.col(k).data(), 3, model.mean.cols()));
    s.mode_sd = model.mode_sd;
    s.mirror = model.mirror;
    return s;
}

PosedShape turnedMean(const Shape3dModel& model, double yaw_degrees)
{
    PosedShape p;
    p.rotation = model.reference_rotation * rotationOf({yaw_degrees, 0, 0});
    const Points3 camera = p.rotation * model.mean;
    p.points = Shape(2 * camera.cols());
    for (Eigen::Index j = 0; j < camera.cols(); ++j) {
        p.points[2 * j] = camera(0, j) + model.reference_offset.x();
        p.points[2 * j + 1] = camera(1, j) + model.reference_offset.y();
    }
    p.depth = camera.row(2).transpose();
    return p;
}

std::optional<Angles> headAngles(const AamModel& model, const Shape& points)
{
    if (model.shape3d.empty() || pointCount(points) != model.shape3d.pointCount())
        return std::nullopt;
    return anglesOf(fitView(shapeOf(model.shape3d), points).rotation);
}

std::optional<HeadView> headView(const AamModel& model, const Shape& points)
{
    if (model.shape3d.empty() || pointCount(points) != model.shape3d.pointCount())
        return std::nullopt;
    const Shape3d shape = shapeOf(model.shape3d);
    const View view = fitView(shape, points);
    HeadView out;
    out.angles = anglesOf(view.rotation);
    out.scale = view.scale;
    out.translation = view.translation;
    out.weights_sd = view.weights.cwiseQuotient(shape.mode_sd.cwiseMax(1e-12));
    return out;
}

}  // namespace aam::pose3d
