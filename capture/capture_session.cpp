#include "capture_session.h"

#include "frame_store.h"
#include "log.h"
#include "recording.h"

#include <optional>

namespace aam::capture {

namespace {

bool reachedCount(const SessionOptions& options, const SessionResult& result)
{
    if (options.count == 0)
        return false;
    return (options.outDir.empty() ? result.recorded : result.saved) >= options.count;
}

}  // namespace

Status runSession(FrameSource& source, const SessionOptions& options, SessionResult& result)
{
    result = {};
    if (options.outDir.empty() && options.recordPath.empty())
        return Status::error("nothing to do: give --out DIR and/or --record FILE");
    if (options.every == 0)
        return Status::error("--every must be at least 1");
    if (options.kind == ImageKind::Grey && isCompressed(source.format().fourcc) && !options.outDir.empty())
        return Status::error(source.name() + ": " + fourccName(source.format().fourcc) +
                             " frames are saved as the camera's JPEG; --grey needs YUYV, NV12 or GREY");
    FrameStore store;
    if (!options.outDir.empty())
        if (Status s = store.open(options.outDir); !s.isOk())
            return s;
    RecordingWriter recording;
    if (!options.recordPath.empty())
        if (Status s = recording.create(options.recordPath, source.format()); !s.isOk())
            return s;
    if (Status s = source.start(); !s.isOk())
        return s;

    Status outcome;
    Frame frame;
    std::optional<std::uint32_t> lastSequence;
    while (!reachedCount(options, result)) {
        Status s = source.next(frame);
        if (s.isEnd()) {
            log::info(source.name() + ": end after " + std::to_string(result.received) + " frames");
            break;
        }
        if (s.isInterrupted()) {
            log::warning("stopped by a signal after " + std::to_string(result.received) + " frames");
            break;
        }
        if (!s.isOk()) {
            outcome = s;
            break;
        }
        // Drivers may hand out a sequence number twice at stream start (vivid does): keep one.
        if (lastSequence && frame.sequence <= *lastSequence) {
            log::info(source.name() + ": skipped frame with repeated sequence " + std::to_string(frame.sequence));
            ++result.repeated;
            continue;
        }
        lastSequence = frame.sequence;
        const bool wanted = result.received % options.every == 0;
        ++result.received;
        if (!options.recordPath.empty()) {
            if (Status w = recording.append(frame); !w.isOk()) {
                outcome = w;
                break;
            }
            ++result.recorded;
        }
        if (!options.outDir.empty() && wanted) {
            if (Status w = store.save(source.format(), frame, options.kind); !w.isOk()) {
                outcome = w;
                break;
            }
            ++result.saved;
        }
    }
    source.stop();
    // Finish the recording even after a failure: the frames before it are good.
    if (recording.isOpen()) {  // closed already when a write to it failed
        if (Status f = recording.finish(); !f.isOk() && outcome.isOk())
            outcome = f;
        else if (!f.isOk())
            log::warning(f.message());
    }
    return outcome;
}

}  // namespace aam::capture
