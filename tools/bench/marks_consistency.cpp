// aam-marks-consistency: how consistently a set of photos is marked, as a floor for any
// proposal measured against those marks (docs/annotate.md).
//
//   aam-marks-consistency FOLDER... [--pairs N | --from K | --again DIR]
//
// For the N (default 16) ordered pairs of photos whose marks are most alike after a similarity,
// each mark of the first photo is carried into the second by finding a 31x31 patch around it
// (the first photo brought into the second's pose by that similarity) within 8 pixels, by
// normalised cross-correlation (>= 0.8, sub-pixel peak), and compared with the second photo's own
// mark there. A person marking consistently would put the two in the same place on the skin; the
// distance is what their marks disagree by, plus how much the face changed within the patch.
// With 58 points (the bundled cootes58 scheme) it prints the figures by feature.
//
// With --from K, every photo in turn receives each mark from its K most alike photos, and the
// median of the carried marks (at least two matched, or the one with K = 1) is compared with its
// own mark. Where the carried marks disagree because the other photos were marked off the spot,
// the median of more of them comes closer; what stays is the photo's own marking (and how its
// face differs from all the others').
//
// With --again DIR, DIR holds some of the same photos (the same file names) marked a second time
// by the same person, without seeing the first marks: each point's two marks are compared
// directly. That is the person's own repeatability, the measure a drag threshold should follow
// (docs/annotate.md says how to make such a folder with the annotator).
// A benchmark tool, not installed; tests/annotate/marks_consistency_test.sh checks it.
#include "dataset.h"
#include "error.h"
#include "mark_tally.h"
#include "procrustes.h"

#include <CLI/CLI.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using aam::Shape;
using aam::bench::Feature;
using aam::bench::kCootes58;
using aam::bench::Tally;

constexpr int kHalfPatch = 15, kSearch = 8;
constexpr double kMinScore = 0.8;

struct Pair {
    double apart;  // RMS distance of the marks after the similarity, pixels
    int from, to;
};


std::vector<Pair> mostAlike(const std::vector<Shape>& marks, int count)
{
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(aam::pointCount(marks.front()));
    std::vector<Pair> pairs;
    for (int i = 0; i < int(marks.size()); ++i)
        for (int j = 0; j < int(marks.size()); ++j)
            if (i != j) {
                const Shape a = aam::applySimilarity(aam::alignSimilarity(marks[i], marks[j], ones), marks[i]);
                pairs.push_back({std::sqrt((a - marks[j]).squaredNorm() / double(aam::pointCount(a))), i, j});
            }
    std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.apart < b.apart; });
    pairs.resize(std::min(pairs.size(), std::size_t(count)));
    return pairs;
}

double peakOffset(float left, float centre, float right)
{
    const float d = left - 2 * centre + right;
    return d < 0 ? std::clamp(0.5 * (left - right) / d, -0.5, 0.5) : 0.0;
}

// Where mark k of `from` shows in `to` (NaN when no clear match); `warped` is `from` in `to`'s pose.
cv::Point2d carry(const cv::Mat& warped, const cv::Mat& to, cv::Point2d mapped)
{
    const int x = int(std::lround(mapped.x)), y = int(std::lround(mapped.y));
    const cv::Rect patch(x - kHalfPatch, y - kHalfPatch, 2 * kHalfPatch + 1, 2 * kHalfPatch + 1);
    const cv::Rect window(patch.x - kSearch, patch.y - kSearch, patch.width + 2 * kSearch, patch.height + 2 * kSearch);
    const cv::Rect inside(0, 0, to.cols, to.rows);
    const cv::Point2d none(NAN, NAN);
    if ((window & inside) != window)
        return none;
    cv::Mat score;
    cv::matchTemplate(to(window), warped(patch), score, cv::TM_CCOEFF_NORMED);
    double best = 0;
    cv::Point at;
    cv::minMaxLoc(score, nullptr, &best, nullptr, &at);
    if (best < kMinScore || at.x == 0 || at.y == 0 || at.x == score.cols - 1 || at.y == score.rows - 1)
        return none;
    const auto s = [&](int dx, int dy) { return score.at<float>(at.y + dy, at.x + dx); };
    // The patch was cut at the rounded point: the match moves the exact point by the same offset.
    return {mapped.x + at.x - kSearch + peakOffset(s(-1, 0), s(0, 0), s(1, 0)),
            mapped.y + at.y - kSearch + peakOffset(s(0, -1), s(0, 0), s(0, 1))};
}



