// aam-face-psnr: how close a video comes to the real frames inside the face, for the avatar
// stream's comparison with H.264 (docs/avatar-stream.md, scripts/avatar-vs-h264.sh).
//
//   aam-face-psnr REAL.y4m TEST.y4m LANDMARKS.txt [--tracked-only-test] [--cover AVATAR.y4m]
//       PSNR (RGB, over the convex hull of the frame's tracked points from aam-track
//       --landmarks-out) of TEST against REAL, over the frames tracked; prints the mean of the
//       frames' mean squared errors as dB, and the worst frame. --tracked-only-test: TEST holds
//       one frame per tracked frame only (an avatar rendered from a stream written before lost
//       frames kept their slot), not one per REAL frame. --cover: only the pixels an avatar
//       render covers (AVATAR: one frame per REAL frame on the key background 00FF00, as
//       `aam-play --background 00ff00` writes it from a stream with held frames), so that every
//       method is measured where the avatar draws the face (the mesh leaves the temples of the
//       points' hull bare).
//   aam-face-psnr --plot OUT.png TITLE FILE.csv
//       draws rate-distortion curves: FILE.csv lines "series,kbit/s,dB" (one curve a series).
// A benchmark tool run by hand, not part of the tests.
#include "convert.h"
#include "error.h"
#include "image_io.h"
#include "y4m_source.h"

#include <CLI/CLI.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace cap = aam::capture;

struct Frame {
    bool tracked = false;
    std::vector<cv::Point> points;
};

std::vector<Frame> readLandmarks(const std::string& path)
{
    std::ifstream in(path);
    if (!in)
        aam::fail(path + ": cannot open");
    std::vector<Frame> frames;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#')
            continue;
        std::istringstream s(line);
        long index;
        int tracked;
        double residual;
        s >> index >> tracked >> residual;
        Frame f;
        f.tracked = tracked == 1;
        for (double x, y; s >> x >> y;)
            f.points.emplace_back(int(std::lround(x)), int(std::lround(y)));
        frames.push_back(std::move(f));
    }
    return frames;
}

class Reader {
public:
    explicit Reader(const std::string& path)
    {
        const cap::Status s = cap::openY4m(path, source_);
        if (!s.isOk())
            aam::fail(s.message());
    }
    bool next(cv::Mat& rgb)
    {
        const cap::Status s = source_->next(frame_);
        if (s.isEnd())
            return false;
        if (!s.isOk())
            aam::fail(s.message());
        const cap::Status c = cap::convertFrame(source_->format(), frame_, cap::ImageKind::Natural, rgb);
        if (!c.isOk())
            aam::fail(c.message());
        if (rgb.channels() == 1)
            cv::cvtColor(rgb, rgb, cv::COLOR_GRAY2RGB);
        return true;
    }

private:
    std::unique_ptr<cap::FrameSource> source_;
    cap::Frame frame_;
};

// Pixels of an avatar render that are not the key green background.
cv::Mat coveredPixels(const cv::Mat& avatar)
{
    cv::Mat off;
    cv::absdiff(avatar, cv::Scalar(0, 255, 0), off);
    std::vector<cv::Mat> ch;
    cv::split(off, ch);
    cv::Mat far = cv::max(cv::max(ch[0], ch[1]), ch[2]);
    return far > 40;
}

int measure(const std::string& real_path, const std::string& test_path, const std::string& marks, bool tracked_only,
            const std::string& cover_path)
{
    const std::vector<Frame> frames = readLandmarks(marks);
    Reader real(real_path), test(test_path);
    std::unique_ptr<Reader> cover;
    if (!cover_path.empty())
        cover = std::make_unique<Reader>(cover_path);
    cv::Mat a, b, mask, covered;
    double sum_mse = 0, worst_db = 1e9;
    long counted = 0, worst_frame = -1;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        if (!real.next(a))
            aam::fail(real_path + ": ends at frame " + std::to_string(i) + ", the landmarks go on");
        if (!tracked_only || frames[i].tracked)
            if (!test.next(b))
                aam::fail(test_path + ": ends before frame " + std::to_string(i));
        if (cover && !cover->next(covered))
            aam::fail(cover_path + ": ends before frame " + std::to_string(i));
        if (!frames[i].tracked)
            continue;
        if (b.size() != a.size())
            aam::fail(test_path + ": frames are " + std::to_string(b.cols) + "x" + std::to_string(b.rows) + ", " +
                      real_path + "'s " + std::to_string(a.cols) + "x" + std::to_string(a.rows));
        std::vector<cv::Point> hull;
        cv::convexHull(frames[i].points, hull);
        mask = cv::Mat::zeros(a.size(), CV_8U);
        cv::fillConvexPoly(mask, hull, 255);
        if (cover)
            mask &= coveredPixels(covered);
        cv::Mat diff;
        cv::absdiff(a, b, diff);
        diff.convertTo(diff, CV_32F);
        diff = diff.mul(diff);
        const double pixels = cv::countNonZero(mask);
        if (pixels == 0)
            continue;
        const cv::Scalar s = cv::sum(diff.setTo(0, ~mask));
        const double mse = (s[0] + s[1] + s[2]) / (3 * pixels);
        sum_mse += mse;
        const double db = 10 * std::log10(255.0 * 255.0 / std::max(mse, 1e-10));
        if (db < worst_db)
            worst_db = db, worst_frame = long(i);
        ++counted;
    }
    if (counted == 0)
        aam::fail(marks + ": no tracked frame to compare");
    const double db = 10 * std::log10(255.0 * 255.0 / (sum_mse / double(counted)));
    std::printf("face PSNR %.2f dB over %ld tracked frames (worst %.2f dB at frame %ld)\n", db, counted, worst_db,
                worst_frame);
    return 0;
}

