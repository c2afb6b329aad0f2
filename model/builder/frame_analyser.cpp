// Step 1 of `aam build`: generic landmarks for every frame, the unusable frames rejected.
#include "model_builder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace aam::build {

namespace {

cv::Rect2d pointsBox(const Shape& s)
{
    double x0 = s[0], x1 = s[0], y0 = s[1], y1 = s[1];
    for (int i = 1; i < pointCount(s); ++i) {
        x0 = std::min(x0, s[2 * i]), x1 = std::max(x1, s[2 * i]);
        y0 = std::min(y0, s[2 * i + 1]), y1 = std::max(y1, s[2 * i + 1]);
    }
    return {x0, y0, x1 - x0, y1 - y0};
}

Eigen::Vector2d centroid(const Shape& s) { return s.reshaped(2, s.size() / 2).rowwise().mean(); }

// Motion blur and defocus take the fine detail out: the variance of the Laplacian over the face.
double sharpness(const cv::Mat& grey, const cv::Rect& face)
{
    cv::Mat laplacian;
    cv::Laplacian(grey(face), laplacian, CV_32F);
    cv::Scalar mean, sd;
    cv::meanStdDev(laplacian, mean, sd);
    return sd[0] * sd[0];
}

// A second face at least this share of the first's width: another person, not a poster's
// thumbnail in the background.
constexpr double kSecondFaceShare = 0.6;
// A carried face that moved or grew more than this since the previous frame is detected again.
constexpr double kCarryDriftShare = 0.25;

}  // namespace

std::string frameName(long frame)
{
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05ld", frame);
    return name;
}

FrameAnalyser::FrameAnalyser(GenericLandmarker& landmarker, const BuildOptions& options)
    : landmarker_(landmarker), options_(options)
{
}

cv::Rect2d FrameAnalyser::carriedBox(const Shape& points) const
{
    const Eigen::Vector2d c = centroid(points);
    const double r = rmsRadius(points), size = box_size_ * r;
    return {c.x() + box_dx_ * r - size / 2, c.y() + box_dy_ * r - size / 2, size, size};
}

void FrameAnalyser::learnBox(const Shape& points, const cv::Rect2d& box)
{
    const Eigen::Vector2d c = centroid(points);
    const double r = rmsRadius(points);
    if (r <= 0)
        return;
    const double n = double(++box_samples_);
    box_dx_ += ((box.x + box.width / 2 - c.x()) / r - box_dx_) / n;
    box_dy_ += ((box.y + box.height / 2 - c.y()) / r - box_dy_) / n;
    box_size_ += ((box.width + box.height) / 2 / r - box_size_) / n;
}

// The frame's points: carried from the previous frame's face when one was found lately and the
// carried face did not drift, detected otherwise. False when no face was found.
bool FrameAnalyser::landmarksOf(const cv::Mat& grey, Shape& points, double& score, cv::Rect2d& box)
{
    const bool carry = options_.sequence && previous_.size() > 0 && box_samples_ > 0 &&
                       since_detection_ + 1 < options_.detect_every;
    if (carry) {
        box = carriedBox(previous_);
        points = landmarker_.landmarksIn(grey, box);
        const double r0 = rmsRadius(previous_), r1 = rmsRadius(points);
        const bool drifted = (centroid(points) - centroid(previous_)).norm() > kCarryDriftShare * r0 ||
                             std::abs(r1 - r0) > kCarryDriftShare * r0;
        if (!drifted) {
            ++since_detection_;
            score = previous_score_;
            return true;
        }
    }
    ++summary_.detections;
    since_detection_ = 0;
    std::vector<GenericFace> faces = landmarker_.findFaces(grey);
    if (faces.empty())
        return false;
    for (std::size_t i = 1; i < faces.size(); ++i)
        if (faces[i].box.width >= kSecondFaceShare * faces[0].box.width) {
            summary_.several_faces.push_back(summary_.frames - 1);
            break;
        }
    points = faces[0].points;
    score = faces[0].score;
    box = faces[0].box;
    learnBox(points, box);
    return true;
}