struct Photos {
    std::vector<std::string> names;
    std::vector<cv::Mat> greys;
    std::vector<Shape> marks;
};

// Every mark of photo `from` where it shows in photo `to` (NaN where it does not match).
Shape carryAll(const Photos& set, int from, int to)
{
    const Shape& source = set.marks[std::size_t(from)];
    const int n = aam::pointCount(source);
    const aam::Similarity t = aam::alignSimilarity(source, set.marks[std::size_t(to)], Eigen::VectorXd::Ones(n));
    const Shape mapped = aam::applySimilarity(t, source);
    cv::Mat warped;
    cv::warpAffine(set.greys[std::size_t(from)], warped, cv::Matx23d(t.a, -t.b, t.tx, t.b, t.a, t.ty),
                   set.greys[std::size_t(to)].size(), cv::INTER_LINEAR);
    Shape out(2 * n);
    for (int k = 0; k < n; ++k) {
        const cv::Point2d at = carry(warped, set.greys[std::size_t(to)], {mapped[2 * k], mapped[2 * k + 1]});
        out[2 * k] = at.x;
        out[2 * k + 1] = at.y;
    }
    return out;
}

double distanceToOwn(const Photos& set, int to, int k, double x, double y)
{
    const Shape& own = set.marks[std::size_t(to)];
    return std::hypot(x - own[2 * k], y - own[2 * k + 1]);
}

