// The capture loop behind aam-capture: frames from a source into a recording and/or an output
// folder of images. A source that fails mid-stream (a camera that vanishes, a corrupt
// recording) ends the loop with its error after everything already received is kept: the
// images and manifest are complete, and the recording is finished and renamed into place.
#pragma once

#include "convert.h"
#include "frame_source.h"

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
    unsigned received = 0, saved = 0, recorded = 0, repeated = 0;
};

Status runSession(FrameSource& source, const SessionOptions& options, SessionResult& result);

}  // namespace aam::capture
