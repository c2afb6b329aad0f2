// Where frames come from: a V4L2 device, a libcamera camera or a recording. A source is opened
// and configured by its own factory function, then streamed with start() and next().
#pragma once

#include "frame.h"
#include "pixel_format.h"
#include "capture_status.h"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>

namespace aam::capture {

class FrameSource {
public:
    virtual ~FrameSource() = default;
    // The negotiated format of every frame next() returns.
    virtual const FrameFormat& format() const = 0;
    // "/dev/video0", "libcamera camera 0", "frames.aamrec": for messages.
    virtual const std::string& name() const = 0;
    // The source's nominal frame rate in frames a second, 0 when it does not know one: a V4L2
    // device's negotiated timeperframe, the rate asked of a libcamera camera, a recording's
    // (from its frames' timestamps), a Y4M stream's F header.
    virtual double frameRate() const { return 0; }
    virtual Status start() = 0;
    // Blocks until the next frame: ok, endOfStream (finite sources), interrupted (the stop
    // flag was raised), or an error.
    virtual Status next(Frame& frame) = 0;
    virtual void stop() = 0;
};

// The rate of frames with these timestamps (ns, in order): one over the median interval between
// neighbours, snapped to a common video rate (24, 25, 30000/1001, 30, 50, 60, ...) within 1%;
// 0 with fewer than two timestamps, intervals that do not increase, or a rate beyond 1..1000.
double rateFromTimestamps(const std::uint64_t* timestamps_ns, std::size_t count);

// Raised by a signal handler to make a blocking next() return Status::interrupted().
std::atomic<bool>& stopRequested();
// Makes SIGINT and SIGTERM raise stopRequested(), without SA_RESTART: a blocking poll or read
// returns EINTR and the source sees the flag.
void stopOnSignals();

}  // namespace aam::capture
