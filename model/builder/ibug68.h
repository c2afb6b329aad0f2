// The iBUG 300-W 68-point scheme (0-based: 0-16 jaw, 17-21 and 22-26 brows, 27-35 nose, 36-41 and
// 42-47 eyes, 48-59 outer and 60-67 inner lips), as dlib's shape predictor and the bundled
// videos' marks follow it: a mesh to train with, and the few measures of a face that say what a
// frame shows (eyes closed, mouth open, head turned), for choosing frames that cover a person.
#pragma once

#include "aam_model.h"
#include "landmarks.h"

#include <vector>

namespace aam::build {

constexpr int kIbug68Points = 68;

const std::vector<Triangle>& ibug68Mesh();

// What a 68-point shape shows, in the face's own units (no pixels), so that frames of any size
// compare. Computed from the points alone.
struct FaceMeasures {
    double eye_distance = 0;  // between the eye centres, photo pixels: the face's scale
    double eye_opening = 0;   // eye aspect ratio, both eyes' mean: lid gap / eye width (about 0.3 open)
    double mouth_opening = 0; // inner-lip gap at the middle / eye distance
    double brow_raise = 0;    // brows above the eye centres / eye distance
    double turn = 0;          // the nose tip across the jaw's width, -0.5..0.5: 0 straight on, + to the image's right
    double nod = 0;           // the nose tip between the eye line and the mouth, 0..1: larger looking down
    double roll_deg = 0;      // the eye line's angle, degrees, + clockwise in the image
};

FaceMeasures measureFace(const Shape& points);

// A closed mouth's inner lips as a generic landmarker leaves them, crossed (the upper lip's
// point below the lower's): each crossed pair (61/67, 62/66, 63/65) is set to its middle, as the
// bundled videos' checked marks merge them. Returns how many pairs were crossed.
int mergeCrossedLips(Shape& points);

// Any triangle of the mesh turned over against the same triangle of `reference` (a mean shape):
// the shape folds, which no face does (crossed lips, an eye inside out).
bool foldsOver(const Shape& points, const Shape& reference, const std::vector<Triangle>& mesh);

}  // namespace aam::build
