#include "proposer.h"

#include "detect.h"
#include "error.h"
#include "generic_landmarker.h"
#include "procrustes.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

namespace aam::annotate {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point begin)
{
    return std::chrono::duration<double, std::milli>(Clock::now() - begin).count();
}

// How much more a point the person fixed counts than another when the start is made through
// them (the others are only where the fit should begin) and after the fit (the others are the
// fit's: they count too). Chosen on annotate_proposal_test.cpp's photo; docs/annotate.md.
constexpr double kStartFixedWeight = 1e4;
// 1: 4.04 px for the other points, 3: 3.98, 10: 3.89, 30: 4.09 (as without fixed points),
// 100: 5.06 (the fit's information is lost), 10^4: 9.84 (only the model through them).
constexpr double kFinalFixedWeight = 10;

// Of two fits of one model to one photo: a converged one before one that is not, then the lower
// residual (the same model's texture error, so comparable).
bool betterFit(const fit::FitResult& a, const fit::FitResult& b)
{
    if (a.converged != b.converged)
        return a.converged;
    return a.residual < b.residual;
}

// `moved` with the points in `fixed` put back where `held` has them: what the person placed stays.
Shape holdFixed(Shape moved, const Shape& held, const std::vector<int>& fixed)
{
    for (int k : fixed) {
        moved[2 * k] = held[2 * k];
        moved[2 * k + 1] = held[2 * k + 1];
    }
    return moved;
}

}  // namespace

Shape shapeThroughFixed(const AamModel& model, const Shape& points, const std::vector<int>& fixed, double fixed_weight)
{
    const int n = model.pointCount();
    const LinearModel& sm = model.shape;
    // Every point counts once, a fixed one kFixedWeight times; a point with no value (NaN: not
    // placed) not at all.
    Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
    for (int k : fixed)
        w[k] = fixed_weight;
    Shape known = points;
    for (int k = 0; k < n; ++k)
        if (!std::isfinite(points[2 * k]) || !std::isfinite(points[2 * k + 1])) {
            w[k] = 0;
            known[2 * k] = known[2 * k + 1] = 0;
        }
    Eigen::VectorXd wc(2 * n);
    for (int k = 0; k < n; ++k)
        wc[2 * k] = wc[2 * k + 1] = w[k];
    // The modes' prior: a point is taken as measured to about one reference pixel.
    const Eigen::VectorXd precision = sm.variances.cwiseInverse();
    const Mat normal = sm.basis.transpose() * wc.asDiagonal() * sm.basis + Mat(precision.asDiagonal());
    const Eigen::LDLT<Mat> solver(normal);
    const Eigen::VectorXd sd = sm.variances.cwiseSqrt();
    Shape frame_shape = sm.mean;
    Similarity to_frame;
    // Pose and modes alternately: each step can only lower the weighted distance.
    for (int round = 0; round < 15; ++round) {
        to_frame = alignSimilarity(known, frame_shape, w);
        const Shape target = applySimilarity(to_frame, known);
        Eigen::VectorXd b = solver.solve(sm.basis.transpose() * wc.cwiseProduct(target - sm.mean));
        b = b.cwiseMax(-3 * sd).cwiseMin(3 * sd);
        frame_shape = sm.mean + sm.basis * b;
    }
    return holdFixed(applySimilarity(inverseSimilarity(to_frame), frame_shape), points, fixed);
}

Proposer::Proposer(ProposerOptions options) : options_(std::move(options))
{
    // A fit's products are small; Eigen's threads would only wait for each other (as `aam fit`).
    Eigen::setNbThreads(1);
    worker_ = std::thread([this] { work(); });
}

Proposer::~Proposer()
{
    {
        std::lock_guard lock(mutex_);
        quit_ = true;
    }
    changed_.notify_all();
    worker_.join();
}

void Proposer::useModelFile(const std::string& path)
{
    auto pm = std::make_shared<ProposalModel>();
    pm->model = loadModel(path);
    pm->fit = fit::buildFitModel(pm->model);
    pm->source = "model " + std::filesystem::path(path).filename().string();
    std::lock_guard lock(mutex_);
    model_ = std::move(pm);
    from_file_ = true;
}

void Proposer::train(std::vector<AnnotatedImage> marked)
{
    {
        std::lock_guard lock(mutex_);
        pending_ = std::move(marked);
    }
    changed_.notify_all();
}

