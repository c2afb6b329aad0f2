// Frames from a libcamera camera (the Raspberry Pi's CSI cameras, UVC webcams through
// libcamera's uvcvideo pipeline). Built only when pkg-config finds libcamera.
#pragma once

#include "frame_source.h"

#include <memory>
#include <string>
#include <vector>

namespace aam::capture {

struct LibcameraRequest {
    std::string camera;  // an index ("0") or a libcamera id
    std::uint32_t fourcc = 0;  // 0: the viewfinder stream's default
    std::uint32_t width = 0, height = 0;
    double fps = 0;            // 0: the camera's default rate; else asked as FrameDurationLimits
    bool still = false;  // StillCapture role instead of Viewfinder
    int timeoutMs = 5000;
};

struct LibcameraInfo {
    std::string id, model;
};

// Lists cameras; an empty list with Status ok means libcamera works and sees no camera.
Status listLibcameraCameras(std::vector<LibcameraInfo>& cameras);
Status openLibcamera(const LibcameraRequest& request, std::unique_ptr<FrameSource>& source);

}  // namespace aam::capture
