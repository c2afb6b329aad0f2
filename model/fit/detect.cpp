#include "detect.h"

#include <opencv2/imgproc.hpp>
#include <algorithm>
#include <cmath>
#include <string>

namespace aam::fit {

namespace {

// The photo is searched at this size (shorter side, pixels): big enough for a face of a fifth
// of the photo to be 24 pixels wide, small enough for a dozen correlations in a few ms.
constexpr double kSearchSide = 120.0;
// No face narrower than this (search pixels) is looked for: a smaller template correlates with anything.
constexpr double kMinSearchFace = 12.0;

// Why the search found no candidate at all (the result then has no points).
std::string noPlaceReason(const ImagePyramid& pyramid)
{
    const std::string size = std::to_string(pyramid.width()) + "x" + std::to_string(pyramid.height());
    if (std::min(pyramid.width(), pyramid.height()) < kMinSearchFace)
        return "the photo (" + size + ") is too small to hold the face (the automatic start looks for faces " +
               std::to_string(int(kMinSearchFace)) + " pixels wide and more)";
    return "the automatic start found no place in the photo (" + size + ") for the face";
}

cv::Mat searchImage(const ImagePyramid& pyramid, double& scale)
{
    const cv::Mat& full = pyramid.levels[0];
    scale = std::min(1.0, kSearchSide / std::min(full.cols, full.rows));
    // The pyramid's own levels are already blurred and halved: start from the nearest above.
    std::size_t level = 0;
    while (level + 1 < pyramid.levels.size() && std::ldexp(1.0, -int(level + 1)) >= scale)
        ++level;
    // Only that level is made grey (a colour model fitting all channels), not the full photo.
    cv::Mat base = pyramid.levels[level];
    if (base.channels() == 3)
        cv::cvtColor(base, base, cv::COLOR_RGB2GRAY);
    cv::Mat out;
    cv::resize(base, out, cv::Size(int(std::lround(full.cols * scale)), int(std::lround(full.rows * scale))), 0, 0,
               cv::INTER_AREA);
    return out;
}

// Up to `count` local maxima of a correlation map (place, correlation), each suppressing a
// disc around it.
std::vector<std::pair<cv::Point, double>> peaks(cv::Mat map, int count, int radius)
{
    std::vector<std::pair<cv::Point, double>> out;
    for (int i = 0; i < count; ++i) {
        double best;
        cv::Point at;
        cv::minMaxLoc(map, nullptr, &best, nullptr, &at);
        if (!(best > -1))
            break;
        out.emplace_back(at, best);
        cv::circle(map, at, radius, cv::Scalar(-2), cv::FILLED);
    }
    return out;
}

bool overlaps(const FaceCandidate& a, const FaceCandidate& b)
{
    const double ax = a.box.x + a.box.width / 2, ay = a.box.y + a.box.height / 2;
    const double bx = b.box.x + b.box.width / 2, by = b.box.y + b.box.height / 2;
    const double ratio = a.box.width / b.box.width;
    return std::hypot(ax - bx, ay - by) < 0.3 * std::min(a.box.width, b.box.width) && ratio < 1.4 && ratio > 1 / 1.4;
}

}  // namespace

std::vector<FaceCandidate> findFaceCandidates(const FitModel& fm, const ImagePyramid& pyramid,
                                              const DetectOptions& options)
{
    double scale = 1;
    const cv::Mat search = searchImage(pyramid, scale);
    const double aspect = double(fm.mean_face.rows) / fm.mean_face.cols;
    const double shorter = std::min(search.cols, search.rows);
    std::vector<FaceCandidate> all;
    for (double width = std::max(kMinSearchFace, options.min_face_share * shorter); width <= options.max_face_share * shorter;
         width *= options.scale_step) {
        const cv::Size size(int(std::lround(width)), int(std::lround(width * aspect)));
        if (size.width > search.cols || size.height > search.rows)
            break;
        cv::Mat templ, map;
        cv::resize(fm.mean_face, templ, size, 0, 0, cv::INTER_AREA);
        cv::matchTemplate(search, templ, map, cv::TM_CCOEFF_NORMED);
        for (const auto& [p, score] : peaks(map, 3, std::max(2, size.width / 2))) {
            FaceCandidate c;
            c.box = cv::Rect2d(p.x / scale, p.y / scale, size.width / scale, size.height / scale);
            c.score = score;
            all.push_back(c);
        }
    }
    std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.score > b.score; });
    std::vector<FaceCandidate> kept;
    for (const FaceCandidate& c : all) {
        if (int(kept.size()) >= options.candidates)
            break;
        if (std::none_of(kept.begin(), kept.end(), [&](const FaceCandidate& k) { return overlaps(c, k); }))
            kept.push_back(c);
    }
    return kept;
}

FitResult fitAutomatic(const FitModel& fm, const ImagePyramid& pyramid, const FitOptions& options,
                       const DetectOptions& detect, std::vector<FaceCandidate>* tried)
{
    std::vector<FaceCandidate> candidates = findFaceCandidates(fm, pyramid, detect);
    FitOptions coarse = options;
    coarse.first_level = 0;
    coarse.last_level = 0;
    FitResult best;
    best.residual = std::numeric_limits<double>::infinity();
    best.reason = candidates.empty() ? noPlaceReason(pyramid) : "no place in the photo resembles the face";
    FitTimes spent;
    for (FaceCandidate& c : candidates) {
        const FitResult r = fitFrom(fm, pyramid, meanShapeInBox(*fm.model, c.box), coarse);
        spent.warp += r.times.warp;
        spent.error += r.times.error;
        spent.solve += r.times.solve;
        spent.update += r.times.update;
        spent.shape3d += r.times.shape3d;
        spent.total += r.times.total;
        c.score = r.residual;
        if (r.residual < best.residual)
            best = r;
    }
    if (tried)
        *tried = candidates;
    if (!std::isfinite(best.residual)) {
        best.times = spent;
        return best;
    }
    FitResult result = fitFrom(fm, pyramid, best.points, options);
    result.iterations += best.iterations;
    result.times.warp += spent.warp;
    result.times.error += spent.error;
    result.times.solve += spent.solve;
    result.times.update += spent.update;
    result.times.shape3d += spent.shape3d;
    result.times.total += spent.total;
    return result;
}

}  // namespace aam::fit