namespace {

// A marked photo as read for training: the model's grey levels and the regressor's.
struct TrainingPhoto {
    std::string path;
    cv::Mat grey;  // CV_8UC1
    Shape marks;   // its saved points, photo pixels
};

// The marked photos in grey with their marks; unreadable ones left out.
std::vector<TrainingPhoto> readMarked(const std::vector<AnnotatedImage>& images)
{
    std::vector<TrainingPhoto> out;
    for (const AnnotatedImage& image : images) {
        try {
            cv::Mat grey;
            AnnotatedImage read = readAnnotatedImage(image.image_path, image.landmark_path, &grey, 1);
            out.push_back({image.image_path, grey, read.points});
        } catch (const std::exception&) {
            // changed or removed since it was listed: the next save reads the folder again
        }
    }
    return out;
}

fit::PointRegressor trainRegressor(const std::vector<TrainingPhoto>& marked, const fit::PointRegressorOptions& o)
{
    std::vector<cv::Mat> greys;
    std::vector<Shape> marks;
    for (const TrainingPhoto& m : marked) {
        greys.push_back(m.grey);
        marks.push_back(m.marks);
    }
    return fit::trainPointRegressor(greys, marks, o);
}

}  // namespace

void Proposer::work()
{
    std::unique_lock lock(mutex_);
    for (;;) {
        changed_.wait(lock, [this] { return quit_ || pending_; });
        if (quit_)
            return;
        std::vector<AnnotatedImage> images = std::move(*pending_);
        pending_.reset();
        busy_ = true;
        const bool from_file = from_file_;
        lock.unlock();
        std::shared_ptr<ProposalModel> pm;
        std::shared_ptr<fit::PointRegressor> regressor;
        std::string error;
        const std::vector<TrainingPhoto> marked = readMarked(images);
        try {
            const auto begin = Clock::now();
            images.clear();
            for (const TrainingPhoto& r : marked) {
                AnnotatedImage image;
                image.image_path = r.path;
                image.name = std::filesystem::path(r.path).stem().string();
                image.width = r.grey.cols;
                image.height = r.grey.rows;
                image.points = r.marks;
                images.push_back(std::move(image));
            }
            if (!from_file) {  // with a model file only the regressor changes
                if (images.size() < 2)
                    fail("fewer than two marked photos can be read");
                // The photos were just decoded for the regressor: grey models train on those.
                const ImageSource decoded = [&](const AnnotatedImage& image, int channels) {
                    const std::size_t i = std::size_t(&image - images.data());
                    return channels == 1 && i < marked.size() ? marked[i].grey : loadImage(image.image_path, channels);
                };
                pm = std::make_shared<ProposalModel>();
                TrainReport report;
                pm->model = aam::train(images, options_.train, report, {}, decoded);
                pm->fit = fit::buildFitModel(pm->model);
                pm->photos = int(images.size());
                pm->source = "trained on " + std::to_string(images.size()) + " marked photos";
                pm->train_ms = msSince(begin);
            }
        } catch (const std::exception& e) {
            error = e.what();
            pm.reset();
        }
        // The point regressor of the same photos (a model file's proposals are refined by it too).
        if (options_.regress && marked.size() >= 2) {
            try {
                const auto begin = Clock::now();
                regressor = std::make_shared<fit::PointRegressor>(trainRegressor(marked, options_.regressor));
                if (pm)
                    pm->train_ms += msSince(begin);
            } catch (const std::exception& e) {
                error = "the point regressor: " + std::string(e.what());
            }
        }
        lock.lock();
        busy_ = false;
        error_ = error;
        regressor_ = std::move(regressor);
        if (pm) {
            model_ = std::move(pm);
            ++trainings_;
        }
        changed_.notify_all();
    }
}

std::shared_ptr<const ProposalModel> Proposer::current() const
{
    std::lock_guard lock(mutex_);
    return model_;
}

Proposer::Status Proposer::status() const
{
    std::lock_guard lock(mutex_);
    Status s;
    s.has_model = bool(model_);
    s.photos = model_ ? model_->photos : 0;
    s.source = model_ ? model_->source : "";
    s.last_train_ms = model_ ? model_->train_ms : 0;
    s.training = busy_ || pending_.has_value();
    s.trainings = trainings_;
    s.error = error_;
    return s;
}

