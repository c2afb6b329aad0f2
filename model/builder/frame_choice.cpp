// Step 2 of `aam build`: the frames that cover the person, not every k-th frame.
#include "model_builder.h"

#include "procrustes.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <set>

namespace aam::build {

namespace {

double median(std::vector<double> v)
{
    if (v.empty())
        return 0;
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
}

// Mean point distance between two shapes of one face, in eye distances.
double shapeDistance(const Shape& a, const Shape& b, double eye_distance)
{
    double sum = 0;
    for (int i = 0; i < pointCount(a); ++i)
        sum += std::hypot(a[2 * i] - b[2 * i], a[2 * i + 1] - b[2 * i + 1]);
    return eye_distance > 0 ? sum / pointCount(a) / eye_distance : 0;
}

Shape framePoints(const Candidate& c)
{
    Shape s = c.generic;
    for (int i = 0; i < pointCount(s); ++i) {
        s[2 * i] += c.offset.x;
        s[2 * i + 1] += c.offset.y;
    }
    return s;
}

// A frame whose points leap away from both neighbours while the neighbours agree: the
// landmarker slipped for one frame (a face does not move there and back in 80 ms).
std::vector<bool> jumps(const std::vector<Candidate>& c)
{
    constexpr double kNeighboursAgree = 0.05, kLeap = 0.15;
    constexpr long kNeighbourFrames = 3;
    std::vector<bool> jumped(c.size(), false);
    for (std::size_t i = 1; i + 1 < c.size(); ++i) {
        if (c[i].frame - c[i - 1].frame > kNeighbourFrames || c[i + 1].frame - c[i].frame > kNeighbourFrames)
            continue;
        const Shape before = framePoints(c[i - 1]), here = framePoints(c[i]), after = framePoints(c[i + 1]);
        const double eye = c[i].measures.eye_distance;
        jumped[i] = shapeDistance(before, after, eye) < kNeighboursAgree && shapeDistance(here, before, eye) > kLeap &&
                    shapeDistance(here, after, eye) > kLeap;
    }
    return jumped;
}

// Rows of `data` (one a frame) projected on their principal directions that explain `share` of
// the variance (at most `max_modes`), each scaled to unit variance.
Eigen::MatrixXd whitenedModes(const Eigen::MatrixXd& data, double share, int max_modes)
{
    const Eigen::MatrixXd centred = data.rowwise() - data.colwise().mean();
    const Eigen::MatrixXd covariance = centred.transpose() * centred / std::max<double>(1, double(data.rows() - 1));
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance);
    const Eigen::VectorXd values = eigen.eigenvalues().reverse();
    const Eigen::MatrixXd vectors = eigen.eigenvectors().rowwise().reverse();
    const double total = std::max(values.sum(), 1e-12);
    int keep = 0;
    double explained = 0;
    while (keep < max_modes && keep < values.size() && explained < share * total && values[keep] > 1e-12 * total)
        explained += values[keep++];
    Eigen::MatrixXd modes = centred * vectors.leftCols(keep);
    for (int k = 0; k < keep; ++k)
        modes.col(k) /= std::sqrt(values[k]);
    return modes;
}

// How the face looks, in a tiny patch aligned by its points: teeth showing, eyes shut, the
// light. Normalised to zero mean and unit variance so that brightness alone does not count.
Eigen::RowVectorXd appearancePatch(const Candidate& c, const Shape& target, int size)
{
    const Similarity t = alignSimilarity(c.generic, target, Eigen::VectorXd::Ones(pointCount(target)));
    const cv::Matx23d warp(t.a, -t.b, t.tx, t.b, t.a, t.ty);
    cv::Mat grey, patch;
    cv::cvtColor(c.crop, grey, cv::COLOR_RGB2GRAY);
    cv::warpAffine(grey, patch, warp, cv::Size(size, size), cv::INTER_AREA, cv::BORDER_REPLICATE);
    patch.convertTo(patch, CV_64F);
    cv::Scalar mean, sd;
    cv::meanStdDev(patch, mean, sd);
    Eigen::RowVectorXd row(size * size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
            row[y * size + x] = (patch.at<double>(y, x) - mean[0]) / std::max(sd[0], 1e-6);
    return row;
}

// Every usable candidate as a point in shape and texture space.
Eigen::MatrixXd features(const std::vector<Candidate>& c, const std::vector<int>& usable, const ProcrustesResult& gpa)
{
    constexpr int kPatch = 24, kTextureModes = 6;
    constexpr double kTextureWeight = 0.5;  // shape (pose, expression) leads; the light follows
    const int n = int(usable.size());
    Eigen::MatrixXd shapes(n, gpa.mean.size());
    for (int i = 0; i < n; ++i)
        shapes.row(i) = gpa.aligned[std::size_t(i)].transpose();
    // The mean shape placed in the patch, its width 80% of the patch.
    Shape target = gpa.mean;
    double x0 = 1e9, x1 = -1e9;
    for (int k = 0; k < pointCount(target); ++k)
        x0 = std::min(x0, target[2 * k]), x1 = std::max(x1, target[2 * k]);
    target *= 0.8 * kPatch / (x1 - x0);
    for (int k = 0; k < pointCount(target); ++k)
        target[2 * k] += kPatch / 2.0, target[2 * k + 1] += kPatch / 2.0;
    Eigen::MatrixXd patches(n, kPatch * kPatch);
    for (int i = 0; i < n; ++i)
        patches.row(i) = appearancePatch(c[std::size_t(usable[std::size_t(i)])], target, kPatch);
    const Eigen::MatrixXd shape_modes = whitenedModes(shapes, 0.95, 20);
    const Eigen::MatrixXd texture_modes = whitenedModes(patches, 0.9, kTextureModes) * kTextureWeight;
    Eigen::MatrixXd all(n, shape_modes.cols() + texture_modes.cols());
    all << shape_modes, texture_modes;
    return all;
}

// The frames that show the person's extremes, which farthest-point sampling would reach only
// by chance: each way of turning and nodding, the widest mouth, the eyes shut, the brows up.
std::vector<int> extremes(const std::vector<Candidate>& c, const std::vector<int>& usable)
{
    std::set<int> picked;
    auto pick = [&](auto value, bool largest) {
        int best = usable.front();
        for (int i : usable)
            if (largest ? value(c[std::size_t(i)]) > value(c[std::size_t(best)]) : value(c[std::size_t(i)]) < value(c[std::size_t(best)]))
                best = i;
        picked.insert(best);
    };
    pick([](const Candidate& x) { return x.measures.turn; }, true);
    pick([](const Candidate& x) { return x.measures.turn; }, false);
    pick([](const Candidate& x) { return x.measures.nod; }, true);
    pick([](const Candidate& x) { return x.measures.nod; }, false);
    pick([](const Candidate& x) { return x.measures.roll_deg; }, true);
    pick([](const Candidate& x) { return x.measures.roll_deg; }, false);
    pick([](const Candidate& x) { return x.measures.mouth_opening; }, true);
    pick([](const Candidate& x) { return x.measures.eye_opening; }, false);
    pick([](const Candidate& x) { return x.measures.brow_raise; }, true);
    return {picked.begin(), picked.end()};
}

// Farthest-point sampling: each next frame the one farthest from every frame chosen so far.
std::vector<int> farthestPoints(const Eigen::MatrixXd& f, std::vector<int> chosen_rows, int wanted)
{
    const int n = int(f.rows());
    Eigen::VectorXd nearest = Eigen::VectorXd::Constant(n, 1e300);
    auto update = [&](int row) { nearest = nearest.cwiseMin((f.rowwise() - f.row(row)).rowwise().squaredNorm()); };
    if (chosen_rows.empty()) {
        Eigen::Index medoid;
        (f.rowwise() - f.colwise().mean()).rowwise().squaredNorm().minCoeff(&medoid);
        chosen_rows.push_back(int(medoid));
    }
    for (int row : chosen_rows)
        update(row);
    while (int(chosen_rows.size()) < std::min(wanted, n)) {
        Eigen::Index far;
        if (nearest.maxCoeff(&far) <= 0)
            break;  // every frame is a copy of one chosen
        chosen_rows.push_back(int(far));
        update(int(far));
    }
    return chosen_rows;
}

Coverage coverageOf(const std::vector<Candidate>& c, const std::vector<int>& chosen, const std::vector<int>& usable)
{
    Coverage cov;
    std::vector<double> eyes, brows;
    for (int i : usable) {
        eyes.push_back(c[std::size_t(i)].measures.eye_opening);
        brows.push_back(c[std::size_t(i)].measures.brow_raise);
    }
    cov.eyes_median = median(eyes);
    cov.brows_median = median(brows);
    const FaceMeasures& first = c[std::size_t(chosen.front())].measures;
    cov.turn_min = cov.turn_max = first.turn;
    cov.nod_min = cov.nod_max = first.nod;
    cov.roll_min = cov.roll_max = first.roll_deg;
    cov.eyes_min = first.eye_opening;
    for (int i : chosen) {
        const FaceMeasures& m = c[std::size_t(i)].measures;
        cov.turn_min = std::min(cov.turn_min, m.turn), cov.turn_max = std::max(cov.turn_max, m.turn);
        cov.nod_min = std::min(cov.nod_min, m.nod), cov.nod_max = std::max(cov.nod_max, m.nod);
        cov.roll_min = std::min(cov.roll_min, m.roll_deg), cov.roll_max = std::max(cov.roll_max, m.roll_deg);
        cov.mouth_max = std::max(cov.mouth_max, m.mouth_opening);
        cov.eyes_min = std::min(cov.eyes_min, m.eye_opening);
        cov.brows_max = std::max(cov.brows_max, m.brow_raise);
    }
    // A shut eye's aspect ratio falls to about half of the open eye's (Soukupova and Cech); dlib
    // leaves a blink's lids 2-4 px apart (cap12_edit frame 641: 0.67 of the median), hence 0.7.
    cov.blink = cov.eyes_min < 0.7 * cov.eyes_median;
    cov.mouth_open = cov.mouth_max > 0.25;
    if (!cov.blink)
        cov.missing.push_back("no frame with the eyes closed (blink once or twice while recording)");
    if (!cov.mouth_open)
        cov.missing.push_back("no frame with the mouth open wide (talk, or say 'ah')");
    if (cov.turn_min > -0.05 || cov.turn_max < 0.05)
        cov.missing.push_back(std::string("the head hardly turned to the image's ") + (cov.turn_min > -0.05 ? "left" : "right"));
    if (cov.brows_max < cov.brows_median + 0.05)
        cov.missing.push_back("no frame with the brows raised");
    return cov;
}

}  // namespace

FrameChoice chooseFrames(const std::vector<Candidate>& c, const BuildOptions& options)
{
    FrameChoice choice;
    std::vector<double> sharp;
    for (const Candidate& x : c)
        sharp.push_back(x.sharpness);
    const double sharp_floor = options.min_sharpness * median(sharp);
    const std::vector<bool> jumped = options.sequence ? jumps(c) : std::vector<bool>(c.size(), false);
    std::vector<int> steady;
    for (std::size_t i = 0; i < c.size(); ++i) {
        if (c[i].sharpness < sharp_floor)
            ++choice.rejected["blurred (under " + std::to_string(int(100 * options.min_sharpness)) + "% of the video's median sharpness)"];
        else if (jumped[i])
            ++choice.rejected["a jump from both neighbouring frames"];
        else
            steady.push_back(int(i));
    }
    if (steady.size() < 2)
        return choice;
    std::vector<Shape> shapes;
    for (int i : steady)
        shapes.push_back(c[std::size_t(i)].generic);
    const ProcrustesResult all = generalisedProcrustes(shapes, 1e-7, 50);
    std::vector<int> usable;
    std::vector<Shape> usable_shapes;
    for (std::size_t k = 0; k < steady.size(); ++k) {
        if (foldsOver(all.aligned[k], all.mean, ibug68Mesh()))
            ++choice.rejected["a folded mesh"];
        else
            usable.push_back(steady[k]), usable_shapes.push_back(shapes[k]);
    }
    if (usable.size() < 2)
        return choice;
    const ProcrustesResult gpa = generalisedProcrustes(usable_shapes, 1e-7, 50);
    const Eigen::MatrixXd f = features(c, usable, gpa);
    std::vector<int> seed_rows;
    for (int i : extremes(c, usable))
        seed_rows.push_back(int(std::find(usable.begin(), usable.end(), i) - usable.begin()));
    std::vector<bool> taken(c.size(), false);
    for (int row : farthestPoints(f, seed_rows, options.frames))
        taken[std::size_t(usable[std::size_t(row)])] = true;
    std::vector<int> rest;
    for (int i : usable)
        (taken[std::size_t(i)] ? choice.chosen : rest).push_back(i);
    // The judges of the refinement: frames spread over the video that the model does not see.
    const int v = std::min<int>(options.validation_frames, int(rest.size()));
    for (int k = 0; k < v; ++k)
        choice.validation.push_back(rest[std::size_t((2 * k + 1) * rest.size() / (2 * std::size_t(v)))]);
    choice.coverage = coverageOf(c, choice.chosen, usable);
    return choice;
}

}  // namespace aam::build
