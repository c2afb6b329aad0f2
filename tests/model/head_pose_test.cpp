// The head at a pose on the board (docs/pose3d.md, "The avatar at a pose"), closing the loop on
// real data: franck's marked frames give a model with a 3D shape; its export carries HEAD_3D;
// the device runtime turns the face to an asked yaw, pitch and roll; and the desktop's own pose
// recovery (pose3d::fitView, what `aam fit --json` reports) reads the asked angles back from
// the points the runtime drew, while the expression, measured in the face's own frame, stays.
#include "aam_model.h"
#include "aamq_file.h"
#include "aamrt/model.h"
#include "aamrt/renderer.h"
#include "exporter.h"
#include "dataset.h"
#include "expression_apart.h"
#include "head_depth.h"
#include "projection.h"
#include "model3d.h"
#include "franck_model3d.h"
#include "test_support.h"

#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include <cmath>
#include <initializer_list>
#include <vector>

using namespace aam;

namespace {

constexpr double kDegrees = 180.0 / 3.14159265358979323846;

const AamModel& franckWithShape3d()
{
    static const AamModel model = [] {
        TrainOptions options;
        options.face_width = 60;
        return aam::test::franckWithShape3d(options);
    }();
    return model;
}

// The exported model loaded by the runtime, with its renderer, as the board's programs load it.
struct Board {
    explicit Board(const AamModel& model)
    {
        const std::vector<std::uint8_t> bytes = exportAamq(model);
        char why[320] = {};
        if (!aamrt::host::loadAamqBytes(bytes.data(), bytes.size(), aamrt::host::HostedUse::Render, hosted, why,
                                        sizeof why))
            FAIL("the runtime refuses the export: " << why);
    }

    // The points the runtime draws c at `head` (degrees) on a 240 x 240 frame: c's shape taken
    // as the reference pose shows it, or as `seen` (degrees) when given; `head` null: in 2D.
    Shape drawn(const Vec& c, const pose3d::Angles* head, const pose3d::Angles* seen = nullptr)
    {
        std::vector<float> cf(c.data(), c.data() + c.size());
        std::vector<std::uint8_t> pixels(240 * 240 * 3);
        const aamrt::Frame frame{pixels.data(), 240, 240, 240 * 3, aamrt::PixelFormat::Rgb888};
        auto radians = [](const pose3d::Angles& a) {
            return aamrt::HeadPose{float(a.yaw / kDegrees), float(a.pitch / kDegrees), float(a.roll / kDegrees)};
        };
        const aamrt::Pose place = aamrt::defaultPose(hosted.model, 240, 240);
        const int m = int(cf.size());
        const aamrt::HeadPose to = head ? radians(*head) : aamrt::HeadPose{};
        aamrt::Status st = aamrt::Status::Ok;
        if (!head)
            st = hosted.renderer.render(cf.data(), m, place, frame, {}, nullptr);
        else if (!seen)
            st = hosted.renderer.render(cf.data(), m, place, frame, {}, nullptr, &to);
        else
            st = hosted.renderer.render(cf.data(), m, place, frame, {}, nullptr, to, radians(*seen));
        REQUIRE(st == aamrt::Status::Ok);
        Shape points(2 * hosted.model.pointCount());
        for (int i = 0; i < hosted.model.pointCount(); ++i) {
            float x = 0, y = 0;
            REQUIRE(hosted.renderer.placedPoint(i, &x, &y));
            points[2 * i] = x, points[2 * i + 1] = y;
        }
        return points;
    }
    Shape drawn(const Vec& c, const pose3d::Angles& head) { return drawn(c, &head); }
    aamrt::host::HostedModel hosted;
};

// The drawn points brought back into the face's own frame by the view read from them: each
// point keeps the place it was drawn at and takes its depth from the view's 3D shape, then the
// view's turn is undone (what a tracker that frontalises a face does).
pose3d::Points3 frontal(const pose3d::Shape3d& shape, const pose3d::View& view, const Shape& drawn)
{
    const pose3d::Points3 camera = view.rotation * shape.shapeFor(view.weights);  // face -> camera, unscaled
    pose3d::Points3 face(3, camera.cols());
    for (Eigen::Index j = 0; j < camera.cols(); ++j) {
        const Eigen::Vector3d seen((drawn[2 * j] - view.translation.x()) / view.scale,
                                   (drawn[2 * j + 1] - view.translation.y()) / view.scale, camera(2, j));
        face.col(j) = view.rotation.transpose() * seen;
    }
    return face;
}

// An opening: the mean height (the face's own vertical) between pairs of points, over the
// height from the inner eye corners to the nose tip (iBUG-68 numbering, from 0). Heights, not
// distances: a turn about the face's vertical axis leaves them alone, so what changes them is
// the expression or an error in the pose.
double opening(const pose3d::Points3& face, std::initializer_list<std::pair<int, int>> pairs)
{
    double sum = 0;
    for (auto [a, b] : pairs)
        sum += std::fabs(face(1, a) - face(1, b)) / double(pairs.size());
    return sum / std::fabs(face(1, 33) - (face(1, 39) + face(1, 42)) / 2);
}

struct Openings {
    double mouth, left_eye, right_eye;
};

Openings openingsOf(const pose3d::Points3& face)
{
    return {opening(face, {{62, 66}}), opening(face, {{37, 41}, {38, 40}}), opening(face, {{43, 47}, {44, 46}})};
}

}  // namespace

