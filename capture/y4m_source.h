// Y4M (YUV4MPEG2) streams, from a file or a pipe, as ffmpeg writes them:
//   ffmpeg -i talk.mp4 -f yuv4mpegpipe -pix_fmt yuv420p - | aam-track face.aam --input -
// A stream header line ("YUV4MPEG2 W640 H480 F25:1 Ip A1:1 C420jpeg"), then per frame a "FRAME"
// line and the Y, U and V planes. 8-bit 4:2:0 (C420, C420jpeg, C420paldv, C420mpeg2: the chroma
// siting is not used), 4:4:4 (C444) and mono (Cmono) are read as YU12, YM24 and GREY frames;
// anything else (4:2:2, 4:1:1, alpha, more than 8 bits) is refused naming the colour space and
// the ffmpeg option that makes a readable stream.
#pragma once

#include "frame_source.h"

#include <memory>

namespace aam::capture {

struct Y4mInfo {
    double fps = 0;           // 0 when the header has no F (a zero rate, F0:0, is refused)
    std::string colourSpace;  // as written: "420jpeg", "444", "mono"
};

// `path` "-" reads standard input. The header is read and checked here; frames by next().
Status openY4m(const std::string& path, std::unique_ptr<FrameSource>& source, Y4mInfo* info = nullptr);

// The same from a file descriptor that the source takes over (closes), named `name` in messages.
Status openY4mFd(int fd, const std::string& name, std::unique_ptr<FrameSource>& source, Y4mInfo* info = nullptr);

}  // namespace aam::capture
