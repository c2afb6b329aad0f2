#include "patch_refine.h"

#include "procrustes.h"
#include "shape_check.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace aam::annotate {

namespace {

// The peak of a correlation map to a tenth of a pixel: a parabola through it and its neighbours.
cv::Point2d subPixelPeak(const cv::Mat& score, cv::Point at)
{
    auto offset = [](double left, double centre, double right) {
        const double d = left - 2 * centre + right;
        return d < 0 ? std::clamp(0.5 * (left - right) / d, -0.5, 0.5) : 0.0;
    };
    double dx = 0, dy = 0;
    if (at.x > 0 && at.x + 1 < score.cols)
        dx = offset(score.at<float>(at.y, at.x - 1), score.at<float>(at.y, at.x), score.at<float>(at.y, at.x + 1));
    if (at.y > 0 && at.y + 1 < score.rows)
        dy = offset(score.at<float>(at.y - 1, at.x), score.at<float>(at.y, at.x), score.at<float>(at.y + 1, at.x));
    return {at.x + dx, at.y + dy};
}

struct Match {
    cv::Point2d where;
    double score = -1;
};

// Where the patch around `mark` in `ref` (brought into the photo's pose by `to_photo`) is found
// within `search` pixels of `guess` in the photo.
Match findPatch(const cv::Mat& photo, const MarkedReference& ref, const Similarity& to_photo, cv::Point2d mark,
                cv::Point2d guess, const PatchRefineOptions& o)
{
    const int h = o.half_patch, size = 2 * h + 1;
    // Patch pixel (u, v) shows ref at to_photo^-1(to_photo(mark) + (u - h, v - h)).
    const Similarity back = inverseSimilarity(to_photo);
    const double mx = to_photo.a * mark.x - to_photo.b * mark.y + to_photo.tx;
    const double my = to_photo.b * mark.x + to_photo.a * mark.y + to_photo.ty;
    cv::Matx23d map(back.a, -back.b, 0, back.b, back.a, 0);
    map(0, 2) = back.a * (mx - h) - back.b * (my - h) + back.tx;
    map(1, 2) = back.b * (mx - h) + back.a * (my - h) + back.ty;
    cv::Mat patch;
    cv::warpAffine(ref.grey, patch, map, cv::Size(size, size), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_REPLICATE);
    // The search window: centred on the guess, rounded to whole pixels.
    const int gx = int(std::lround(guess.x)), gy = int(std::lround(guess.y));
    const cv::Rect window(gx - h - o.search, gy - h - o.search, size + 2 * o.search, size + 2 * o.search);
    if ((window & cv::Rect(0, 0, photo.cols, photo.rows)) != window)
        return {};
    cv::Mat score;
    cv::matchTemplate(photo(window), patch, score, cv::TM_CCOEFF_NORMED);
    double best = 0;
    cv::Point at;
    cv::minMaxLoc(score, nullptr, &best, nullptr, &at);
    // A peak on the window's edge may lie beyond it: not a match.
    if (at.x == 0 || at.y == 0 || at.x == score.cols - 1 || at.y == score.rows - 1)
        return {};
    const cv::Point2d peak = subPixelPeak(score, at);
    return {{window.x + peak.x + h, window.y + peak.y + h}, best};
}

}  // namespace

Shape refineByPatches(const cv::Mat& photo, const Shape& fitted, const std::vector<const MarkedReference*>& all,
                      const PatchRefineOptions& o, std::vector<bool>* moved)
{
    const int n = pointCount(fitted);
    Shape out = fitted;
    if (moved)
        moved->assign(std::size_t(n), false);
    // The references most alike in shape: a face turned or smiling the same way looks the same.
    std::vector<std::pair<double, const MarkedReference*>> ranked;
    for (const MarkedReference* r : all)
        if (pointCount(r->marks) == n)
            ranked.push_back({procrustesDistance(r->marks, fitted), r});
    std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    if (int(ranked.size()) > o.references)
        ranked.resize(std::size_t(o.references));
    if (ranked.empty())
        return out;
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(n);
    std::vector<Similarity> to_photo;
    for (const auto& [distance, r] : ranked)
        to_photo.push_back(alignSimilarity(r->marks, fitted, ones));
    for (int k = 0; k < n; ++k) {
        const cv::Point2d guess(fitted[2 * k], fitted[2 * k + 1]);
        std::vector<cv::Point2d> found;
        for (std::size_t i = 0; i < ranked.size(); ++i) {
            const MarkedReference& r = *ranked[i].second;
            const Match m = findPatch(photo, r, to_photo[i], {r.marks[2 * k], r.marks[2 * k + 1]}, guess, o);
            if (m.score >= o.min_score)
                found.push_back(m.where);
        }
        // At least two references, and all of them agreeing: one lone match may be a look-alike.
        if (found.size() < std::min<std::size_t>(2, ranked.size()))
            continue;
        cv::Point2d mean = std::accumulate(found.begin(), found.end(), cv::Point2d()) / double(found.size());
        const bool agree = std::all_of(found.begin(), found.end(), [&](cv::Point2d p) {
            return std::hypot(p.x - mean.x, p.y - mean.y) <= o.max_spread;
        });
        if (!agree)
            continue;
        out[2 * k] = mean.x;
        out[2 * k + 1] = mean.y;
        if (moved)
            (*moved)[std::size_t(k)] = true;
    }
    return out;
}

}  // namespace aam::annotate
