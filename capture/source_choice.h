// The frame source a program's options name: a Y4M video, a recording, a raw dump, a libcamera
// camera or a V4L2 device. aam-capture and aam-track open theirs here, so the same options mean
// the same source in both, and the build without libcamera says so in one place.
#pragma once

#include "capture_status.h"
#include "frame_source.h"
#include "replay_source.h"

#include <cstdint>
#include <memory>
#include <string>

namespace aam::capture {

struct SourceChoice {
    std::string y4m;        // a Y4M video, "-" for standard input
    std::string recording;  // an aam-capture recording (.aamrec)
    std::string raw_dump;   // headerless frames: needs fourcc, width and height
    std::string camera;     // a libcamera camera: an index ("0") or an id
    std::string device;     // a V4L2 device; /dev/video0 when nothing else is named
    std::uint32_t fourcc = 0;             // 0: the camera's or driver's choice
    std::uint32_t width = 0, height = 0;  // 0: the camera's or driver's size
    double fps = 0;                       // asked of a camera; a raw dump's rate (0: 30)
    bool still = false;                   // libcamera's StillCapture role
    unsigned buffers = 4;                 // V4L2 buffers
    int timeoutMs = 5000;                 // no frame from a camera within this long is an error
    ReplayPace pace = ReplayPace::Fast;   // a recording at its recorded pace or as fast as read
};

// How many sources are named (y4m, recording, raw dump, camera, device): a program that wants
// exactly one says so when this is not 1.
int sourcesNamed(const SourceChoice& choice);

// Opens the first named in that order (a recording before a camera, ...), or /dev/video0.
Status openChosenSource(const SourceChoice& choice, std::unique_ptr<FrameSource>& source);

}  // namespace aam::capture
