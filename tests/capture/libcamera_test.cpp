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

TEST_CASE("aam-capture --list keeps libcamera's own log quiet unless -v", "[capture][libcamera]")
{
    // No LIBCAMERA_LOG_LEVELS given: libcamera would print its WARN ("No IPA found") and INFO
    // (its version) lines on every start.
    unsetenv("LIBCAMERA_LOG_LEVELS");
    RunResult r = runCapture({"--list"});
    INFO(r.err);
    CHECK(r.exitCode == 0);
    CHECK(r.err.find(" WARN ") == std::string::npos);
    CHECK(r.err.find(" INFO ") == std::string::npos);
    // -v lets libcamera speak (its version line is INFO).
    r = runCapture({"--list", "-v"});
    CHECK(r.exitCode == 0);
    CHECK_THAT(r.err, Catch::Contains("libcamera v"));
    // A user's own setting wins.
    r = runCapture({"--list"}, {{"LIBCAMERA_LOG_LEVELS", "*:INFO"}});
    CHECK(r.exitCode == 0);
    CHECK_THAT(r.err, Catch::Contains("libcamera v"));
}

TEST_CASE("aam-capture --camera without cameras fails cleanly", "[capture][libcamera]")
{
    TempDir dir;
    const RunResult r = runCapture({"--camera", "0", "--count", "1", "--out", dir / "out"}, kQuiet);
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains("libcamera: no cameras found"));
    CHECK_FALSE(std::filesystem::exists(dir / "out"));
}
