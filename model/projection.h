// Putting an annotated photo through the model and rebuilding it in the photo's own coordinates.
#pragma once

#include "aam_model.h"
#include "procrustes.h"

#include <opencv2/core.hpp>

namespace aam {

// The model's parameters of a face at `points` in a photo, with the pose and lighting they were
// measured in.
struct FaceParams {
    Vec b_shape, b_texture, c;
    Similarity to_frame;         // photo points -> reference frame (the pose of the face in the photo)
    double alpha = 1, beta = 0;  // the photo's own photometric parameters
    Vec raw_texture;             // the photo sampled at the points (grey levels), as normalised
};

// The light a face was seen in, against the model's own: per colour channel (R, G, B; a grey
// model fills all three with its one), the gain and offset that bring the model's rebuild of c
// in its own light (model.alpha, model.beta) closest to the photo's texture, by least squares
// over the samples: seen = gain (rebuilt - 128) + 128 + offset, the runtime's aamrt::Light.
// What the avatar stream carries so that the receiver draws the face as lit.
struct ChannelLight {
    double gain[3] = {1, 1, 1};
    double offset[3] = {0, 0, 0};
};
// `clamp_sd`: c is held within that many sd first, as the renderer holds it (its default 3).
ChannelLight lightOf(const AamModel& model, const FaceParams& params, double clamp_sd = 3);

// The photo must have the model's channel count. A texture that does not correlate with the
// mean texture (a blank photo) is an error naming the problem, or, with `uncorrelated_as_mean`
// (a tracker's lost frame must still give parameters), taken as the mean texture.
FaceParams paramsOf(const AamModel& model, const cv::Mat& photo, const Shape& points, bool uncorrelated_as_mean = false);

struct Projection : FaceParams {
    Shape rebuilt_points;  // photo pixels
    cv::Mat rebuilt;       // the photo with the rebuild drawn over the face (same type as the photo)
    cv::Mat face_mask;     // CV_8UC1: pixels inside the landmarks' mesh
    double shape_rms_px = 0;
    double texture_rms = 0;  // grey levels, over the face mask and all channels
    double psnr_db = 0;
};

// The photo must have the model's channel count (loadImage(path, model.channels)).
Projection project(const AamModel& model, const cv::Mat& photo, const Shape& points);
// The same from parameters already measured at these points (paramsOf): the rebuild and its errors.
Projection project(const AamModel& model, const cv::Mat& photo, const Shape& points, const FaceParams& params);

// Original and rebuild side by side (RGB or grey, as the photo).
cv::Mat sideBySide(const cv::Mat& photo, const cv::Mat& rebuilt);

double psnrFromRms(double rms);

}  // namespace aam