TEST_CASE("head pose on the board: the angles the runtime turns the head to are read back from the points it draws")
{
    const AamModel& model = franckWithShape3d();
    REQUIRE_FALSE(model.shape3d.empty());
    Board board(model);
    REQUIRE(board.hosted.model.hasHead3d());
    const Vec mean = Vec::Zero(model.appearanceModes());
    double worst = 0, sum = 0;
    int count = 0;
    for (const pose3d::Angles asked : {pose3d::Angles{0, 0, 0}, pose3d::Angles{25, 0, 0}, pose3d::Angles{-25, 0, 0},
                                       pose3d::Angles{10, 15, 0}, pose3d::Angles{-10, -15, 0},
                                       pose3d::Angles{0, 0, 20}, pose3d::Angles{20, -10, -15}}) {
        const std::optional<pose3d::Angles> seen = pose3d::headAngles(model, board.drawn(mean, asked));
        REQUIRE(seen);
        INFO("asked yaw " << asked.yaw << " pitch " << asked.pitch << " roll " << asked.roll << "; read back "
                          << seen->yaw << " " << seen->pitch << " " << seen->roll);
        for (double error : {seen->yaw - asked.yaw, seen->pitch - asked.pitch, seen->roll - asked.roll}) {
            CHECK(std::fabs(error) < 2.5);
            worst = std::max(worst, std::fabs(error));
            sum += std::fabs(error);
            ++count;
        }
    }
    // What is left is the 3D shape's own error: its mean projects onto the 2D mean shape, which
    // the runtime draws, within about a pixel (docs/pose3d.md), so straight on reads back about a
    // degree off.
    CHECK(sum / count < 1.0);
    WARN("angles read back from the runtime's points: " << sum / count << " degrees off on average, " << worst
                                                          << " at worst");
}

TEST_CASE("head pose on the board: an expression held while the yaw sweeps +-25 degrees keeps its mouth and eyes")
{
    const AamModel& model = franckWithShape3d();
    Board board(model);
    const pose3d::Shape3d shape = pose3d::shapeOf(model.shape3d);
    // The training frame with the mouth most open (inner lips 62 and 66), as the face holds it.
    const NamedParams* widest = nullptr;
    double widest_gap = 0;
    for (const NamedParams& p : model.training_params) {
        const Vec s = model.shapeFor(p.c);
        const double gap = std::hypot(s[2 * 62] - s[2 * 66], s[2 * 62 + 1] - s[2 * 66 + 1]);
        if (gap > widest_gap)
            widest = &p, widest_gap = gap;
    }
    REQUIRE(widest);
    auto openingsAt = [&](double yaw) {
        const Shape drawn = board.drawn(widest->c, {yaw, 0, 0});
        const pose3d::View view = pose3d::fitView(shape, drawn);
        INFO(widest->name << " at yaw " << yaw << ": read back at " << pose3d::anglesOf(view.rotation).yaw);
        CHECK(std::fabs(pose3d::anglesOf(view.rotation).yaw - yaw) < 2.5);
        return openingsOf(frontal(shape, view, drawn));
    };
    const Openings front = openingsAt(0);
    REQUIRE(front.mouth > 0.2);  // a mouth that is open: a share of it means something
    double worst = 0;
    for (double yaw = -25; yaw <= 25; yaw += 5) {
        const Openings seen = openingsAt(yaw);
        for (auto [now, then] : {std::pair{seen.mouth, front.mouth}, std::pair{seen.left_eye, front.left_eye},
                                 std::pair{seen.right_eye, front.right_eye}}) {
            INFO("yaw " << yaw << ": " << now << " against " << then << " straight on");
            CHECK(std::fabs(now / then - 1) < 0.05);
            worst = std::max(worst, std::fabs(now / then - 1));
        }
    }
    WARN("mouth and eye openings over the sweep: within " << 100 * worst << "% of straight on (" << widest->name
                                                             << ", mouth " << front.mouth << " eye widths)");
}

