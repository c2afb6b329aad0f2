#include "frame_clock.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>

namespace aam::player {

int64_t monotonicNanoseconds()
{
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

FrameClock::FrameClock(double fps)
    : fps_(fps > 0 && std::isfinite(fps) ? fps : 30.0), period_(int64_t(std::llround(1e9 / fps_)))
{
}

void FrameClock::start() { startAt(monotonicNanoseconds()); }
void FrameClock::startAt(int64_t ns) { start_ = ns; dropped_ = 0; }

int64_t FrameClock::deadline(int64_t frame) const
{
    // long double keeps nanosecond precision for days of frames.
    return start_ + int64_t(std::llroundl((long double)frame * 1e9L / (long double)fps_));
}

int FrameClock::waitFor(int64_t frame) const
{
    int64_t due = deadline(frame);
    timespec ts{time_t(due / 1000000000), long(due % 1000000000)};
    int r = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    return r == 0 ? 0 : -r;
}

int64_t FrameClock::nextFrame(int64_t frame, int64_t now)
{
    // The slot `now` falls in: the largest m with deadline(m) <= now.
    int64_t m = int64_t(std::floor((long double)(now - start_) * (long double)fps_ / 1e9L));
    while (m + 1 >= 0 && deadline(m + 1) <= now)
        ++m;
    while (m > frame && deadline(m) > now)
        --m;
    int64_t next = frame + 1;
    if (m > next) {
        dropped_ += uint64_t(m - next);
        next = m;
    }
    return next;
}

void FrameStats::addFrame(int64_t work)
{
    if (count_ < kCapacity)
        samples_[count_++] = work;
    ++windowFrames_;
    ++totalFrames_;
}

FrameStats::Summary FrameStats::summary(int64_t now) const
{
    Summary s;
    s.frames = windowFrames_;
    s.dropped = windowDropped_;
    double seconds = windowStart_ >= 0 ? double(now - windowStart_) / 1e9 : 0.0;
    s.fps = seconds > 0 ? double(windowFrames_) / seconds : 0.0;
    if (count_ > 0) {
        // A copy on the stack: nth_element reorders and does not allocate.
        int64_t sorted[kCapacity];
        std::copy_n(samples_, count_, sorted);
        auto at = [&](double q) {
            int k = std::min(count_ - 1, int(std::ceil(q * count_)) - 1);
            k = std::max(k, 0);
            std::nth_element(sorted, sorted + k, sorted + count_);
            return double(sorted[k]) / 1e6;
        };
        s.p50Ms = at(0.50);
        s.p99Ms = at(0.99);
    }
    return s;
}

bool FrameStats::report(int64_t now, bool force, char* line, int lineSize)
{
    if (windowStart_ < 0) {
        windowStart_ = now;
        if (!force)
            return false;
    }
    if (!force && now - windowStart_ < 1000000000)
        return false;
    Summary s = summary(now);
    std::snprintf(line, size_t(lineSize),
                  "aam-play: %.1f fps, frame time p50 %.2f ms p99 %.2f ms, %llu dropped (%llu in all)",
                  s.fps, s.p50Ms, s.p99Ms, (unsigned long long)s.dropped, (unsigned long long)totalDropped_);
    windowStart_ = now;
    windowFrames_ = 0;
    windowDropped_ = 0;
    count_ = 0;
    return true;
}

}  // namespace aam::player
