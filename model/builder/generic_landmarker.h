// A generic face detector and 68-point landmarker (trained on thousands of people): the first
// marks of a person that nobody has marked. Behind this small interface so that another
// landmarker could replace dlib's; the runtime and the board never need it.
#pragma once

#include "landmarks.h"

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace aam::build {

struct GenericFace {
    cv::Rect2d box;  // the detector's box, photo pixels
    double score = 0;  // the detector's confidence: above 0 detected, larger surer
    Shape points;      // iBUG 68 points, photo pixels
};

class GenericLandmarker {
public:
    virtual ~GenericLandmarker() = default;
    // "dlib 19.24 frontal face detector + shape_predictor_68_face_landmarks.dat"
    virtual const std::string& name() const = 0;
    // Every face in an 8-bit grey photo (CV_8UC1), the surest first.
    virtual std::vector<GenericFace> findFaces(const cv::Mat& grey) = 0;
    // The landmarks of the face in `box` (a detector's box, e.g. carried from the previous frame)
    // without detecting: a small share of a detection's time.
    virtual Shape landmarksIn(const cv::Mat& grey, const cv::Rect2d& box) = 0;
};

// $AAM_LANDMARKS_MODEL if set, else Debian's libdlib-data file.
std::string defaultLandmarkerModel();

// dlib's HOG face detector and Kazemi and Sullivan's regression trees; throws aam::Error naming
// the file when the predictor cannot be read.
std::unique_ptr<GenericLandmarker> openDlibLandmarker(const std::string& predictor_path = defaultLandmarkerModel());

}  // namespace aam::build
