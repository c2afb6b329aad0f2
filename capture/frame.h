// One captured frame: the source's sequence number and timestamp and the raw payload in the
// stream's FrameFormat (a JPEG image for MJPEG).
#pragma once

#include <cstdint>
#include <vector>

namespace aam::capture {

struct Frame {
    std::uint32_t sequence = 0;
    std::uint64_t timestampNs = 0;  // the source's clock (CLOCK_MONOTONIC for V4L2)
    std::vector<std::uint8_t> payload;
};

}  // namespace aam::capture
