// Tracking a face through the frames of a video or a camera: each frame is fitted from the
// previous frame's result at the finest level (a face moves little in 1/25 s); if that fit is
// lost (or the face was lost before), from the last place the face was tracked through the whole
// pyramid; and from the automatic start (a search for the model's mean face) at the first frame
// and whenever the face is still lost.
#pragma once

#include "fit_setup.h"
#include "float_renderer.h"

#include "aam_model.h"
#include "detect.h"
#include "fitter.h"

#include "shape3d.h"

#include <opencv2/core.hpp>
#include <optional>

namespace aam::track {

enum class StartKind { Previous, PreviousFullPyramid, Automatic };
const char* startName(StartKind kind);

struct TrackedFrame {
    fit::FitResult fit;
    fit::FittedParams params;  // c, the shape's pose: valid when fit.converged and asked for
    Pose pose;                 // likewise: where the rebuild sits in the frame, as the runtime places it
    ChannelLight light;        // likewise, when asked for: the light the face was seen in (lightOf)
    // The head's yaw, pitch and roll (degrees, docs/pose3d.md) from the fitted points, for a
    // model with a 3D shape when asked for; also for a fit judged lost (its points are kept too).
    std::optional<pose3d::Angles> head;
    StartKind start = StartKind::Previous;  // the start of the fit that was kept
    bool reinitialised = false;              // the automatic start was needed
    double milliseconds = 0;                 // the whole step: pyramid, fits, parameters
};

class FaceTracker {
public:
    FaceTracker(const AamModel& model, fit::Fitting fitting);
    // `frame`: 8-bit with the model's channel count (RGB for a colour model).
    TrackedFrame track(const cv::Mat& frame);
    bool locked() const { return locked_; }
    // Whether track() computes c and the pose (a texture sample of the frame: about a third of a
    // tracked frame's work), which only the outputs that send parameters need. On by default.
    void setParamsNeeded(bool needed) { params_needed_ = needed; }
    // Whether it measures the light the face is seen in (lightOf, about a tenth of a tracked
    // frame), which only the avatar stream sends. On by default.
    void setLightNeeded(bool needed) { light_needed_ = needed; }
    // Whether it gives the head's angles (pose3d::headAngles: a small least-squares view fit),
    // which only --landmarks-out, OSC and the stream send; a 2D model has none. Off by default.
    void setHeadNeeded(bool needed) { head_needed_ = needed; }
    // Whether c describes the expression at the model's reference pose (pose3d::expressionOf:
    // c less its learnt change with the head's angles) rather than as the camera saw it, the
    // turn left to the angles: for a receiver that renders the face at the angles (it would
    // turn it twice otherwise). Needs a model that learnt it (aam train/build --3d); off by
    // default (aam-play draws a stream's c as it is unless told, --stream-c expression).
    void setFrontalParams(bool frontal) { frontal_params_ = frontal; }
    bool hasHeadAngles() const { return !model_.shape3d.empty(); }
    // Forget the previous frames: the next one starts from the automatic start.
    void reset()
    {
        locked_ = false;
        previous_.resize(0);
    }
    const fit::FitModel& fitModel() const { return fitting_.fm; }

private:
    fit::FitResult fitFromPrevious(const fit::ImagePyramid& pyramid, bool whole_pyramid) const;
    Pose poseOf(const fit::FittedParams& params) const;
    void frontalise(TrackedFrame& out) const;

    const AamModel& model_;
    fit::Fitting fitting_;
    PoseAnchor anchor_;  // the mean shape's box centre (reference pixels)
    bool locked_ = false;
    bool params_needed_ = true;
    bool light_needed_ = true;
    bool head_needed_ = false;
    bool frontal_params_ = false;
    Shape previous_;
};

}  // namespace aam::track