// The most alike pairs, a mark carried from one photo into the other.
void comparePairs(const Photos& set, int pair_count, Tally& tally)
{
    for (const Pair& p : mostAlike(set.marks, pair_count)) {
        const Shape carried = carryAll(set, p.from, p.to);
        std::printf("%s -> %s (marks %.2f px apart):", set.names[std::size_t(p.from)].c_str(),
                    set.names[std::size_t(p.to)].c_str(), p.apart);
        for (std::size_t f = 0; f < tally.features().size(); ++f) {
            double sum = 0;
            int matched = 0;
            for (int k = tally.features()[f].first; k < tally.features()[f].end; ++k) {
                if (std::isnan(carried[2 * k]))
                    continue;
                const double d = distanceToOwn(set, p.to, k, carried[2 * k], carried[2 * k + 1]);
                tally.add(f, d);
                sum += d;
                ++matched;
            }
            std::printf(" %s %.2f (%d)", tally.features()[f].name, matched ? sum / matched : 0.0, matched);
        }
        std::printf("\n");
    }
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    const std::size_t h = v.size() / 2;
    return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

// Each photo receives every mark from its `from` most alike photos; the median is compared.
void compareMedians(const Photos& set, int from, Tally& tally)
{
    const int photos = int(set.marks.size());
    const std::size_t needed = from == 1 ? 1 : 2;
    const std::vector<Pair> ranked = mostAlike(set.marks, photos * (photos - 1));
    for (int to = 0; to < photos; ++to) {
        std::vector<Pair> alike;
        for (const Pair& p : ranked)
            if (p.to == to && int(alike.size()) < from)
                alike.push_back(p);
        std::vector<Shape> carried;
        for (const Pair& p : alike)
            carried.push_back(carryAll(set, p.from, to));
        for (std::size_t f = 0; f < tally.features().size(); ++f)
            for (int k = tally.features()[f].first; k < tally.features()[f].end; ++k) {
                std::vector<double> xs, ys;
                for (const Shape& c : carried)
                    if (!std::isnan(c[2 * k])) {
                        xs.push_back(c[2 * k]);
                        ys.push_back(c[2 * k + 1]);
                    }
                if (xs.size() >= needed)
                    tally.add(f, distanceToOwn(set, to, k, median(xs), median(ys)));
            }
    }
    std::printf("each photo's marks against the median of those carried from its %d most alike photos:\n", from);
}

// The photos of `again_dir` marked a second time, against their first marks in `set`.
void compareRemarked(const Photos& set, const std::string& again_dir, Tally& tally)
{
    int compared = 0;
    for (const aam::AnnotatedImage& again : aam::readDataset({again_dir}, true)) {
        const auto first = std::find(set.names.begin(), set.names.end(), again.name);
        if (first == set.names.end())
            continue;
        const int photo = int(first - set.names.begin());
        const int n = aam::pointCount(set.marks[std::size_t(photo)]);
        if (aam::pointCount(again.points) != n)
            aam::fail(again.landmark_path + ": has " + std::to_string(aam::pointCount(again.points)) +
                      " points, its first marking " + std::to_string(n));
        for (std::size_t f = 0; f < tally.features().size(); ++f)
            for (int k = tally.features()[f].first; k < tally.features()[f].end; ++k)
                tally.add(f, distanceToOwn(set, photo, k, again.points[2 * k], again.points[2 * k + 1]));
        ++compared;
    }
    if (compared == 0)
        aam::fail(again_dir + ": no marked photo there has the name of one in the first folders");
    tally.counting("points");
    std::printf("%d photos marked twice: the second marks against the first:\n", compared);
}

struct Arguments {
    std::vector<std::string> folders;
    std::string again_dir;
    int pair_count = 16, from = 0;
};

int run(const Arguments& args)
{
    const std::vector<aam::AnnotatedImage> images = aam::readDataset(args.folders, true);
    if (images.size() < (args.again_dir.empty() ? 2u : 1u))
        aam::fail("too few marked photos in " + args.folders.front());
    Photos set;
    for (const aam::AnnotatedImage& a : images) {
        set.names.push_back(a.name);
        set.greys.push_back(aam::loadImage(a.image_path, 1));
        set.marks.push_back(a.points);
    }
    const int n = aam::pointCount(set.marks.front());
    Tally tally(n == 58 ? kCootes58 : std::vector<Feature>{{"all", 0, n}});
    if (!args.again_dir.empty())
        compareRemarked(set, args.again_dir, tally);
    else if (args.from > 0)
        compareMedians(set, std::min(args.from, int(images.size()) - 1), tally);
    else
        comparePairs(set, args.pair_count, tally);
    tally.print();
    return 0;
}

}  // namespace

int main(int argc, char** argv)
{
    CLI::App app{"aam-marks-consistency: how consistently photos are marked, the floor for proposals measured "
                 "against their marks (docs/annotate.md)"};
    Arguments a;
    app.add_option("folders", a.folders, "folders of marked photos (the first marking, with --again)")
        ->required()
        ->check(CLI::ExistingDirectory);
    auto* pairs = app.add_option("--pairs", a.pair_count, "the N ordered pairs of photos most alike (default 16)")
                      ->check(CLI::Range(1, 100000));
    auto* from = app.add_option("--from", a.from, "each photo's marks carried from its K most alike photos, their median")
                     ->check(CLI::Range(1, 100000));
    auto* again = app.add_option("--again", a.again_dir, "the same photos marked a second time, compared point by point")
                      ->check(CLI::ExistingDirectory);
    pairs->excludes(from)->excludes(again);
    from->excludes(again);
    CLI11_PARSE(app, argc, argv);
    try {
        return run(a);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "aam-marks-consistency: %s\n", e.what());
        return 1;
    }
}