int plot(const std::string& out, const std::string& title, const std::string& csv)
{
    std::ifstream in(csv);
    if (!in)
        aam::fail(csv + ": cannot open");
    std::map<std::string, std::vector<cv::Point2d>> series;
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream s(line);
        std::string name, rate, db;
        if (!std::getline(s, name, ',') || !std::getline(s, rate, ',') || !std::getline(s, db))
            continue;
        series[name].emplace_back(std::stod(rate), std::stod(db));
    }
    if (series.empty())
        aam::fail(csv + ": no rows \"series,kbit/s,dB\"");
    double lo_r = 1e300, hi_r = 0, lo_d = 1e300, hi_d = -1e300;
    for (auto& [name, pts] : series)
        for (auto& p : pts)
            lo_r = std::min(lo_r, p.x), hi_r = std::max(hi_r, p.x), lo_d = std::min(lo_d, p.y), hi_d = std::max(hi_d, p.y);
    // Rates span decades (an avatar at 1-2 kbit/s, H.264 at tens to hundreds): a log axis.
    const double l0 = std::floor(std::log10(std::max(lo_r, 1e-3))), l1 = std::ceil(std::log10(hi_r));
    lo_d = std::floor(lo_d - 1), hi_d = std::ceil(hi_d + 1);
    const int W = 900, H = 560, L = 70, R = 30, T = 50, B = 60;
    cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
    auto X = [&](double r) { return L + int((std::log10(r) - l0) / (l1 - l0) * (W - L - R)); };
    auto Y = [&](double d) { return H - B - int((d - lo_d) / (hi_d - lo_d) * (H - T - B)); };
    cv::rectangle(img, {L, T}, {W - R, H - B}, {0, 0, 0});
    for (double e = l0; e <= l1; ++e) {
        const double r = std::pow(10.0, e);
        cv::line(img, {X(r), H - B}, {X(r), T}, {225, 225, 225});
        char label[32];
        std::snprintf(label, sizeof label, r < 1 ? "%.2g" : "%.0f", r);
        cv::putText(img, label, {X(r) - 12, H - B + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0});
    }
    for (double d = lo_d; d <= hi_d; d += 1) {
        cv::line(img, {L, Y(d)}, {W - R, Y(d)}, {235, 235, 235});
        cv::putText(img, std::to_string(int(d)), {L - 30, Y(d) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0});
    }
    const cv::Scalar colours[] = {{220, 40, 40}, {30, 90, 220}, {30, 160, 60}, {200, 120, 0}, {140, 40, 180}};
    int k = 0;
    for (auto& [name, pts] : series) {
        std::sort(pts.begin(), pts.end(), [](auto& p, auto& q) { return p.x < q.x; });
        const cv::Scalar c = colours[k % 5];
        for (std::size_t i = 0; i < pts.size(); ++i) {
            cv::circle(img, {X(pts[i].x), Y(pts[i].y)}, 4, c, cv::FILLED, cv::LINE_AA);
            if (i)
                cv::line(img, {X(pts[i - 1].x), Y(pts[i - 1].y)}, {X(pts[i].x), Y(pts[i].y)}, c, 2, cv::LINE_AA);
        }
        cv::putText(img, name, {L + 12, T + 20 + 20 * k}, cv::FONT_HERSHEY_SIMPLEX, 0.5, c, 1, cv::LINE_AA);
        ++k;
    }
    cv::putText(img, title, {L, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
    cv::putText(img, "kbit/s (log)", {W / 2 - 40, H - 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0});
    cv::putText(img, "dB", {20, T - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0});
    aam::writePng(out, img);
    return 0;
}

}  // namespace

int main(int argc, char** argv)
{
    CLI::App app{"aam-face-psnr: PSNR (RGB) of a video against the real frames inside the tracked face, or --plot: "
                 "rate-distortion curves"};
    std::string real, test, landmarks, cover;
    bool tracked_only = false;
    std::vector<std::string> plot_args;
    auto* plot_option = app.add_option("--plot", plot_args,
                                       "OUT.png TITLE FILE.csv: draw the curves of FILE.csv's \"series,kbit/s,dB\" lines")
                            ->expected(3);
    auto* real_option = app.add_option("real", real, "the real frames (Y4M)");
    auto* test_option = app.add_option("test", test, "the frames scored against them (Y4M; - for stdin)");
    auto* points_option = app.add_option("landmarks", landmarks, "the real frames' tracked points (aam-track --landmarks-out)");
    app.add_flag("--tracked-only-test", tracked_only, "TEST holds one frame per tracked frame only, not one per real frame");
    app.add_option("--cover", cover, "only the pixels this avatar render (background 00ff00, one frame per real frame) covers");
    for (CLI::Option* o : {real_option, test_option, points_option})
        plot_option->excludes(o);
    CLI11_PARSE(app, argc, argv);
    try {
        if (!plot_args.empty())
            return plot(plot_args[0], plot_args[1], plot_args[2]);
        if (real.empty() || test.empty() || landmarks.empty()) {
            std::fprintf(stderr, "aam-face-psnr: REAL.y4m TEST.y4m LANDMARKS.txt, or --plot OUT.png TITLE FILE.csv\n%s",
                         app.help().c_str());
            return 2;
        }
        return measure(real, test, landmarks, tracked_only, cover);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "aam-face-psnr: %s\n", e.what());
        return 1;
    }
}
