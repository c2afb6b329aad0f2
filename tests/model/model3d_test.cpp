// The 3D shape in the model file (aam train --3d; docs/pose3d.md, docs/model.md) on real data:
// franck's 20 marked training frames give a small model its 3D shape, which must come back from
// the file exactly; a file written before 3D must load and be written back byte for byte; a 3D
// section that is cut short, from a later layout or hostile must be refused naming the file;
// the turntable must turn the head the way the angles say.
#include "aam_model.h"
#include "error.h"
#include "expression_apart.h"
#include "file_io.h"
#include "model3d.h"
#include "model_bytes.h"
#include "float_renderer.h"
#include "sheets3d.h"
#include "franck_model3d.h"
#include "test_support.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

using namespace aam;
using aam::test::ModelBytes;
using aam::test::TempDir;

namespace {

using aam::test::refusal;

// A small grey model of franck's training frames (68 samples: quick) with the 3D shape of
// their marks: the views `aam train --3d` takes without --3d-from.
const AamModel& franckModel3d()
{
    static const AamModel model = [] {
        TrainOptions options;
        options.sampling = Sampling::Subdivide;
        options.subdivisions = 0;
        options.face_width = 60;
        options.shape_modes.count = options.texture_modes.count = options.appearance_modes.count = 3;
        return aam::test::franckWithShape3d(options);
    }();
    return model;
}

const std::vector<std::uint8_t>& franckFile3d()
{
    static const std::vector<std::uint8_t> bytes = [] {
        TempDir dir;
        saveModel(dir.path("f.aam"), franckModel3d());
        return readFileBytes(dir.path("f.aam"));
    }();
    return bytes;
}


// The landmarks' horizontal positions relative to their mean: where the nose tip sits across
// the face.
double noseAcross(const Shape& points)
{
    double mean = 0;
    for (int k = 0; k < pointCount(points); ++k)
        mean += points[2 * k] / pointCount(points);
    return points[2 * 30] - mean;  // iBUG point 30: the nose tip
}

}  // namespace

TEST_CASE("3D model: the training photos' marks give a face-like 3D shape in the reference frame", "[pose3d][model3d]")
{
    const AamModel& model = franckModel3d();
    const Shape3dModel& s = model.shape3d;
    REQUIRE(!s.empty());
    CHECK(s.pointCount() == 68);
    CHECK(s.modeCount() == 3);
    CHECK(s.viewCount() == 20);
    REQUIRE(s.sources.size() == 1);
    CHECK(s.sources[0].views == 20);
    // Posed at the reference rotation, the mean lies on the 2D model's mean shape (in its
    // pixels: the face is 60 wide) within a few pixels; the nose stands in front of the eyes.
    const pose3d::PosedShape front = pose3d::turnedMean(s, 0);
    const double off = std::sqrt((front.points - model.frame.mean_shape).squaredNorm() / 68);
    INFO("the 3D mean at the reference pose is " << off << " px from the 2D mean shape; depth/width "
                                                 << s.depthOverWidth() << "; reprojection " << s.rms_px);
    CHECK(off < 1.5);
    CHECK(s.rms_px < 1.5);
    CHECK(s.depthOverWidth() > 0.3);
    CHECK(s.mean(2, 30) < s.mean(2, 36));
    CHECK(s.mean(2, 30) < s.mean(2, 45));
    // Its face frame: the photos' marks mirrored turn and roll the other way within 3 degrees
    // (1.65 and 1.35 measured), as the held-out frames' do (docs/pose3d.md).
    INFO("mirror check: yaw " << s.mirror_yaw_deg << ", roll " << s.mirror_roll_deg << " degrees");
    CHECK(s.mirror_yaw_deg >= 0);
    CHECK(s.mirror_yaw_deg < Shape3dModel::kLooseMirrorDegrees);
    CHECK(s.mirror_roll_deg < Shape3dModel::kLooseMirrorDegrees);
}

