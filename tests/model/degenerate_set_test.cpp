// Training sets that cannot make a model (copies of one photo, a photo too small to hold a
// face, broken folders): a clear error naming what is wrong, before anything is written.
#include "error.h"
#include "test_support.h"

#include <catch2/catch.hpp>
#include <filesystem>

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