void Proposer::waitIdle() const
{
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [this] { return !busy_ && !pending_; });
}

Proposal Proposer::propose(const std::string& photo_path, const ProposalStart& start) const
{
    std::shared_ptr<const ProposalModel> pm;
    std::shared_ptr<const fit::PointRegressor> regressor;
    {
        std::lock_guard lock(mutex_);
        pm = model_;
        regressor = regressor_;
    }
    if (!pm)
        fail("no model to propose points with yet");
    const auto begin = Clock::now();
    const AamModel& model = pm->model;
    const cv::Mat photo = loadImage(photo_path, model.channels);
    const fit::ImagePyramid pyramid = fit::buildPyramid(pm->fit, photo, photo_path);
    const int n = model.pointCount();
    fit::FitResult r;
    Shape points;
    Proposal p;
    switch (start.kind) {
    case ProposalStart::Kind::Automatic:
        r = fit::fitAutomatic(pm->fit, pyramid, options_.fit);
        points = r.points;
        break;
    case ProposalStart::Kind::Box:
        r = fit::fitFrom(pm->fit, pyramid, fit::meanShapeInBox(model, start.box), options_.fit);
        points = r.points;
        break;
    case ProposalStart::Kind::Points: {
        if (pointCount(start.points) != n)
            fail("the start has " + std::to_string(pointCount(start.points)) + " points, the model " +
                 std::to_string(n));
        if (start.fixed.empty()) {
            r = fit::fitFrom(pm->fit, pyramid, start.points, options_.fit);
            if (start.or_automatic) {
                fit::FitResult automatic = fit::fitAutomatic(pm->fit, pyramid, options_.fit);
                if (betterFit(automatic, r)) {
                    r = std::move(automatic);
                    p.automatic = true;
                }
            }
            points = r.points;
        } else {
            // Through the fixed points, fitted, and through them again: the fit moves the
            // others, the last solve brings the shape back onto the person's points.
            r = fit::fitFrom(pm->fit, pyramid, shapeThroughFixed(model, start.points, start.fixed, kStartFixedWeight),
                             options_.fit);
            points = shapeThroughFixed(model, holdFixed(r.points, start.points, start.fixed), start.fixed,
                                       kFinalFixedWeight);
        }
        break;
    }
    }
    const cv::Mat grey = greyOf(photo);
    if (regressor && regressor->pointCount() == n) {
        points = holdFixed(fit::applyPointRegressor(*regressor, grey, points), points, start.fixed);
        p.regressed = true;
    }
    p.points = points;
    p.residual = r.residual;
    p.converged = r.converged;
    p.good = r.converged && r.residual <= options_.good_residual;
    p.iterations = r.iterations;
    p.model_photos = pm->photos;
    p.model_source = pm->source;
    p.milliseconds = msSince(begin);
    return p;
}

GenericProposer::GenericProposer(std::string predictor_path) : path_(std::move(predictor_path)) {}

GenericProposer::~GenericProposer() = default;

bool GenericProposer::loaded() const
{
    std::lock_guard lock(mutex_);
    return bool(landmarker_);
}

std::string GenericProposer::source() const
{
    std::lock_guard lock(mutex_);
    return "generic landmarks (" + (landmarker_ ? landmarker_->name() : std::string("dlib")) + ")";
}

std::optional<Proposal> GenericProposer::propose(const std::string& photo_path)
{
    const auto begin = Clock::now();
    const cv::Mat grey = loadImage(photo_path, 1);  // outside the lock: reading a photo is not dlib's
    std::lock_guard lock(mutex_);
    if (!landmarker_) {
        if (!error_.empty())
            fail(error_);
        try {
            landmarker_ = build::openDlibLandmarker(path_.empty() ? build::defaultLandmarkerModel() : path_);
        } catch (const std::exception& e) {
            error_ = std::string("the generic landmarks: ") + e.what();
            fail(error_);
        }
    }
    const std::vector<build::GenericFace> faces = landmarker_->findFaces(grey);
    if (faces.empty())
        return std::nullopt;
    Proposal p;
    p.points = faces.front().points;
    p.model_source = "generic landmarks (" + landmarker_->name() + ")";
    p.milliseconds = msSince(begin);
    return p;
}

}  // namespace aam::annotate
