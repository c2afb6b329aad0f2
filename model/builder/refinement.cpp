// Step 3 of `aam build`: the person's model from the chosen frames' generic marks, refined by
// fitting them with that model until the marks stop moving.
#include "model_builder.h"

#include "error.h"
#include "detect.h"
#include "fitter.h"
#include "point_regressor.h"
#include "projection.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace aam::build {

namespace {

// The candidates' crops as a model reads them: RGB as they are, grey made once for each frame
// the build uses (every round trains on, fits and judges the same frames again).
class CropImages {
public:
    CropImages(const std::vector<Candidate>& c, const FrameChoice& choice) : c_(c), grey_(c.size())
    {
        for (const std::vector<int>* frames : {&choice.chosen, &choice.validation})
            for (int i : *frames)
                if (grey_[std::size_t(i)].empty())
                    cv::cvtColor(c[std::size_t(i)].crop, grey_[std::size_t(i)], cv::COLOR_RGB2GRAY);
    }
    const Candidate& candidate(int i) const { return c_[std::size_t(i)]; }
    // Frame i's crop with `channels` values a pixel (a frame the choice named).
    const cv::Mat& image(int i, int channels) const
    {
        return channels == 3 ? c_[std::size_t(i)].crop : grey_[std::size_t(i)];
    }

private:
    const std::vector<Candidate>& c_;
    std::vector<cv::Mat> grey_;
};

AamModel trainOn(const CropImages& c, const std::vector<int>& frames, const std::vector<Shape>& marks,
                 const BuildOptions& options, TrainReport& report)
{
    std::vector<AnnotatedImage> images;
    for (std::size_t k = 0; k < frames.size(); ++k) {
        const Candidate& x = c.candidate(frames[k]);
        AnnotatedImage a;
        a.name = frameName(x.frame);
        a.image_path = std::to_string(k);  // the index into `frames`: the source below reads it
        a.width = x.crop.cols;
        a.height = x.crop.rows;
        a.points = marks[k];
        images.push_back(std::move(a));
    }
    ImageSource crops = [&](const AnnotatedImage& a, int channels) {
        return c.image(frames[std::stoul(a.image_path)], channels);
    };
    TrainOptions train_options = options.train;
    train_options.mesh = ibug68Mesh();
    report = TrainReport();
    return train(images, train_options, report, {}, crops);
}

double meanMove(const Shape& a, const Shape& b)
{
    double sum = 0;
    for (int i = 0; i < pointCount(a); ++i)
        sum += std::hypot(a[2 * i] - b[2 * i], a[2 * i + 1] - b[2 * i + 1]);
    return sum / pointCount(a);
}

// How well a model explains frames it was not trained on: each validation frame fitted as a new
// frame is met, from the automatic start; the mean residual and the count of lost fits.
void judge(const AamModel& model, const CropImages& c, const std::vector<int>& validation, double& residual, int& lost)
{
    const fit::FitModel fm = fit::buildFitModel(model);
    residual = 0;
    lost = 0;
    for (int i : validation) {
        const fit::ImagePyramid pyramid =
            fit::buildPyramid(fm, c.image(i, model.channels), frameName(c.candidate(i).frame));
        const fit::FitResult r = fit::fitAutomatic(fm, pyramid);
        residual += r.residual;
        lost += r.converged ? 0 : 1;
    }
    if (!validation.empty())
        residual /= double(validation.size());
}

// The trained frames that show the person's extremes, stored as named expressions so that a
// player's script can say "open 0.8" for any person built this way (docs/build.md).
void nameExpressions(const CropImages& c, BuildResult& result)
{
    struct Extreme {
        const char* name;
        double (*value)(const FaceMeasures&);  // the larger, the more the frame shows it
    };
    static const Extreme extremes[] = {
        {"open", [](const FaceMeasures& m) { return m.mouth_opening; }},
        {"blink", [](const FaceMeasures& m) { return -m.eye_opening; }},
        {"brows", [](const FaceMeasures& m) { return m.brow_raise; }},
        {"turn-left", [](const FaceMeasures& m) { return -m.turn; }},
        {"turn-right", [](const FaceMeasures& m) { return m.turn; }},
    };
    for (const Extreme& e : extremes) {
        std::size_t best = 0;
        for (std::size_t k = 1; k < result.marks.size(); ++k)
            if (e.value(measureFace(result.marks[k])) > e.value(measureFace(result.marks[best])))
                best = k;
        const int frame = result.trained[best];
        result.model.expressions.push_back(
            {e.name, project(result.model, c.image(frame, result.model.channels), result.marks[best]).c});
        result.expression_frames.push_back(c.candidate(frame).frame);
    }
}

}  // namespace