void FrameAnalyser::add(long index, const cv::Mat& rgb)
{
    ++summary_.frames;
    cv::Mat grey;
    cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
    Shape points;
    double score = 0;
    cv::Rect2d box;
    const bool found = landmarksOf(grey, points, score, box);
    previous_ = found ? points : Shape();
    previous_score_ = score;
    if (!found)
        return reject("no face found");
    if (score < options_.min_score)
        return reject("the detector unsure (score under " + std::to_string(options_.min_score).substr(0, 4) + ")");
    if (box.width < options_.min_face_px)
        return reject("the face under " + std::to_string(int(options_.min_face_px)) + " px wide");
    if (summary_.frames % stride_ != 0)
        return;  // thinned: memory holds every stride_-th usable frame of a long video
    keep(index, rgb, grey, points, score);
    if (int(candidates_.size()) > options_.max_candidates)
        thin();
}

void FrameAnalyser::keep(long index, const cv::Mat& rgb, const cv::Mat& grey, const Shape& points, double score)
{
    const cv::Rect2d face = pointsBox(points);
    const double margin = 0.5 * std::max(face.width, face.height);
    const cv::Rect frame_rect(0, 0, rgb.cols, rgb.rows);
    const cv::Rect crop = cv::Rect(int(std::floor(face.x - margin)), int(std::floor(face.y - margin)),
                                   int(std::ceil(face.width + 2 * margin)), int(std::ceil(face.height + 2 * margin))) &
                          frame_rect;
    const cv::Rect inner = cv::Rect(int(face.x), int(face.y), int(face.width) + 1, int(face.height) + 1) & frame_rect;
    if (crop.area() == 0 || inner.area() < 4)
        return reject("the face outside the frame");
    Shape inside = points;
    for (int i = 0; i < pointCount(points); ++i) {
        inside[2 * i] -= crop.x;
        inside[2 * i + 1] -= crop.y;
        if (!std::isfinite(inside[2 * i]) || !std::isfinite(inside[2 * i + 1]) || inside[2 * i] < 0 ||
            inside[2 * i + 1] < 0 || inside[2 * i] > crop.width - 1 || inside[2 * i + 1] > crop.height - 1)
            return reject("the face cut by the frame's edge");
    }
    Candidate c;
    c.frame = index;
    c.offset = crop.tl();
    c.crop = rgb(crop).clone();
    mergeCrossedLips(inside);
    c.generic = inside;
    c.score = score;
    c.sharpness = sharpness(grey, inner);
    c.measures = measureFace(inside);
    candidates_.push_back(std::move(c));
}

// Halves the candidates, keeping the frames that show an extreme so far (the one blink of a long
// video must survive), and from now on keeps half as many.
void FrameAnalyser::thin()
{
    std::vector<bool> protect(candidates_.size(), false);
    auto keepExtreme = [&](auto value) {
        std::size_t lo = 0, hi = 0;
        for (std::size_t i = 1; i < candidates_.size(); ++i) {
            if (value(candidates_[i]) < value(candidates_[lo]))
                lo = i;
            if (value(candidates_[i]) > value(candidates_[hi]))
                hi = i;
        }
        protect[lo] = protect[hi] = true;
    };
    keepExtreme([](const Candidate& c) { return c.measures.eye_opening; });
    keepExtreme([](const Candidate& c) { return c.measures.mouth_opening; });
    keepExtreme([](const Candidate& c) { return c.measures.brow_raise; });
    keepExtreme([](const Candidate& c) { return c.measures.turn; });
    keepExtreme([](const Candidate& c) { return c.measures.nod; });
    keepExtreme([](const Candidate& c) { return c.measures.roll_deg; });
    std::vector<Candidate> kept;
    for (std::size_t i = 0; i < candidates_.size(); ++i) {
        if (i % 2 == 0 || protect[i])
            kept.push_back(std::move(candidates_[i]));
        else
            ++summary_.thinned;
    }
    candidates_ = std::move(kept);
    stride_ *= 2;
}

}  // namespace aam::build
