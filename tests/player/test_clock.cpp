// The fixed-rate clock's deadlines, dropped-frame accounting and the frame statistics.
#include "frame_clock.h"

#include <catch2/catch.hpp>

#include <cstring>
#include <string>

using namespace aam::player;

TEST_CASE("clock: deadlines come from the start time, so they never drift")
{
    FrameClock clock(30.0);
    clock.startAt(1000);
    CHECK(clock.deadline(0) == 1000);
    CHECK(clock.deadline(1) == 1000 + 33333333);
    CHECK(clock.deadline(3) == 1000 + 100000000);  // exactly 0.1 s: no accumulated rounding
    CHECK(clock.deadline(30 * 3600) == 1000 + 3600LL * 1000000000);  // an hour later, to the nanosecond
}

TEST_CASE("clock: a late frame skips only the slots that passed entirely")
{
    FrameClock clock(100.0);  // 10 ms slots
    clock.startAt(0);
    CHECK(clock.nextFrame(0, 5000000) == 1);   // on time
    CHECK(clock.nextFrame(1, 15000000) == 2);  // inside slot 1: next is 2, nothing dropped
    CHECK(clock.dropped() == 0);
    CHECK(clock.nextFrame(2, 25000000) == 3);  // finished in slot 2 (its own)
    CHECK(clock.nextFrame(3, 41000000) == 4);  // finished in slot 4: render 4 now, late
    CHECK(clock.dropped() == 0);
    CHECK(clock.nextFrame(4, 75000000) == 7);  // slots 5 and 6 passed entirely
    CHECK(clock.dropped() == 2);
    CHECK(clock.nextFrame(7, 70000000) == 8);  // exactly at slot 7's deadline
}

TEST_CASE("clock: waitFor does not return before the deadline")
{
    FrameClock clock(200.0);
    clock.start();
    for (int frame = 1; frame <= 5; ++frame) {
        REQUIRE(clock.waitFor(frame) == 0);
        CHECK(monotonicNanoseconds() >= clock.deadline(frame));
    }
    // A deadline in the past returns at once (no sleep to catch up).
    REQUIRE(clock.waitFor(0) == 0);
}

TEST_CASE("stats: p50, p99, fps and dropped frames of a window")
{
    FrameStats stats;
    char line[200];
    CHECK_FALSE(stats.report(0, false, line, sizeof line));  // starts the window
    for (int i = 1; i <= 100; ++i)
        stats.addFrame(int64_t(i) * 1000000);  // 1..100 ms
    stats.addDropped(3);
    FrameStats::Summary s = stats.summary(2000000000);
    CHECK(s.frames == 100);
    CHECK(s.fps == Approx(50.0));
    CHECK(s.p50Ms == Approx(50.0));
    CHECK(s.p99Ms == Approx(99.0));
    CHECK(s.dropped == 3);
    CHECK_FALSE(stats.report(500000000, false, line, sizeof line));  // not a second yet
    REQUIRE(stats.report(2000000000, false, line, sizeof line));
    CHECK(std::string(line) == "aam-play: 50.0 fps, frame time p50 50.00 ms p99 99.00 ms, 3 dropped (3 in all)");
    CHECK(stats.summary(3000000000).frames == 0);  // a new window
    CHECK(stats.totalFrames() == 100);
}
