// Putting an annotated photo through the model and rebuilding it in the photo's own coordinates.
#pragma once

#include "aam_model.h"
#include "procrustes.h"

#include <opencv2/core.hpp>

namespace aam {

struct Projection {
    Vec b_shape, b_texture, c;
    Similarity to_frame;   // photo points -> reference frame (the pose of the face in the photo)
    double alpha = 1, beta = 0;  // the photo's own photometric parameters
    Shape rebuilt_points;  // photo pixels
    cv::Mat rebuilt;       // the photo with the rebuild drawn over the face (same type as the photo)
    cv::Mat face_mask;     // CV_8UC1: pixels inside the landmarks' mesh
    double shape_rms_px = 0;
    double texture_rms = 0;  // grey levels, over the face mask and all channels
    double psnr_db = 0;
};

// The photo must have the model's channel count (loadImage(path, model.channels)).
Projection project(const AamModel& model, const cv::Mat& photo, const Shape& points);

// Original and rebuild side by side (RGB or grey, as the photo).
cv::Mat sideBySide(const cv::Mat& photo, const cv::Mat& rebuilt);

double psnrFromRms(double rms);

}  // namespace aam