TEST_CASE("3D model: the stored 3D shape comes back from the file exactly", "[pose3d][model3d]")
{
    AamModel model = franckModel3d();
    model.shape3d.fit_weight = 20;  // as aam build --3d stores it
    TempDir dir;
    saveModel(dir.path("f.aam"), model);
    const AamModel back = loadModel(dir.path("f.aam"));
    const Shape3dModel &a = model.shape3d, &b = back.shape3d;
    CHECK(b.mean == a.mean);
    CHECK(b.modes == a.modes);
    CHECK(b.mode_sd == a.mode_sd);
    CHECK(b.mirror == a.mirror);
    CHECK(b.reference_rotation == a.reference_rotation);
    CHECK(b.reference_offset == a.reference_offset);
    CHECK(b.rms_px == a.rms_px);
    CHECK(b.rigid_rms_px == a.rigid_rms_px);
    CHECK(b.depth_condition == a.depth_condition);
    CHECK(b.symmetric == a.symmetric);
    CHECK(b.fit_weight == 20);
    CHECK(b.mirror_yaw_deg == a.mirror_yaw_deg);
    CHECK(b.mirror_roll_deg == a.mirror_roll_deg);
    REQUIRE(a.c_per_degree.rows() == model.appearanceModes());
    CHECK(b.c_per_degree == a.c_per_degree);
    REQUIRE(b.sources.size() == a.sources.size());
    CHECK(b.sources[0].name == a.sources[0].name);
    CHECK(b.sources[0].views == a.sources[0].views);
    CHECK(b.sources[0].rms_px == a.sources[0].rms_px);
    CHECK(back.frame.mean_shape == model.frame.mean_shape);
    CHECK(back.appearance.basis == model.appearance.basis);
    // And written again, the same bytes.
    saveModel(dir.path("again.aam"), back);
    CHECK(readFileBytes(dir.path("again.aam")) == readFileBytes(dir.path("f.aam")));
}

TEST_CASE("3D model: a model file written before 3D loads without one and is written back byte for byte",
          "[pose3d][model3d]")
{
    const std::string old_path = std::string(AAM_TEST_FIXTURES) + "/pre3d-franck-small.aam";
    const AamModel old = loadModel(old_path);
    CHECK(old.shape3d.empty());
    CHECK(old.pointCount() == 68);
    CHECK(old.appearanceModes() == 3);
    TempDir dir;
    saveModel(dir.path("resaved.aam"), old);
    CHECK(readFileBytes(dir.path("resaved.aam")) == readFileBytes(old_path));
}

TEST_CASE("3D model: a record the loader does not ask for is skipped (how a 2D-only reader takes a 3D file)",
          "[pose3d][model3d]")
{
    // The loaders before the 3D section read the records they name and skip the rest: this one
    // does so for a record of a later section, as they do for the 3D section.
    ModelBytes file(franckFile3d());
    file.appendScalar("later.section", 1);
    const AamModel m = parseModel(file.withCrc(), "later.aam");
    CHECK(m.shape3d.mean == franckModel3d().shape3d.mean);
}

TEST_CASE("3D model: a 3D section written before its fit weight, mirror check and c's slopes loads with the constraint off",
          "[pose3d][model3d]")
{
    ModelBytes file(franckFile3d());
    file.setValue("shape3d.fit_weight", 0, 5);
    CHECK(parseModel(file.withCrc(), "weighted.aam").shape3d.fit_weight == 5);
    file.remove("shape3d.fit_weight");
    file.remove("shape3d.mirror_check");
    file.remove("shape3d.c_per_degree");
    const AamModel m = parseModel(file.withCrc(), "older.aam");
    CHECK(m.shape3d.fit_weight == 0);
    CHECK(m.shape3d.c_per_degree.size() == 0);  // the expression not learnt apart
    CHECK_FALSE(pose3d::hasCByAngles(m));
    CHECK(m.shape3d.mirror_yaw_deg == -1);  // not measured
    CHECK(m.shape3d.mean == franckModel3d().shape3d.mean);
}

