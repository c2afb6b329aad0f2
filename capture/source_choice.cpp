#include "source_choice.h"

#include "v4l2_source.h"
#include "y4m_source.h"
#ifdef AAM_HAVE_LIBCAMERA
#include "libcamera_source.h"
#endif

namespace aam::capture {

int sourcesNamed(const SourceChoice& c)
{
    return int(!c.y4m.empty()) + int(!c.recording.empty()) + int(!c.raw_dump.empty()) + int(!c.camera.empty()) +
           int(!c.device.empty());
}

namespace {

Status openCamera(const SourceChoice& c, std::unique_ptr<FrameSource>& source)
{
#ifdef AAM_HAVE_LIBCAMERA
    LibcameraRequest request;
    request.camera = c.camera;
    request.fourcc = c.fourcc;
    request.width = c.width;
    request.height = c.height;
    request.still = c.still;
    request.timeoutMs = c.timeoutMs;
    request.fps = c.fps;
    return openLibcamera(request, source);
#else
    (void)c;
    (void)source;
    return Status::error("--camera needs libcamera, which this build does not have (use --device)");
#endif
}

}  // namespace

Status openChosenSource(const SourceChoice& c, std::unique_ptr<FrameSource>& source)
{
    if (!c.y4m.empty())
        return openY4m(c.y4m, source);
    if (!c.recording.empty())
        return openRecording(c.recording, c.pace, source);
    if (!c.raw_dump.empty()) {
        if (c.fourcc == 0 || c.width == 0 || c.height == 0)
            return Status::error(c.raw_dump + ": a raw dump has no header: give --format, --width and --height");
        FrameFormat format;
        format.fourcc = c.fourcc;
        format.width = c.width;
        format.height = c.height;
        return openRawDump(c.raw_dump, format, c.fps > 0 ? c.fps : 30.0, source);
    }
    if (!c.camera.empty())
        return openCamera(c, source);
    V4l2Request request;
    request.device = c.device.empty() ? "/dev/video0" : c.device;
    request.fourcc = c.fourcc;
    request.width = c.width;
    request.height = c.height;
    request.fps = c.fps;
    request.buffers = c.buffers;
    request.timeoutMs = c.timeoutMs;
    return openV4l2(request, source);
}

}  // namespace aam::capture
