// The .aam loader on real model files edited record by record, with the checksum repaired, so
// that each edit reaches the checks behind the CRC (a file with a bad CRC is refused at the door).
#include "aam_model.h"
#include "aamrt/crc32.h"
#include "error.h"
#include "file_io.h"
#include "float_renderer.h"
#include "model_bytes.h"
#include "test_support.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>

using namespace aam;
using aam::test::ModelBytes;
using aam::test::TempDir;

namespace {

using aam::test::refusal;

// A small real model of the bundled training photos (58 samples, quick to train), saved.
const std::vector<std::uint8_t>& smallModelFile()
{
    static const std::vector<std::uint8_t> bytes = [] {
        TrainOptions options;
        options.sampling = Sampling::Subdivide;
        options.subdivisions = 0;
        options.face_width = 40;
        options.shape_modes.count = options.texture_modes.count = options.appearance_modes.count = 3;
        TrainReport report;
        const AamModel model = train(aam::test::cootesTrain(), options, report);
        TempDir dir;
        saveModel(dir.path("small.aam"), model);
        return readFileBytes(dir.path("small.aam"));
    }();
    return bytes;
}


}  // namespace

TEST_CASE("the record editor round-trips an unedited model", "[model-file]")
{
    ModelBytes file(smallModelFile());
    CHECK(file.withCrc() == smallModelFile());
    CHECK(file.cols("training.names") == 1);
    const AamModel model = parseModel(file.withCrc(), "small.aam");
    CHECK(model.sampleCount() == 58);
}

TEST_CASE("a text record with no columns is refused, not read past the file", "[model-file]")
{
    // A zero side used to skip the size check; the text reader then read `rows` bytes.
    for (const std::string name : {"training.names", "expressions.names"}) {
        ModelBytes file(smallModelFile());
        file.setCols(name, 0);
        file.setRows(name, std::uint64_t(1) << 26);  // 64 MiB: read past the buffer, not refused by the allocator
        CHECK_THAT(refusal(file.withCrc()), Catch::Contains("text record '" + name + "' has 0 columns"));
    }
}

TEST_CASE("a matrix record with one zero side cannot claim an absurd other side", "[model-file]")
{
    ModelBytes file(smallModelFile());
    file.setCols("expressions.c", 0);
    file.setRows("expressions.c", ~std::uint64_t(0));
    CHECK_THAT(refusal(file.withCrc()), Catch::Contains("record 'expressions.c' is larger than the file"));
}

TEST_CASE("a reference frame larger than the file's mean shape and samples can use is refused", "[model-file]")
{
    // A 14 KB model claiming a 16384 x 16384 frame used to take 25 s and 3.2 GB to render.
    SECTION("a huge frame around the real mean shape")
    {
        ModelBytes file(smallModelFile());
        file.setValue("meta", 1, 16384);
        file.setValue("meta", 2, 16384);
        CHECK_THAT(refusal(file.withCrc()), Catch::Contains("16384x16384") && Catch::Contains("each side must be"));
        file.setValue("meta", 1, 4000);
        file.setValue("meta", 2, 4000);
        CHECK_THAT(refusal(file.withCrc()), Catch::Contains("larger than its mean shape and border"));
    }
    SECTION("a mean shape, samples and frame all scaled up")
    {
        // Consistent geometry, but 58 samples over 7 M pixels: more than the few sampled
        // triangles of the file can texture (and what the trainer would refuse to make).
        ModelBytes file(smallModelFile());
        const double scale = 60;
        double max[2] = {0, 0};
        for (std::size_t k = 0; k < file.rows("frame.mean_shape"); ++k) {
            file.setValue("frame.mean_shape", k, file.value("frame.mean_shape", k) * scale);
            max[k % 2] = std::max(max[k % 2], file.value("frame.mean_shape", k));
        }
        for (std::size_t i = 0; i < file.rows("frame.samples"); ++i)
            for (std::size_t k : {4, 5})
                file.setValue("frame.samples", 6 * i + k, file.value("frame.samples", 6 * i + k) * scale);
        file.setValue("meta", 1, std::ceil(max[0]) + 4);
        file.setValue("meta", 2, std::ceil(max[1]) + 4);
        CHECK_THAT(refusal(file.withCrc()), Catch::Contains("more than 256 pixels for each of its 93 subdivided triangles"));
    }
    SECTION("a sample outside the frame")
    {
        ModelBytes file(smallModelFile());
        file.setValue("frame.samples", 6 * 7 + 4, -500);
        CHECK_THAT(refusal(file.withCrc()), Catch::Contains("sample 7 lies outside the reference frame"));
    }
    SECTION("the real frames of dense and subdivided models load")
    {
        CHECK_NOTHROW(parseModel(smallModelFile(), "small.aam"));
        TempDir dir;
        saveModel(dir.path("dense.aam"), aam::test::cootesModel());
        CHECK(loadModel(dir.path("dense.aam")).frame.width == aam::test::cootesModel().frame.width);
    }
}

TEST_CASE("the trainer refuses a subdivided frame its few triangles cannot texture", "[model-file][train]")
{
    TrainOptions options;
    options.sampling = Sampling::Subdivide;
    options.subdivisions = 0;
    options.face_width = 1000;
    TrainReport report;
    CHECK_THROWS_WITH(train(aam::test::cootesTrain(), options, report),
                      Catch::Contains("more than 256 pixels for each of its 93 subdivided triangles"));
}
