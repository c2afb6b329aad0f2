// Where frames come from: a V4L2 device, a libcamera camera or a recording. A source is opened
// and configured by its own factory function, then streamed with start() and next().
#pragma once

#include "frame.h"
#include "pixel_format.h"
#include "status.h"

#include <atomic>
#include <string>

namespace aam::capture {

class FrameSource {
public:
    virtual ~FrameSource() = default;
    // The negotiated format of every frame next() returns.
    virtual const FrameFormat& format() const = 0;
    // "/dev/video0", "libcamera camera 0", "frames.aamrec": for messages.
    virtual const std::string& name() const = 0;
    virtual Status start() = 0;
    // Blocks until the next frame: ok, endOfStream (finite sources), interrupted (the stop
    // flag was raised), or an error.
    virtual Status next(Frame& frame) = 0;
    virtual void stop() = 0;
};

// Raised by a signal handler to make a blocking next() return Status::interrupted().
std::atomic<bool>& stopRequested();
// Makes SIGINT and SIGTERM raise stopRequested(), without SA_RESTART: a blocking poll or read
// returns EINTR and the source sees the flag.
void stopOnSignals();

}  // namespace aam::capture