// The avatar stream's c holds the head's turn as the tracked face showed it, and its angles say
// which turn that is (docs/avatar-stream.md): the receiver may show the face at another yaw and
// pitch (aam-play --stream-head). Each training photo's c, seen at the angles read from its 2D
// render, shown straight on and at 15 degrees of yaw, reads back at those.
TEST_CASE("head pose on the board: a face seen turned is shown at another yaw and pitch")
{
    const AamModel& model = franckWithShape3d();
    Board board(model);
    double sum_front = 0, worst_front = 0, sum_as_seen = 0;
    int count = 0;
    for (const NamedParams& p : model.training_params) {
        const Shape flat = board.drawn(p.c, nullptr);
        const std::optional<pose3d::Angles> seen = pose3d::headAngles(model, flat);
        REQUIRE(seen);
        // Shown as seen: the 2D face, whatever the depths.
        const Shape same = board.drawn(p.c, &*seen, &*seen);
        double moved = 0;
        for (Eigen::Index i = 0; i < flat.size(); ++i)
            moved = std::max(moved, std::fabs(same[i] - flat[i]));
        CHECK(moved < 0.05);
        for (const double yaw : {0.0, 15.0}) {
            const pose3d::Angles asked{yaw, 0, seen->roll};
            const std::optional<pose3d::Angles> back = pose3d::headAngles(model, board.drawn(p.c, &asked, &*seen));
            REQUIRE(back);
            INFO(p.name << " seen at yaw " << seen->yaw << " pitch " << seen->pitch << ", shown at yaw " << yaw
                        << ": read back at " << back->yaw << " " << back->pitch);
            CHECK(std::fabs(back->yaw - yaw) < 3.5);
            CHECK(std::fabs(back->pitch) < 3.5);
            if (yaw == 0) {
                sum_front += std::fabs(back->yaw) + std::fabs(back->pitch);
                worst_front = std::max({worst_front, std::fabs(back->yaw), std::fabs(back->pitch)});
                sum_as_seen += std::fabs(seen->yaw) + std::fabs(seen->pitch);
                ++count;
            }
        }
    }
    // Straight on means something only if the photos were not: their turns, against what is left.
    CHECK(sum_front < 0.5 * sum_as_seen);
    WARN("training photos shown straight on: yaw and pitch read back " << sum_front / (2 * count)
                                                                       << " degrees off on average, " << worst_front
                                                                       << " at worst (seen at " << sum_as_seen / (2 * count)
                                                                       << " on average)");
}

// The share of the variance of the columns' values over the frames (rows) that a linear function
// of the angles (and a constant) explains.
double shareExplainedByAngles(const Mat& values, const Mat& angles)
{
    Mat x(angles.rows(), angles.cols() + 1);
    x << Mat::Ones(angles.rows(), 1), angles;
    const Mat centred = values.rowwise() - values.colwise().mean();
    const Mat residual = values - x * x.colPivHouseholderQr().solve(values);
    return 1 - residual.squaredNorm() / centred.squaredNorm();
}

// The expression apart from the pose (pose3d::expressionOf, docs/pose3d.md): e, c less the turn
// the training frames showed with the head's angles. On franck's 10 held-out photos, never
// trained on, the angles the photos show explain most of c and little of e; and e, drawn by
// the runtime at those angles (a receiver that renders the angles: aam-track --frontal-c), reads
// back at them (within 1.5 degrees; aam-play draws the avatar stream's e so with --stream-c).
TEST_CASE("the expression apart from the pose: the head's angles explain little of e on held-out photos")
{
    const AamModel& model = franckWithShape3d();
    REQUIRE(pose3d::hasCByAngles(model));
    Board board(model);
    const pose3d::Shape3d shape = pose3d::shapeOf(model.shape3d);
    const std::vector<AnnotatedImage> photos = readDataset({test::dataPath("video/franck/heldout")}, true);
    REQUIRE(photos.size() == 10);
    const Eigen::Index m = model.appearanceModes();
    Mat c(10, m), e(10, m), angles(10, 3);
    double worst_read_back = 0;
    for (Eigen::Index i = 0; i < 10; ++i) {
        const AnnotatedImage& a = photos[std::size_t(i)];
        const Vec ci = paramsOf(model, loadImage(a.image_path, model.channels), a.points).c;
        const pose3d::Angles seen = *pose3d::headAngles(model, a.points);
        c.row(i) = ci.transpose();
        e.row(i) = pose3d::expressionOf(model, ci, seen).transpose();
        angles.row(i) << seen.yaw, seen.pitch, seen.roll;
        // Drawn upright (the photo's tilt is the 2D pose's): at the yaw and pitch it was seen at.
        const pose3d::Angles shown = *pose3d::headAngles(model, board.drawn(ci, nullptr));
        const pose3d::Angles read = pose3d::anglesOf(pose3d::fitView(shape, board.drawn(e.row(i).transpose(), shown)).rotation);
        INFO(a.name << " drawn as c shows yaw " << shown.yaw << ", pitch " << shown.pitch << "; e drawn so reads " << read.yaw
                    << ", " << read.pitch);
        const double off = std::max(std::fabs(read.yaw - shown.yaw), std::fabs(read.pitch - shown.pitch));
        CHECK(off < 3);
        worst_read_back = std::max(worst_read_back, off);
    }
    const double of_c = shareExplainedByAngles(c, angles), of_e = shareExplainedByAngles(e, angles);
    // Values unrelated to the angles would give 3/9 = 33% on average over 10 frames (3 slopes and
    // a constant fitted to them): e is below that (11%), c far above (67%; e = c would give c's).
    CHECK(of_c > 0.5);
    CHECK(of_e < 0.25);
    WARN("held-out photos: the angles explain " << 100 * of_c << "% of c's variance, " << 100 * of_e
                                                << "% of e's; e drawn at their angles reads back within "
                                                << worst_read_back << " degrees");
}
