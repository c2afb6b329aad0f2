// Training sets that cannot make a model (copies of one photo, a photo too small to hold a
// face, broken folders): a clear error naming what is wrong, before anything is written.
#include "error.h"
#include "landmarks.h"
#include "test_support.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

using namespace aam;
using aam::test::cootesTrain;
using aam::test::TempDir;

namespace fs = std::filesystem;

namespace {

// `copies` copies of one bundled photo and its landmarks, under different names.
void copiesOfOnePhoto(const TempDir& dir, int copies)
{
    const AnnotatedImage& photo = cootesTrain().front();
    for (int i = 0; i < copies; ++i) {
        const std::string stem = "copy" + std::to_string(i);
        fs::copy_file(photo.image_path, dir.path(stem + ".png"));
        fs::copy_file(photo.landmark_path, dir.path(stem + ".pts"));
    }
}

AamModel trainFolder(const std::string& folder)
{
    TrainReport report;
    return train(readDataset({folder}, true), TrainOptions{}, report);
}

}  // namespace

TEST_CASE("copies of one photo are refused as a set that does not vary", "[train][errors]")
{
    // Two copies used to crash in the appearance PCA (shape variance 0, r infinite); five
    // trained a model with 0 appearance modes that `aam export` then refused.
    for (int copies : {2, 5}) {
        CAPTURE(copies);
        TempDir dir;
        copiesOfOnePhoto(dir, copies);
        CHECK_THROWS_WITH(trainFolder(dir.path()),
                          Catch::Contains("aligned shapes that do not vary") && Catch::Contains("copy0.png") &&
                              Catch::Contains("copies of one photo"));
    }
}

TEST_CASE("two different photos still train", "[train]")
{
    TempDir dir;
    for (int i = 0; i < 2; ++i)
        aam::test::copyAnnotated(cootesTrain()[std::size_t(i)], dir.path());
    const AamModel model = trainFolder(dir.path());
    CHECK(model.appearanceModes() == 1);
    CHECK(model.shape.modes() == 1);
}

TEST_CASE("a landmark file whose points all coincide is refused naming the file", "[dataset][errors]")
{
    // The alignment used to say only "cannot align a shape whose points all coincide".
    TempDir dir;
    for (int i = 0; i < 3; ++i)
        aam::test::copyAnnotated(cootesTrain()[std::size_t(i)], dir.path());
    const std::string stem = cootesTrain()[1].name;
    writePts(dir.path(stem + ".pts"), Shape::Constant(2 * 58, 10.0));
    CHECK_THROWS_WITH(readDataset({dir.path()}, true),
                      Catch::Contains(stem + ".pts") && Catch::Contains("all 58 points are at (10"));
}

TEST_CASE("a photo too small to hold a face is refused naming the photo", "[train][errors]")
{
    // A 1x1 photo samples one grey level everywhere; normalising it used to fail with a message
    // that named no file.
    TempDir dir;
    for (int i = 0; i < 3; ++i)
        aam::test::copyAnnotated(cootesTrain()[std::size_t(i)], dir.path());
    const AnnotatedImage& real = cootesTrain().front();
    cv::imwrite(dir.path("zz_tiny.png"), cv::Mat(1, 1, CV_8UC1, cv::Scalar(128)));
    Shape inside = real.points;
    for (int k = 0; k < pointCount(inside); ++k) {
        inside[2 * k] /= real.width;
        inside[2 * k + 1] /= real.height;
    }
    writePts(dir.path("zz_tiny.pts"), inside);
    CHECK_THROWS_WITH(trainFolder(dir.path()), Catch::Contains("zz_tiny.png: ") && Catch::Contains("texture"));
}

TEST_CASE("a symlink loop in a training folder is skipped with a note", "[dataset]")
{
    // is_regular_file() on a looping link used to throw std::filesystem::filesystem_error.
    TempDir dir;
    for (int i = 0; i < 3; ++i)
        aam::test::copyAnnotated(cootesTrain()[std::size_t(i)], dir.path());
    fs::create_symlink("loop.png", dir.path("loop.png"));
    fs::create_symlink("other.pts", dir.path("loop.pts"));
    fs::create_symlink("loop.pts", dir.path("other.pts"));
    CHECK(readDataset({dir.path()}, true).size() == 3);
}
