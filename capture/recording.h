// The recording format for raw camera frames (docs/capture.md has the byte layout):
// a 32-byte header with magic, version, fourcc, width, height and bytes per line, then for each
// frame a 24-byte record header (marker, sequence, timestamp, payload size, CRC-32) and the
// payload. Variable-size payloads (MJPEG) fit; every frame is checked on reading, so a
// truncated or corrupt file fails at the first bad frame, named with its index and offset,
// after all the good frames before it.
#pragma once

#include "frame.h"
#include "output_file.h"
#include "pixel_format.h"
#include "capture_status.h"

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

namespace aam::capture {

namespace recording {
constexpr char kMagic[8] = {'\x89', 'A', 'A', 'M', 'R', 'E', 'C', '\n'};
constexpr std::uint16_t kVersion = 1;
constexpr std::uint16_t kHeaderBytes = 32;
constexpr std::uint32_t kFrameMarker = makeFourcc('F', 'R', 'A', 'M');
constexpr std::uint32_t kFrameHeaderBytes = 24;
}  // namespace recording

// Reads a recording frame by frame. A reader whose open() failed, or that met a bad frame,
// returns that error from every later next().
class RecordingReader {
public:
    RecordingReader() = default;
    ~RecordingReader();
    RecordingReader(const RecordingReader&) = delete;
    RecordingReader& operator=(const RecordingReader&) = delete;

    Status open(const std::string& path);
    // Reads from an open stream (taken over and closed by the reader); `name` is for messages.
    Status open(std::FILE* file, const std::string& name);
    // Reads the next frame: ok, endOfStream at a clean end of file, or an error naming the
    // frame index and its byte offset.
    Status next(Frame& frame);

    // For the leftover of a recording that was killed (SIGKILL, power loss) before finish():
    // a last frame cut by the end of the file ends the stream, with a warning, instead of
    // being an error.
    void acceptCutLastFrame(bool accept) { acceptCutLastFrame_ = accept; }

    const FrameFormat& format() const { return format_; }
    const std::string& path() const { return path_; }
    // Frames read successfully so far.
    std::uint32_t framesRead() const { return framesRead_; }

private:
    Status frameError(std::uint64_t offset, const std::string& what);
    Status cutFrame(std::uint64_t offset, const std::string& what);

    std::string path_;
    std::FILE* file_ = nullptr;
    FrameFormat format_;
    std::uint64_t offset_ = 0;
    std::uint32_t framesRead_ = 0;
    bool acceptCutLastFrame_ = false;
    Status failure_;
};

// Writes a recording to `path` through a temporary file beside it (aam::output::OutputFile; a
// FIFO is written through): finish() syncs and renames it into place; a writer destroyed
// without finish() removes the temporary.
class RecordingWriter {
public:
    RecordingWriter() = default;
    ~RecordingWriter();
    RecordingWriter(const RecordingWriter&) = delete;
    RecordingWriter& operator=(const RecordingWriter&) = delete;

    Status create(const std::string& path, const FrameFormat& format);
    // A failed write cuts the file back to the complete frames before it (a FIFO cannot be cut)
    // and refuses later frames; finish() then keeps those frames.
    Status append(const Frame& frame);
    Status finish();
    // Complete frames in the file (after finish(): in place under its name).
    std::uint32_t framesWritten() const { return framesWritten_; }
    bool isOpen() const { return file_.isOpen(); }
    bool finished() const { return finished_; }

private:
    Status writeBytes(const void* data, std::size_t size);
    Status keepCompleteFrames(std::uint64_t completeBytes);
    void discard();

    std::string path_;
    aam::output::OutputFile file_;  // a temporary beside path_, renamed by finish()
    FrameFormat format_;
    std::uint32_t framesWritten_ = 0;
    bool failed_ = false, finished_ = false;
};

// Checks a payload against its format before it is recorded or converted: the exact size for
// uncompressed formats, a JPEG start-of-image marker and a size bound for MJPEG.
Status checkPayload(const FrameFormat& format, const Frame& frame, const std::string& where);

}  // namespace aam::capture