TEST_CASE("3D model: a 3D section from a later layout, cut short or hostile is refused naming the file",
          "[pose3d][model3d]")
{
    auto edited = [](auto edit) {
        ModelBytes file(franckFile3d());
        edit(file);
        return refusal(file.withCrc());
    };
    SECTION("a later layout of the section")
    {
        CHECK_THAT(edited([](ModelBytes& f) { f.setValue("shape3d.version", 0, 2); }),
                   Catch::Contains("the 3D shape section is version 2; this build reads version 1"));
    }
    SECTION("records missing")
    {
        CHECK_THAT(edited([](ModelBytes& f) { f.remove("shape3d.version"); }),
                   Catch::Contains("no 'shape3d.version' record"));
        CHECK_THAT(edited([](ModelBytes& f) { f.remove("shape3d.modes"); }),
                   Catch::Contains("missing record 'shape3d.modes'"));
        CHECK_THAT(edited([](ModelBytes& f) { f.remove("shape3d.sources.fit"); }),
                   Catch::Contains("missing record 'shape3d.sources.fit'"));
    }
    SECTION("the file cut inside the section, its checksum recomputed")
    {
        const std::vector<std::uint8_t>& whole = franckFile3d();
        const std::size_t modes_at = ModelBytes(whole).valuesAt("shape3d.modes");
        std::vector<std::uint8_t> cut(whole.begin(), whole.begin() + std::ptrdiff_t(modes_at + 100));
        cut.resize(cut.size() + 4);  // the checksum's place
        const std::uint32_t crc = aamrt::crc32(cut.data(), cut.size() - 4);
        std::memcpy(cut.data() + cut.size() - 4, &crc, 4);
        CHECK_THAT(refusal(cut), Catch::Contains("record 'shape3d.modes' is larger than the file"));
    }
    SECTION("shapes and values that do not fit the model")
    {
        CHECK_THAT(edited([](ModelBytes& f) { f.setValue("shape3d.mean", 7, std::nan("")); }),
                   Catch::Contains("record 'shape3d.mean' holds a value that is not finite"));
        CHECK_THAT(edited([](ModelBytes& f) { f.setValue("shape3d.mode_sd", 1, -1); }),
                   Catch::Contains("record 'shape3d.mode_sd' holds a negative sd"));
        CHECK_THAT(edited([](ModelBytes& f) { f.setValue("shape3d.reference_rotation", 0, 2); }),
                   Catch::Contains("record 'shape3d.reference_rotation' is not a rotation"));
        CHECK_THAT(edited([](ModelBytes& f) { f.setInt("shape3d.mirror", 1, 68); }),
                   Catch::Contains("record 'shape3d.mirror' refers to point 68 of 68"));
        // Point 0's partner said to be 1, whose partner is 15: no swap of the numbering.
        CHECK_THAT(edited([](ModelBytes& f) { f.setInt("shape3d.mirror", 1, 1); }),
                   Catch::Contains("'shape3d.mirror' is not a left-right swap of the points (at point 0)"));
        CHECK_THAT(edited([](ModelBytes& f) { f.setValue("shape3d.sources.fit", 0, 0.5); }),
                   Catch::Contains("'shape3d.sources.fit' holds an implausible view count"));
        CHECK_THAT(edited([](ModelBytes& f) { f.setValue("shape3d.fit", 3, 7); }),
                   Catch::Contains("'shape3d.fit' holds an implausible"));
        CHECK_THAT(edited([](ModelBytes& f) { f.setValue("shape3d.fit_weight", 0, 1000); }),
                   Catch::Contains("record 'shape3d.fit_weight' is not a weight from 0 to 100"));
        CHECK_THAT(edited([](ModelBytes& f) { f.setValue("shape3d.fit_weight", 0, -1); }),
                   Catch::Contains("record 'shape3d.fit_weight' is not a weight from 0 to 100"));
        CHECK_THAT(edited([](ModelBytes& f) { f.setValue("shape3d.mirror_check", 1, -2); }),
                   Catch::Contains("record 'shape3d.mirror_check' holds angles outside 0-360 degrees"));
        CHECK_THAT(edited([](ModelBytes& f) { f.setValue("shape3d.c_per_degree", 4, 1e6); }),
                   Catch::Contains("record 'shape3d.c_per_degree' holds a slope beyond"));
        CHECK_THAT(edited([](ModelBytes& f) { f.setValue("shape3d.c_per_degree", 0, std::nan("")); }),
                   Catch::Contains("record 'shape3d.c_per_degree' holds a value that is not finite"));
        // Slopes for another mode count than the appearance model's.
        CHECK_THAT(edited([](ModelBytes& f) { f.setCols("shape3d.c_per_degree", 2); }), Catch::StartsWith("edited.aam: "));
    }
    SECTION("a mean of another point count, its file otherwise consistent")
    {
        // One point fewer in the mean: the record shrinks and the records after it shift, so
        // the loader meets a misread record, named, not a crash.
        const std::string why = edited([](ModelBytes& f) { f.setCols("shape3d.mean", 67); });
        CHECK_THAT(why, Catch::StartsWith("edited.aam: "));
    }
    SECTION("the damaged file on disk is named")
    {
        TempDir dir;
        std::vector<std::uint8_t> bytes = franckFile3d();
        bytes[bytes.size() - 200] ^= 0xff;
        writeFileAtomic(dir.path("damaged.aam"), bytes);
        CHECK_THROWS_WITH(loadModel(dir.path("damaged.aam")),
                          Catch::StartsWith(dir.path("damaged.aam") + ": ") && Catch::Contains("checksum mismatch"));
    }
}

