// A drift-free fixed-rate clock: frame n is due at start + n / fps, computed from the start
// (never by adding periods, which accumulates rounding), and waited for with
// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME). A frame that comes too late to fill its slot
// is dropped: the clock skips to the slot the present time falls in.
#pragma once

#include <cstdint>
#include <ctime>

namespace aam::player {

int64_t monotonicNanoseconds();

class FrameClock {
public:
    explicit FrameClock(double fps);
    void start();                 // frame 0 is due now
    void startAt(int64_t nanoseconds);
    int64_t deadline(int64_t frame) const;  // monotonic ns
    // Sleeps until frame's deadline (returns at once when it has passed). Returns 0, or -EINTR
    // when a signal interrupted the sleep (the caller checks its stop flag and calls again).
    int waitFor(int64_t frame) const;
    // After finishing `frame` at time now: the next frame to show. Slots that have passed
    // entirely are counted as dropped.
    int64_t nextFrame(int64_t frame, int64_t now);
    uint64_t dropped() const { return dropped_; }
    double fps() const { return fps_; }
    int64_t periodNanoseconds() const { return period_; }

private:
    double fps_;
    int64_t period_;  // rounded, for reporting only
    int64_t start_ = 0;
    uint64_t dropped_ = 0;
};

// Per-second report of achieved rate, frame time (work per frame: input, render, present)
// median and 99th percentile, and dropped frames. Fixed memory.
class FrameStats {
public:
    void addFrame(int64_t workNanoseconds);
    void addDropped(uint64_t n) { windowDropped_ += n; totalDropped_ += n; }
    // Writes one line and starts a new window when a second has passed since the last report
    // (or force). Returns true when it reported.
    bool report(int64_t now, bool force, char* line, int lineSize);
    uint64_t totalFrames() const { return totalFrames_; }
    // No frame and no dropped slot since the last report (a final report would say "0.0 fps").
    bool windowEmpty() const { return windowFrames_ == 0 && windowDropped_ == 0; }

    struct Summary {
        double fps = 0, p50Ms = 0, p99Ms = 0;
        uint64_t frames = 0, dropped = 0;
    };
    // Figures of the current window (now: end of the window).
    Summary summary(int64_t now) const;

private:
    static constexpr int kCapacity = 1024;
    int64_t samples_[kCapacity] = {};
    int count_ = 0;       // samples kept (at most kCapacity)
    uint64_t windowFrames_ = 0;
    uint64_t windowDropped_ = 0;
    uint64_t totalFrames_ = 0;
    uint64_t totalDropped_ = 0;
    int64_t windowStart_ = -1;
};

}  // namespace aam::player
