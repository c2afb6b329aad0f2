// Sources that replay files: the project's recordings, and raw dumps as written by
// `v4l2-ctl --stream-to` (no header: the format comes from the command line).
#pragma once

#include "frame_source.h"

#include <memory>

namespace aam::capture {

// Recorded timing: wait between frames as the recording's timestamps did. Fast: no waiting.
enum class ReplayPace { Fast, Recorded };

Status openRecording(const std::string& path, ReplayPace pace, std::unique_ptr<FrameSource>& source);

// `format` gives fourcc, width and height (bytesPerLine 0 means tightly packed lines);
// uncompressed frames are cut at the frame size, MJPEG by walking each JPEG's markers to its
// end-of-image (so an EXIF thumbnail's own end marker does not cut it short).
// Timestamps are made up from `fps`.
Status openRawDump(const std::string& path, FrameFormat format, double fps, std::unique_ptr<FrameSource>& source);

}  // namespace aam::capture
