// The capture loop behind aam-capture: frames from a source into a recording and/or an output
// folder of images. A source that fails mid-stream (a camera that vanishes, a corrupt
// recording) ends the loop with its error after everything already received is kept: the
// images and manifest are complete, and the recording is finished and renamed into place.
#pragma once

#include "convert.h"
#include "frame_source.h"

#include <cstdint>
#include <string>

namespace aam::capture {

struct SessionOptions {
    unsigned count = 0;      // images to save (frames to record without an output folder); 0: until the source ends
    unsigned every = 1;      // save every K-th frame received
    std::string outDir;      // empty: no images
    std::string recordPath;  // empty: no recording
    ImageKind kind = ImageKind::Natural;
};

struct SessionResult {
    unsigned received = 0, saved = 0, repeated = 0;
    unsigned recorded = 0;          // complete frames in the recording that is in place
    std::uint64_t recordedBytes = 0;                      // frame payloads recorded (headers aside)
    std::uint64_t firstTimestampNs = 0, lastTimestampNs = 0;  // of the recorded frames (source clock)
    bool recordingWritten = false;  // the recording is in place under its name
    bool folderOpened = false;      // the output folder was usable (saved counts its images)
};

// Checks, before a camera is opened (it may take seconds to start; a typo in --out should not
// wait for it), that the output folder (or, when it is still to be made, its parent) and the
// recording's folder exist and are writable, and that --record names no folder. Creates nothing.
Status checkOutputs(const SessionOptions& options);

Status runSession(FrameSource& source, const SessionOptions& options, SessionResult& result);

// "12.3 MB/s" for `bytes` over the frames' timestamps, or "" when they span no time: a
// recording's data rate, said when it starts and ends (raw frames fill a disk fast: 640x480
// YUYV at 15 fps is 9 MB/s, 33 GB an hour).
std::string dataRate(std::uint64_t bytes, std::uint64_t firstNs, std::uint64_t lastNs, unsigned frames);

}  // namespace aam::capture