TEST_CASE("3D model: the turntable turns the head the way yaw says, and its yaw 0 is the 2D mean face",
          "[pose3d][model3d]")
{
    const AamModel& model = franckModel3d();
    // Positive yaw: the head turned to the image's right, so the nose tip moves right across
    // the face (docs/pose3d.md), on the drawn landmarks of the avatar.
    double last = -1e9;
    int culled_at_30 = 0;
    const Pose placement = pose3d::turntablePose(model, 30, 160, 160);
    for (double yaw : {-30.0, -15.0, 0.0, 15.0, 30.0}) {
        Shape drawn;
        int culled = 0;
        const cv::Mat image = pose3d::avatarAtYaw(model, yaw, placement, 160, 160, &drawn, &culled);
        CHECK(image.type() == CV_8UC3);
        // The whole head inside the picture at every turn.
        for (int k = 0; k < pointCount(drawn); ++k)
            CHECK((drawn[2 * k] >= 0 && drawn[2 * k] <= 159 && drawn[2 * k + 1] >= 0 && drawn[2 * k + 1] <= 159));
        const double across = noseAcross(drawn);
        INFO("yaw " << yaw << ": the nose tip " << across << " px across the face, " << culled << " triangles culled");
        CHECK(across > last + 2);
        last = across;
        if (yaw == 0)
            CHECK(culled == 0);
        if (yaw == 30)
            culled_at_30 = culled;
    }
    CHECK(culled_at_30 < int(model.frame.triangles.size()) / 4);
    // The angles agree: 20 degrees of turn adds 20 degrees of yaw to the reference pose.
    const double reference_yaw = pose3d::anglesOf(pose3d::turnedMean(model.shape3d, 0).rotation).yaw;
    CHECK(pose3d::anglesOf(pose3d::turnedMean(model.shape3d, 20).rotation).yaw - reference_yaw == Approx(20).margin(1));
    // Yaw 0 is the mean face as the 2D renderer draws it on the 2D mean shape, within the
    // 3D mean's reprojection: most pixels agree closely.
    const int size = 160;
    const cv::Mat turned = pose3d::avatarAtYaw(model, 0, placement, size, size);
    cv::Mat flat = renderShapeTexture(model, model.frame.mean_shape, model.texture.mean, placement, size, size,
                                      cv::Scalar::all(255));
    cv::Mat flat_rgb;
    cv::cvtColor(flat, flat_rgb, cv::COLOR_GRAY2RGB);
    const double psnr = cv::PSNR(turned, flat_rgb);
    INFO("yaw 0 against the 2D mean face: PSNR " << psnr << " dB");
    CHECK(psnr > 22);  // 23.9 dB measured (24.9 before the depth prior made the face shallower)
}

