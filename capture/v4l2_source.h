// Frames from a V4L2 capture device through the kernel API directly: capabilities, format and
// frame-rate negotiation, mmap streaming. Single-planar capture devices (webcams, vivid, the
// Pi's unicam through its V4L2 node); multi-planar-only devices are refused by name.
#pragma once

#include "frame_source.h"

#include <memory>
#include <string>
#include <vector>

namespace aam::capture {

struct V4l2Request {
    std::string device = "/dev/video0";
    std::uint32_t fourcc = 0;  // 0: the driver's current format if supported, else the first supported
    std::uint32_t width = 0, height = 0;  // 0: keep the driver's current size
    double fps = 0;                       // 0: keep the driver's rate
    unsigned buffers = 4;
    int timeoutMs = 5000;  // no frame within this long is an error
};

// Opens and configures the device; warnings (an adjusted format or rate) go to the log.
Status openV4l2(const V4l2Request& request, std::unique_ptr<FrameSource>& source);

// What `aam-capture --list` prints for one device.
struct V4l2SizeInfo {
    std::uint32_t width = 0, height = 0;       // discrete size, or the largest of a range
    std::uint32_t minWidth = 0, minHeight = 0;  // equal to width/height when discrete
    std::vector<double> fps;                    // discrete intervals as frames per second
};
struct V4l2FormatInfo {
    std::uint32_t fourcc = 0;
    std::string description;
    bool supported = false;  // by this program's converters
    std::vector<V4l2SizeInfo> sizes;
};
struct V4l2DeviceInfo {
    std::string path, card, driver, busInfo;
    bool canCapture = false;
    std::vector<V4l2FormatInfo> formats;
};

Status queryV4l2Device(const std::string& path, V4l2DeviceInfo& info);
// Tries /dev/video0 ... /dev/video63 (opening, not listing /dev, so a device that exists only
// behind an LD_PRELOAD shim is found too).
std::vector<V4l2DeviceInfo> listV4l2Devices();

}  // namespace aam::capture
