// The 68-point measures that choose frames, and dlib behind the generic landmarker, on the
// bundled videos' checked marks (data/video/*/: dlib's points corrected by eye).
#include "generic_landmarker.h"
#include "ibug68.h"
#include "dataset.h"
#include "procrustes.h"

#include <catch2/catch.hpp>
#include <algorithm>
#include <filesystem>
#include <map>

namespace {

using namespace aam;
using namespace aam::build;

std::string dataPath(const std::string& relative) { return std::string(AAM_DATA_DIR) + "/" + relative; }

std::map<std::string, Shape> marksIn(const std::string& folder)
{
    std::map<std::string, Shape> marks;
    for (const auto& entry : std::filesystem::directory_iterator(dataPath(folder)))
        if (entry.path().extension() == ".pts")
            marks[entry.path().stem().string()] = readPts(entry.path().string());
    return marks;
}

template <class Measure>
std::string extremeFrame(const std::map<std::string, Shape>& marks, Measure measure, bool largest)
{
    auto better = [&](const auto& a, const auto& b) { return measure(measureFace(a.second)) < measure(measureFace(b.second)); };
    return largest ? std::max_element(marks.begin(), marks.end(), better)->first
                   : std::min_element(marks.begin(), marks.end(), better)->first;
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

}  // namespace

TEST_CASE("the eye measure finds the blink among the cap12_edit training frames", "[build]")
{
    const auto marks = marksIn("video/cap12_edit/train");
    REQUIRE(marks.size() == 20);
    CHECK(extremeFrame(marks, [](const FaceMeasures& m) { return m.eye_opening; }, false) == "frame_00641");
    std::vector<double> openings;
    for (const auto& [name, shape] : marks)
        openings.push_back(measureFace(shape).eye_opening);
    // The blink's eyes are far more closed than the set's usual (the chooser's blink test).
    CHECK(measureFace(marks.at("frame_00641")).eye_opening < 0.6 * median(openings));
}

TEST_CASE("the mouth measure finds the widest mouth of the cap12_edit held-out frames", "[build]")
{
    const auto marks = marksIn("video/cap12_edit/heldout");
    // README: 357 is the mouth open widest.
    CHECK(extremeFrame(marks, [](const FaceMeasures& m) { return m.mouth_opening; }, true) == "frame_00357");
    CHECK(measureFace(marks.at("frame_00357")).mouth_opening > 0.25);
}

TEST_CASE("a horizontally mirrored face turns and rolls the other way", "[build]")
{
    for (const auto& [name, shape] : marksIn("video/cap12_edit/train")) {
        // Mirror x and renumber the points as the mirrored face's (iBUG's left-right pairs).
        static const int mirror[68] = {16, 15, 14, 13, 12, 11, 10, 9,  8,  7,  6,  5,  4,  3,  2,  1,  0,
                                       26, 25, 24, 23, 22, 21, 20, 19, 18, 17, 27, 28, 29, 30, 35, 34, 33,
                                       32, 31, 45, 44, 43, 42, 47, 46, 39, 38, 37, 36, 41, 40, 54, 53, 52,
                                       51, 50, 49, 48, 59, 58, 57, 56, 55, 64, 63, 62, 61, 60, 67, 66, 65};
        Shape mirrored(shape.size());
        for (int i = 0; i < 68; ++i) {
            mirrored[2 * i] = 400 - shape[2 * mirror[i]];
            mirrored[2 * i + 1] = shape[2 * mirror[i] + 1];
        }
        const FaceMeasures a = measureFace(shape), b = measureFace(mirrored);
        INFO(name);
        CHECK(b.turn == Approx(-a.turn).margin(1e-9));
        CHECK(b.roll_deg == Approx(-a.roll_deg).margin(1e-9));
        CHECK(b.eye_opening == Approx(a.eye_opening).epsilon(1e-9));
        CHECK(b.mouth_opening == Approx(a.mouth_opening).epsilon(1e-9));
    }
}

TEST_CASE("crossed inner lips are merged, lips as marked are left alone", "[build]")
{
    const auto marks = marksIn("video/cap12_edit/train");
    int untouched = 0;
    for (const auto& [name, shape] : marks) {
        Shape same = shape;
        untouched += mergeCrossedLips(same) == 0 && same == shape;
    }
    CHECK(untouched == int(marks.size()));
    // Frame 357's mouth open: push the upper inner lip below the lower one, as a generic
    // landmarker leaves a closed mouth, and the pairs meet in the middle.
    Shape crossed = marksIn("video/cap12_edit/heldout").at("frame_00357");
    for (auto [upper, lower] : {std::pair{61, 67}, std::pair{62, 66}, std::pair{63, 65}})
        std::swap(crossed[2 * upper + 1], crossed[2 * lower + 1]);
    Shape merged = crossed;
    CHECK(mergeCrossedLips(merged) == 3);
    for (auto [upper, lower] : {std::pair{61, 67}, std::pair{62, 66}, std::pair{63, 65}}) {
        CHECK(merged[2 * upper] == Approx(merged[2 * lower]));
        CHECK(merged[2 * upper + 1] == Approx((crossed[2 * upper + 1] + crossed[2 * lower + 1]) / 2));
    }
}

TEST_CASE("no checked mark folds the mesh, an eye turned inside out does", "[build]")
{
    const auto marks = marksIn("video/franck/train");
    std::vector<Shape> shapes;
    for (const auto& [name, shape] : marks)
        shapes.push_back(shape);
    const ProcrustesResult gpa = generalisedProcrustes(shapes);
    for (std::size_t i = 0; i < shapes.size(); ++i)
        CHECK_FALSE(foldsOver(gpa.aligned[i], gpa.mean, ibug68Mesh()));
    Shape folded = gpa.aligned.front();
    std::swap(folded[2 * 37 + 1], folded[2 * 41 + 1]);  // the upper and lower lid swapped
    std::swap(folded[2 * 38 + 1], folded[2 * 40 + 1]);
    CHECK(foldsOver(folded, gpa.mean, ibug68Mesh()));
}

TEST_CASE("dlib finds the one face of every held-out video frame, near its checked marks", "[build][dlib]")
{
    auto landmarker = openDlibLandmarker();
    for (const std::string video : {"franck", "cap12_edit"}) {
        for (const auto& [name, truth] : marksIn("video/" + video + "/heldout")) {
            const cv::Mat grey = loadImage(dataPath("video/" + video + "/heldout/" + name + ".png"), 1);
            const auto faces = landmarker->findFaces(grey);
            INFO(video << " " << name);
            REQUIRE(faces.size() == 1);
            CHECK(faces[0].score > 0);
            double error = 0;
            for (int i = 0; i < 68; ++i)
                error += std::hypot(faces[0].points[2 * i] - truth[2 * i], faces[0].points[2 * i + 1] - truth[2 * i + 1]);
            // The marks are dlib's proposals, a few points moved by eye: close, but not equal.
            CHECK(error / 68 < 2.5);
            // Carried into the detector's own box, the points come out the same.
            const Shape again = landmarker->landmarksIn(grey, faces[0].box);
            CHECK((again - faces[0].points).cwiseAbs().maxCoeff() < 1e-9);
        }
    }
}

TEST_CASE("a missing landmarker model is named with how to get it", "[build][dlib]")
{
    CHECK_THROWS_WITH(openDlibLandmarker("/nonexistent/shape.dat"), Catch::Contains("libdlib-data"));
}
