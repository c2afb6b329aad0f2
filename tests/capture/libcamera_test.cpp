// The libcamera backend on a machine without cameras: it starts, lists none, and asking for
// a camera is a clear error rather than a crash or a hang.
#include "libcamera_source.h"
#include "test_util.h"

#include <catch2/catch.hpp>

using namespace aam::capture;
using namespace aam::capture::test;

namespace {
const Environment kQuiet = {{"LIBCAMERA_LOG_LEVELS", "*:ERROR"}};
}

TEST_CASE("libcamera lists zero cameras here", "[capture][libcamera]")
{
    setenv("LIBCAMERA_LOG_LEVELS", "*:ERROR", 1);
    std::vector<LibcameraInfo> cameras = {{"stale", "entry"}};
    REQUIRE(listLibcameraCameras(cameras).isOk());
    CHECK(cameras.empty());
}

TEST_CASE("aam-capture --list says libcamera has no cameras", "[capture][libcamera]")
{
    const RunResult r = runCapture({"--list"}, kQuiet);
    INFO(r.err);
    CHECK(r.exitCode == 0);
    CHECK_THAT(r.out, Catch::Contains("libcamera: no cameras"));
}

TEST_CASE("aam-capture --camera without cameras fails cleanly", "[capture][libcamera]")
{
    TempDir dir;
    const RunResult r = runCapture({"--camera", "0", "--count", "1", "--out", dir / "out"}, kQuiet);
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains("libcamera: no cameras found"));
    CHECK_FALSE(std::filesystem::exists(dir / "out"));
}