// The model the refinement fits with: every shape mode that is more than noise, so that a fit can
// move the marks anywhere a face goes. Fitted with the final model's fewer modes, the marks would
// be pulled into its subspace and each round would keep fewer modes than the last.
TrainOptions refiningOptions(const BuildOptions& options)
{
    TrainOptions rich = options.train;
    rich.shape_modes.count = 0;
    rich.shape_modes.share = std::max(rich.shape_modes.share, 0.995);
    return rich;
}

BuildResult buildModel(const std::vector<Candidate>& candidates, const FrameChoice& choice,
                       const BuildOptions& options, const BuildProgress& progress)
{
    auto tell = [&](const std::string& stage, int done, int total) {
        if (progress)
            progress(stage, done, total);
    };
    if (choice.chosen.size() < 2)
        fail("too few usable frames to build a model from");
    const CropImages c(candidates, choice);
    BuildResult result;
    result.trained = choice.chosen;
    for (int i : result.trained)
        result.marks.push_back(candidates[std::size_t(i)].generic);
    BuildOptions refining = options;
    refining.train = refiningOptions(options);
    tell("training on the generic marks", 0, 0);
    TrainReport report_unused;
    AamModel current = trainOn(c, result.trained, result.marks, refining, report_unused);
    // The judge sees the model a round would deliver (the final modes), not the one it fits with.
    judge(trainOn(c, result.trained, result.marks, options, report_unused), c, choice.validation,
          result.initial_validation_residual, result.initial_validation_lost);
    double best_residual = result.initial_validation_residual;
    int best_lost = result.initial_validation_lost;
    // With no frame left out of training nothing can tell a better round from a worse one: the
    // refinement would drift toward the model's own consistency unchecked (measured on the 30
    // marked cap12_edit frames as photos: 0.50 -> 0.66 px from the checked marks), so it waits.
    const int rounds = choice.validation.empty() ? 0 : options.rounds;
    result.refinement_skipped = rounds < options.rounds;
    for (int round = 0; round < rounds; ++round) {
        const std::string stage = "refining, round " + std::to_string(round + 1);
        const fit::FitModel fm = fit::buildFitModel(current);
        fit::PointRegressor regressor;
        if (options.point_regressor) {
            std::vector<cv::Mat> greys;
            for (int i : result.trained)
                greys.push_back(c.image(i, 1));
            regressor = fit::trainPointRegressor(greys, result.marks);
        }
        RoundReport report;
        std::vector<int> trained;
        std::vector<Shape> marks;
        double moved = 0;
        for (std::size_t k = 0; k < result.trained.size(); ++k) {
            tell(stage, int(k), int(result.trained.size()));
            const int frame = result.trained[k];
            const fit::ImagePyramid pyramid =
                fit::buildPyramid(fm, c.image(frame, current.channels), frameName(c.candidate(frame).frame));
            const fit::FitResult r = fit::fitFrom(fm, pyramid, result.marks[k]);
            if (!r.converged) {
                ++report.dropped;  // the person's model does not see his face there: a bad generic fit
                continue;
            }
            Shape refined = regressor.empty() ? r.points : fit::applyPointRegressor(regressor, c.image(frame, 1), r.points);
            moved += meanMove(refined, result.marks[k]);
            trained.push_back(result.trained[k]);
            marks.push_back(refined);
        }
        tell(stage, int(result.trained.size()), int(result.trained.size()));
        if (trained.size() < 2)
            break;
        report.moved_px = moved / double(trained.size());
        AamModel model = trainOn(c, trained, marks, refining, report_unused);
        judge(trainOn(c, trained, marks, options, report_unused), c, choice.validation, report.validation_residual,
              report.validation_lost);
        // A round is kept when it loses no more validation frames and explains them no worse.
        report.undone = report.validation_lost > best_lost ||
                        (report.validation_lost == best_lost && report.validation_residual > best_residual);
        result.rounds.push_back(report);
        if (report.undone)
            break;
        best_residual = report.validation_residual;
        best_lost = report.validation_lost;
        current = std::move(model);
        result.trained = std::move(trained);
        result.marks = std::move(marks);
        if (report.moved_px < options.stop_move_px)
            break;
    }
    tell("training the model", 0, 0);
    result.model = trainOn(c, result.trained, result.marks, options, result.train_report);
    nameExpressions(c, result);
    return result;
}

}  // namespace aam::build
