#include "capture_session.h"

#include "frame_store.h"
#include "log.h"
#include "output_file.h"
#include "recording.h"

#include <climits>
#include <cstdio>
#include <optional>
#include <cerrno>
#include <sys/stat.h>
#include <unistd.h>

namespace aam::capture {

namespace {

bool reachedCount(const SessionOptions& options, const SessionResult& result)
{
    if (options.count == 0)
        return false;
    return (options.outDir.empty() ? result.recorded : result.saved) >= options.count;
}

// The folder a path is in ("." for a bare name).
std::string folderOf(std::string path)
{
    while (path.size() > 1 && path.back() == '/')  // "frames/" is the folder frames
        path.pop_back();
    const std::size_t slash = path.rfind('/');
    if (slash == std::string::npos)
        return ".";
    return slash == 0 ? "/" : path.substr(0, slash);
}

// `dir` exists, is a folder and may be written: nothing is created to find out. `problem`
// starts the message ("frames/: cannot create output folder").
Status checkWritableFolder(const std::string& dir, const std::string& problem)
{
    struct stat st {};
    if (::stat(dir.c_str(), &st) != 0)
        return Status::error(withErrno(problem + ": folder " + dir, errno), errno);
    if (!S_ISDIR(st.st_mode))
        return Status::error(problem + ": " + dir + " is not a folder", ENOTDIR);
    if (::access(dir.c_str(), W_OK | X_OK) != 0)
        return Status::error(withErrno(problem + ": folder " + dir + " is not writable", errno), errno);
    return Status::ok();
}

}  // namespace

Status checkOutputs(const SessionOptions& options)
{
    if (!options.outDir.empty()) {
        struct stat st {};
        const bool exists = ::stat(options.outDir.c_str(), &st) == 0;
        const std::string problem = options.outDir + (exists ? ": cannot write to output folder" : ": cannot create output folder");
        if (Status s = checkWritableFolder(exists ? options.outDir : folderOf(options.outDir), problem);
            !s.isOk())
            return s;
    }
    if (!options.recordPath.empty()) {
        // The kernel follows the links (also /dev/stdout's): a FIFO or device is written through.
        struct stat st {};
        const bool exists = ::stat(options.recordPath.c_str(), &st) == 0;
        if (exists && S_ISDIR(st.st_mode))
            return Status::error(options.recordPath + ": is a folder; --record takes a file name", EISDIR);
        if (exists && (S_ISFIFO(st.st_mode) || S_ISCHR(st.st_mode)))
            return Status::ok();
        char target[PATH_MAX];  // a file is replaced in the folder of the link's final target
        if (!aam::output::resolveSymlinks(options.recordPath.c_str(), target, sizeof target))
            return Status::error(withErrno(options.recordPath + ": cannot follow the link", errno), errno);
        if (Status s = checkWritableFolder(folderOf(target), options.recordPath + ": cannot create recording");
            !s.isOk())
            return s;
    }
    return Status::ok();
}

std::string dataRate(std::uint64_t bytes, std::uint64_t firstNs, std::uint64_t lastNs, unsigned frames)
{
    // n frames span n - 1 frame intervals: the rate is the bytes of those intervals over them.
    if (frames < 2 || lastNs <= firstNs)
        return "";
    const double seconds = double(lastNs - firstNs) * 1e-9;
    const double perSecond = double(bytes) * double(frames - 1) / double(frames) / seconds;
    char text[96];
    std::snprintf(text, sizeof text, "%.1f MB/s, %.1f GB an hour", perSecond / 1e6, perSecond * 3600 / 1e9);
    return text;
}

namespace {

// Counts a recorded frame; at the second one (the first interval) says how fast the recording
// grows, so that a user sees the cost before the disk fills.
void noteRecorded(const Frame& frame, const std::string& path, SessionResult& result)
{
    if (result.recorded == 0)
        result.firstTimestampNs = frame.timestampNs;
    result.lastTimestampNs = frame.timestampNs;
    result.recordedBytes += frame.payload.size();
    ++result.recorded;
    if (result.recorded == 2) {
        const std::string rate =
            dataRate(result.recordedBytes, result.firstTimestampNs, result.lastTimestampNs, result.recorded);
        char size[64];
        std::snprintf(size, sizeof size, "%.2f MB a frame", double(frame.payload.size()) / 1e6);
        log::summary("recording " + path + ": " + size + (rate.empty() ? "" : ", " + rate + " at the source's rate"));
    }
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
    if (!options.outDir.empty()) {
        if (Status s = store.open(options.outDir); !s.isOk())
            return s;
        result.folderOpened = true;
    }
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
            noteRecorded(frame, options.recordPath, result);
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
    // Finish the recording even after a failure (of the source, the folder or the recording
    // itself): the frames before it are complete and the file has been cut back to them.
    if (recording.isOpen()) {  // closed already only when even its header could not be written
        if (Status f = recording.finish(); !f.isOk() && outcome.isOk())
            outcome = f;
        else if (!f.isOk())
            log::warning(f.message());
    }
    result.recordingWritten = recording.finished();
    result.recorded = result.recordingWritten ? recording.framesWritten() : 0;
    return outcome;
}

}  // namespace aam::capture
