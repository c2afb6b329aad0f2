#include "face_tracker.h"

#include "expression_apart.h"
#include "model3d.h"
#include "procrustes.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace aam::track {

const char* startName(StartKind kind)
{
    switch (kind) {
    case StartKind::Previous: return "previous";
    case StartKind::PreviousFullPyramid: return "previous, whole pyramid";
    case StartKind::Automatic: return "automatic";
    }
    return "?";
}

FaceTracker::FaceTracker(const AamModel& model, fit::Fitting fitting) : model_(model), fitting_(std::move(fitting))
{
    anchor_ = poseAnchor(model_);  // the runtime's (the exporter writes it)
}

fit::FitResult FaceTracker::fitFromPrevious(const fit::ImagePyramid& pyramid, bool whole_pyramid) const
{
    fit::FitOptions options = fitting_.options;
    options.first_level = whole_pyramid ? 0 : int(fitting_.fm.levels.size()) - 1;
    return fit::fitFrom(fitting_.fm, pyramid, previous_, options);
}

Pose FaceTracker::poseOf(const fit::FittedParams& params) const
{
    // to_frame maps the frame onto the reference frame; its inverse places the model's shape.
    return poseOfPlacement(inverseSimilarity(params.to_frame), anchor_);
}

// c of the expression at the model's reference pose (pose3d::expressionOf): the turn the
// training frames showed with the angles, shape and texture alike, taken out of c.
void FaceTracker::frontalise(TrackedFrame& out) const
{
    if (const auto seen = pose3d::headAngles(model_, out.fit.points)) {
        out.head = seen;
        out.params.c = pose3d::expressionOf(model_, out.params.c, *seen);
    }
}

TrackedFrame FaceTracker::track(const cv::Mat& frame)
{
    using Clock = std::chrono::steady_clock;
    const auto begin = Clock::now();
    TrackedFrame out;
    const fit::ImagePyramid pyramid = fit::buildPyramid(fitting_.fm, frame, "the frame");
    bool have = false;
    if (locked_) {
        out.fit = fitFromPrevious(pyramid, false);
        out.start = StartKind::Previous;
        have = out.fit.converged;
    }
    if (!have && previous_.size() > 0) {
        // A quick movement, or a face lost for a few frames (a hand, an expression the model
        // lacks): the coarse levels see further from where it was last seen.
        out.fit = fitFromPrevious(pyramid, true);
        out.start = StartKind::PreviousFullPyramid;
        have = out.fit.converged;
    }
    if (!have) {
        out.fit = fit::fitAutomatic(fitting_.fm, pyramid, fitting_.options);
        out.start = StartKind::Automatic;
        out.reinitialised = true;
    }
    locked_ = out.fit.converged;
    if (locked_) {
        previous_ = out.fit.points;
        if (params_needed_) {
            out.params = fit::paramsFor(model_, frame, out.fit.points);
            out.pose = poseOf(out.params);  // where the face was seen, whatever c describes
            if (light_needed_)  // against the rebuild of c as seen: the scene's light, whatever c then says
                out.light = lightOf(model_, out.params);
            if (frontal_params_)
                frontalise(out);
        }
    }
    if (head_needed_ && !out.head && out.fit.points.size() > 0)
        out.head = pose3d::headAngles(model_, out.fit.points);
    out.milliseconds = std::chrono::duration<double, std::milli>(Clock::now() - begin).count();
    return out;
}

}  // namespace aam::track
