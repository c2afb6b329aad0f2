// A captured frame as the image a model reads (desktop only: JPEG frames need imgcodecs).
#pragma once

#include "capture_status.h"
#include "frame.h"
#include "frame_source.h"

#include <opencv2/core.hpp>

namespace aam::capture {

// The frame as RGB (channels 3) or grey (channels 1) in `out`, whatever the source's format: a
// camera's MJPEG frames are decoded, a grey source gives RGB with equal channels for a colour
// model. `out` may be reused frame to frame. An error names the source and the frame for a JPEG
// that does not decode, or is the conversion's for a malformed frame.
Status modelImage(const FrameSource& source, const Frame& frame, int channels, cv::Mat& out);

}  // namespace aam::capture
