// `aam build`: a person's model from a video with no marks (docs/build.md). Three steps:
//   1. FrameAnalyser: every frame's generic landmarks (detected every few frames, carried from
//      the previous frame between), the frames no model should learn from rejected with a reason,
//      the rest kept as candidates (the face cropped, so that memory is bounded by the face).
//   2. chooseFrames: rejects what only the whole set shows (blur against the video's own
//      sharpness, a jump from both neighbours, a folded mesh), then picks frames that cover the
//      person's range (the extremes of eyes, mouth, brows and head pose, then farthest-point
//      samples in shape and texture space), not every k-th frame.
//   3. buildModel: trains on the chosen frames' generic marks, fits each with the person's own
//      model and retrains, round by round, until the marks stop moving; a round that makes the
//      model explain frames it has not seen worse is undone (Baker, Matthews and Schneider 2004;
//      Sagonas et al., RAPS, 2014).
#pragma once

#include "generic_landmarker.h"
#include "ibug68.h"
#include "trainer.h"

#include <functional>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace aam::build {

struct BuildOptions {
    int frames = 120;             // frames to train on (fewer when fewer are usable)
    int detect_every = 4;         // run the detector every this many frames; carry the face between
    bool sequence = true;         // frames of one video (false: photos, each detected, no jump test)
    double min_score = 0.2;       // the detector's confidence below which a frame is refused
    double min_face_px = 80;      // a face narrower than this (detector box) is refused
    int max_candidates = 1500;    // frames kept in memory for the choice (thinned beyond)
    double min_sharpness = 0.4;   // share of the median sharpness below which a frame is blurred
    int validation_frames = 20;   // unchosen frames that judge each refinement round
    // Refinement rounds at most. None by default: on cap12_edit the rounds its judge keeps bring
    // the held-out frames from 0.72 to 1.49 px (one lost) and the face 0.2 dB lower, though the
    // whole video tracks better (0 lost, 8 without); franck's one round is undone (docs/build.md).
    int rounds = 0;
    double stop_move_px = 0.1;    // stop when the marks moved less than this on average
    bool point_regressor = false; // move each refit's points by a regressor trained on the marks
    TrainOptions train = defaultTraining();  // colour, mode counts; the mesh is the template's

    // Measured on the two bundled videos (docs/build.md, scripts/build-bench.sh): 98% of the
    // shape variance keeps the rarer expressions a video's few frames show (franck's pursed lips
    // were lost with 95%), and 12 appearance modes give the face 0.7 dB more than 8 with the
    // avatar stream at 1.5-1.6 kbit/s (16: 0.4 dB more again, 1.65-1.81 kbit/s, and a third more
    // of the board's texture work).
    static TrainOptions defaultTraining()
    {
        TrainOptions t;
        t.color = true;
        t.shape_modes.share = 0.98;
        t.appearance_modes.count = 12;
        return t;
    }
};

// A frame's name in file names and messages: frame_00042 (0-based, as the source counts).
std::string frameName(long frame);

// One frame the analysis kept: the face cropped with a margin, its generic marks in the crop.
struct Candidate {
    long frame = 0;         // index in the source, 0-based
    cv::Point2i offset;     // the crop's top-left corner in the frame
    cv::Mat crop;           // RGB, CV_8UC3
    Shape generic;          // the landmarker's points, crop pixels
    double score = 0;       // the detector's confidence (carried frames: the last detection's)
    double sharpness = 0;   // variance of the Laplacian inside the face
    FaceMeasures measures;
};

struct AnalysisSummary {
    long frames = 0;                          // frames read
    std::map<std::string, long> rejected;     // reason -> frames
    std::vector<long> several_faces;          // frames where a second face as large was found
    long detections = 0;                      // detector runs
    long thinned = 0;                         // candidates dropped to bound memory
};

class FrameAnalyser {
public:
    FrameAnalyser(GenericLandmarker& landmarker, const BuildOptions& options);
    // `rgb`: CV_8UC3; frames in order.
    void add(long index, const cv::Mat& rgb);
    const std::vector<Candidate>& candidates() const { return candidates_; }
    std::vector<Candidate>& candidates() { return candidates_; }
    const AnalysisSummary& summary() const { return summary_; }

private:
    bool landmarksOf(const cv::Mat& grey, Shape& points, double& score, cv::Rect2d& box);
    cv::Rect2d carriedBox(const Shape& points) const;
    void learnBox(const Shape& points, const cv::Rect2d& box);
    void keep(long index, const cv::Mat& rgb, const cv::Mat& grey, const Shape& points, double score);
    void thin();
    void reject(const std::string& reason) { ++summary_.rejected[reason]; }

    GenericLandmarker& landmarker_;
    BuildOptions options_;
    std::vector<Candidate> candidates_;
    AnalysisSummary summary_;
    Shape previous_;          // the last frame's points (empty: detect)
    double previous_score_ = 0;
    long since_detection_ = 0;
    // The detector's box relative to the points' centroid and RMS radius, averaged over detections.
    double box_dx_ = 0, box_dy_ = 0, box_size_ = 0;
    long box_samples_ = 0;
    long stride_ = 1;         // keep every stride_-th usable frame once thinned
};

struct Coverage {
    double turn_min = 0, turn_max = 0, nod_min = 0, nod_max = 0, roll_min = 0, roll_max = 0;
    double mouth_max = 0, eyes_min = 0, eyes_median = 0, brows_max = 0, brows_median = 0;
    bool blink = false, mouth_open = false;
    std::vector<std::string> missing;  // "no frame with the eyes closed", ...
};

struct FrameChoice {
    std::vector<int> chosen;       // indices into the candidates, in frame order
    std::vector<int> validation;   // unchosen candidates that judge the refinement
    std::map<std::string, long> rejected;  // reason -> candidates refused at this step
    Coverage coverage;
};

FrameChoice chooseFrames(const std::vector<Candidate>& candidates, const BuildOptions& options);

struct RoundReport {
    double moved_px = 0;            // mean point move of the chosen frames' marks this round
    double validation_residual = 0; // mean fit residual on the validation frames after the round
    int validation_lost = 0;
    int dropped = 0;                // chosen frames whose fit was lost (taken out of training)
    bool undone = false;            // made the validation worse: the previous marks kept
};

struct BuildResult {
    AamModel model;
    TrainReport train_report;
    std::vector<int> trained;       // candidates the model was trained on
    std::vector<Shape> marks;       // their final marks, crop pixels
    double initial_validation_residual = 0;
    int initial_validation_lost = 0;
    std::vector<RoundReport> rounds;
    bool refinement_skipped = false;  // every usable frame trained on: none left to judge a round
    // The model's named expressions (open, blink, brows, turn-left, turn-right) and the frame
    // each was taken from.
    std::vector<long> expression_frames;
};

using BuildProgress = std::function<void(const std::string& stage, int done, int total)>;

BuildResult buildModel(const std::vector<Candidate>& candidates, const FrameChoice& choice, const BuildOptions& options,
                       const BuildProgress& progress = {});

}  // namespace aam::build
