// Training: annotated photos -> aligned shapes -> reference frame and samples -> textures ->
// shape, texture and combined appearance PCA (docs/method.md follows the steps).
#pragma once

#include "aam_model.h"
#include "dataset.h"

#include <functional>
#include <string>
#include <vector>

namespace aam {

// How many modes a model keeps: a share of the variance, or a fixed count when count > 0.
struct ModeChoice {
    double share = 0.95;
    int count = 0;
};

struct TrainOptions {
    double face_width = 120;            // width of the mean shape in the reference frame, pixels
    Sampling sampling = Sampling::Dense;
    int subdivisions = 3;               // rounds, for Sampling::Subdivide
    bool color = false;
    std::string mesh_path;              // empty: Delaunay triangulation of the mean shape
    std::vector<Triangle> mesh;         // a mesh in memory (e.g. a template's); wins over mesh_path
    ModeChoice shape_modes, texture_modes, appearance_modes;
    double procrustes_tolerance = 1e-9;
    double photometric_tolerance = 1e-9;
};

struct StageTime {
    std::string stage;
    double seconds;
};

// What training found, for the report.
struct TrainReport {
    int images = 0, points = 0, samples = 0, triangles = 0;
    int procrustes_iterations = 0;
    double procrustes_residual = 0;      // RMS point distance to the mean, reference-frame pixels
    bool procrustes_converged = false;
    int photometric_iterations = 0;
    double photometric_change = 0;
    bool photometric_converged = false;
    std::vector<StageTime> timings;
};

// Called with (stage, done, total) as training goes; total 0 when a stage has no steps.
using Progress = std::function<void(const std::string& stage, int done, int total)>;

// Loads the pixels of a training photo (default: loadImage(image_path, channels)); the
// benchmark supplies photos from memory.
using ImageSource = std::function<cv::Mat(const AnnotatedImage& image, int channels)>;

AamModel train(const std::vector<AnnotatedImage>& images, const TrainOptions& options, TrainReport& report,
               const Progress& progress = {}, const ImageSource& source = {});

// The reference frame for a mean shape (unit-norm, centred) scaled to face_width: returns the
// scale factor and offset that map aligned shapes into the frame, and fills size, mesh, samples.
struct FrameMapping {
    double scale = 1, dx = 0, dy = 0;
};
FrameMapping buildReferenceFrame(const Shape& unit_mean, const TrainOptions& options, ReferenceFrame& frame);

}  // namespace aam