TEST_CASE("3D model: the turned avatar culls the triangles facing away and shows the nearer of two that overlap",
          "[pose3d][model3d]")
{
    const AamModel& model = franckModel3d();
    const int size = 160;
    const Pose placement = pose3d::turntablePose(model, 30, size, size);
    const pose3d::AvatarGeometry g = pose3d::avatarGeometry(model, 30, placement);
    const auto& triangles = model.frame.triangles;
    auto area = [](const Shape& s, const Triangle& t) {
        return (s[2 * t[1]] - s[2 * t[0]]) * (s[2 * t[2] + 1] - s[2 * t[0] + 1]) -
               (s[2 * t[1] + 1] - s[2 * t[0] + 1]) * (s[2 * t[2]] - s[2 * t[0]]);
    };
    // Drawn: exactly the triangles wound as in the 2D mean shape, far to near.
    std::vector<bool> drawn(triangles.size(), false);
    double last_depth = 1e300;
    for (int i : g.order) {
        const Triangle& t = triangles[std::size_t(i)];
        drawn[std::size_t(i)] = true;
        CHECK(area(g.points, t) * area(model.frame.mean_shape, t) > 0);
        const double depth = (g.depth[t[0]] + g.depth[t[1]] + g.depth[t[2]]) / 3;
        CHECK(depth <= last_depth);
        last_depth = depth;
    }
    int culled = 0;
    for (std::size_t i = 0; i < triangles.size(); ++i)
        if (!drawn[i]) {
            ++culled;
            CHECK(area(g.points, triangles[i]) * area(model.frame.mean_shape, triangles[i]) <= 0);
        }
    CHECK(culled == g.culled);
    // Where two drawn triangles overlap (the turned nose over the cheek behind it), the avatar
    // shows the nearer one's texture: each triangle warped alone says what it would put there.
    const cv::Mat reference = referenceImage(model, model.texture.mean, model.alpha, model.beta);
    const cv::Mat avatar = pose3d::avatarAtYaw(model, 30, placement, size, size);
    std::vector<int> nearest(std::size_t(size * size), -1), farthest(std::size_t(size * size), -1),
        covers(std::size_t(size * size), 0);
    std::vector<cv::Mat> alone(triangles.size());
    for (int i : g.order) {  // far to near: the last to cover a pixel is the nearest
        alone[std::size_t(i)] = cv::Mat(size, size, CV_8UC1, cv::Scalar(255));
        cv::Mat mask(size, size, CV_8UC1, cv::Scalar(0));
        warpReferenceTriangles(model, reference, g.points, std::vector<int>{i}, alone[std::size_t(i)], mask);
        for (int p = 0; p < size * size; ++p)
            if (mask.data[p]) {
                if (covers[std::size_t(p)]++ == 0)
                    farthest[std::size_t(p)] = i;
                nearest[std::size_t(p)] = i;
            }
    }
    int overlapping = 0, shown_nearest = 0, telling = 0;
    for (int p = 0; p < size * size; ++p)
        if (covers[std::size_t(p)] >= 2) {
            ++overlapping;
            const std::uint8_t want = alone[std::size_t(nearest[std::size_t(p)])].data[p];
            shown_nearest += avatar.data[3 * p] == want;
            // Pixels where the farther triangle would have shown something else: the ones
            // that tell a right order from a wrong one.
            telling += alone[std::size_t(farthest[std::size_t(p)])].data[p] != want;
        }
    INFO(overlapping << " pixels covered twice at yaw 30 (" << telling << " where the order shows), " << shown_nearest
                     << " showing the nearer triangle");
    CHECK(telling > 10);
    CHECK(shown_nearest == overlapping);
}

TEST_CASE("3D model: the turntable clip is a Y4M of the frames asked for", "[pose3d][model3d]")
{
    const std::vector<std::uint8_t> y4m = pose3d::turntableY4m(franckModel3d(), 6, 24, 64);
    const std::string header = "YUV4MPEG2 W64 H64 F24:1 Ip A1:1 C420jpeg\n";
    REQUIRE(y4m.size() == header.size() + 6 * (6 + 64 * 64 * 3 / 2));
    CHECK(std::string(y4m.begin(), y4m.begin() + std::ptrdiff_t(header.size())) == header);
    const auto first_frame = y4m.begin() + std::ptrdiff_t(header.size());
    CHECK(std::string(first_frame, first_frame + 6) == "FRAME\n");
    const std::vector<double> yaws = pose3d::turntableYaws(48);
    CHECK(yaws[0] == 0);
    CHECK(*std::max_element(yaws.begin(), yaws.end()) == Approx(30));
    CHECK(*std::min_element(yaws.begin(), yaws.end()) == Approx(-30));
}

TEST_CASE("3D model: views of another point count are refused naming their source", "[pose3d][model3d]")
{
    pose3d::ViewSource wrong{"wrong.txt", {Shape::Zero(2 * 58), Shape::Zero(2 * 58), Shape::Zero(2 * 58)}};
    CHECK_THROWS_WITH(pose3d::buildShape3dModel(franckModel3d(), {wrong}),
                      Catch::Contains("wrong.txt: a view has 58 points, the model 68"));
    TempDir dir;
    const std::string few = dir.write("few.txt", "# frame tracked residual x y\n0 1 0.1 1 2 3 4 5 6 7 8\n");
    CHECK_THROWS_WITH(pose3d::trackedSource(few, 68), Catch::StartsWith(few + ": has 4 points a frame, the model 68"));
    const std::string lost = dir.write("lost.txt", "0 0 0.9 1 2 3 4 5 6 7 8\n");
    CHECK_THROWS_WITH(pose3d::trackedSource(lost, 4), Catch::Contains("lost.txt: has no tracked frame"));
}
