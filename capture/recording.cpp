#include "recording.h"

#include "log.h"


#include <zlib.h>

#include <cerrno>
#include <cstring>
#include <sys/stat.h>

namespace aam::capture {

namespace {

// The format is little-endian on disk whatever the host.
void putU16(std::uint8_t* p, std::uint16_t v)
{
    p[0] = std::uint8_t(v);
    p[1] = std::uint8_t(v >> 8);
}
void putU32(std::uint8_t* p, std::uint32_t v)
{
    for (int i = 0; i < 4; ++i)
        p[i] = std::uint8_t(v >> (8 * i));
}
void putU64(std::uint8_t* p, std::uint64_t v)
{
    for (int i = 0; i < 8; ++i)
        p[i] = std::uint8_t(v >> (8 * i));
}
std::uint16_t getU16(const std::uint8_t* p) { return std::uint16_t(p[0] | p[1] << 8); }
std::uint32_t getU32(const std::uint8_t* p)
{
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}
std::uint64_t getU64(const std::uint8_t* p) { return getU32(p) | std::uint64_t(getU32(p + 4)) << 32; }

std::uint32_t crcOf(const std::vector<std::uint8_t>& bytes)
{
    uLong crc = crc32(0L, Z_NULL, 0);
    // zlib takes lengths as uInt: feed large payloads in pieces.
    std::size_t done = 0;
    while (done < bytes.size()) {
        const std::size_t piece = std::min<std::size_t>(bytes.size() - done, 1u << 30);
        crc = crc32(crc, bytes.data() + done, uInt(piece));
        done += piece;
    }
    return std::uint32_t(crc);
}

}  // namespace

Status checkPayload(const FrameFormat& format, const Frame& frame, const std::string& where)
{
    const std::size_t size = frame.payload.size();
    if (isCompressed(format.fourcc)) {
        if (size < 4 || size > maxFrameBytes(format))
            return Status::error(where + ": JPEG payload of " + std::to_string(size) + " bytes is implausible for " +
                                 describe(format));
        if (frame.payload[0] != 0xff || frame.payload[1] != 0xd8)
            return Status::error(where + ": payload does not start with a JPEG start-of-image marker");
        return Status::ok();
    }
    if (size != uncompressedFrameBytes(format))
        return Status::error(where + ": payload of " + std::to_string(size) + " bytes does not match " +
                             describe(format) + " (" + std::to_string(uncompressedFrameBytes(format)) + " bytes)");
    return Status::ok();
}

// ---- reading

RecordingReader::~RecordingReader()
{
    if (file_)
        std::fclose(file_);
}

Status RecordingReader::open(const std::string& path)
{
    path_ = path;
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (!file)
        return failure_ = Status::error(withErrno(path + ": cannot open recording", errno), errno);
    struct stat st {};
    if (fstat(fileno(file), &st) == 0 && S_ISDIR(st.st_mode)) {
        std::fclose(file);
        return failure_ = Status::error(path + ": is a folder, not a recording (--replay takes an .aamrec file)", EISDIR);
    }
    return open(file, path);
}

Status RecordingReader::open(std::FILE* file, const std::string& path)
{
    if (file_)
        std::fclose(file_);
    path_ = path;
    file_ = file;
    offset_ = 0;
    framesRead_ = 0;
    failure_ = Status::ok();
    std::uint8_t header[recording::kHeaderBytes];
    const std::size_t got = std::fread(header, 1, sizeof header, file_);
    if (got >= 8 && std::memcmp(header, recording::kMagic, 8) != 0)
        return failure_ = Status::error(path + ": not an aam-capture recording (bad magic at offset 0)");
    if (got < sizeof header)
        return failure_ = Status::error(path + ": truncated header (" + std::to_string(got) + " of " +
                                        std::to_string(sizeof header) + " bytes at offset 0)");
    const std::uint16_t version = getU16(header + 8);
    const std::uint16_t headerBytes = getU16(header + 10);
    if (version != recording::kVersion)
        return failure_ = Status::error(path + ": recording version " + std::to_string(version) +
                                        " is not supported (this build reads version " +
                                        std::to_string(recording::kVersion) + ")");
    if (headerBytes != recording::kHeaderBytes)
        return failure_ = Status::error(path + ": header size " + std::to_string(headerBytes) + " is invalid (expected " +
                                        std::to_string(recording::kHeaderBytes) + ")");
    format_.fourcc = getU32(header + 12);
    format_.width = getU32(header + 16);
    format_.height = getU32(header + 20);
    format_.bytesPerLine = getU32(header + 24);
    if (getU32(header + 28) != 0)
        return failure_ = Status::error(path + ": header flags " + std::to_string(getU32(header + 28)) +
                                        " are unknown to this build (expected 0)");
    if (Status valid = validate(format_, path + ": header"); !valid.isOk())
        return failure_ = valid;
    offset_ = recording::kHeaderBytes;
    return Status::ok();
}

Status RecordingReader::frameError(std::uint64_t offset, const std::string& what)
{
    failure_ = Status::error(path_ + ": frame " + std::to_string(framesRead_) + " at offset " + std::to_string(offset) +
                             ": " + what + " (the " + std::to_string(framesRead_) + " frames before it are intact)");
    return failure_;
}

// A frame cut by the end of the file: the end of an interrupted recording, or an error.
Status RecordingReader::cutFrame(std::uint64_t offset, const std::string& what)
{
    if (!acceptCutLastFrame_ || !std::feof(file_))
        return frameError(offset, what);
    log::warning(path_ + ": ends inside frame " + std::to_string(framesRead_) + " at offset " + std::to_string(offset) +
                 " (" + what + "), as a recording that was stopped without finishing does; the " +
                 std::to_string(framesRead_) + " complete frames before it are used");
    return failure_ = Status::endOfStream();
}

Status RecordingReader::next(Frame& frame)
{
    if (!failure_.isOk())
        return failure_;
    if (!file_)
        return failure_ = Status::error("recording reader used before open()");
    const std::uint64_t start = offset_;
    std::uint8_t header[recording::kFrameHeaderBytes];
    const std::size_t got = std::fread(header, 1, sizeof header, file_);
    if (got == 0 && std::feof(file_))
        return Status::endOfStream();
    if (std::ferror(file_))
        return frameError(start, withErrno("read failed", errno));
    if (got < sizeof header)
        return cutFrame(start, "truncated frame header (" + std::to_string(got) + " of " +
                                   std::to_string(sizeof header) + " bytes)");
    if (getU32(header) != recording::kFrameMarker)
        return frameError(start, "bad frame marker " + fourccName(getU32(header)) + " (corrupt recording)");
    const std::uint32_t size = getU32(header + 16);
    if (size == 0 || size > maxFrameBytes(format_))
        return frameError(start, "payload size " + std::to_string(size) + " is impossible for " + describe(format_));
    frame.sequence = getU32(header + 4);
    frame.timestampNs = getU64(header + 8);
    frame.payload.resize(size);
    const std::size_t payloadGot = std::fread(frame.payload.data(), 1, size, file_);
    if (payloadGot < size)
        return cutFrame(start, "truncated payload (" + std::to_string(payloadGot) + " of " + std::to_string(size) +
                                   " bytes)");
    if (crcOf(frame.payload) != getU32(header + 20))
        return frameError(start, "CRC-32 mismatch (corrupt payload)");
    if (Status ok = checkPayload(format_, frame, "payload"); !ok.isOk())
        return frameError(start, ok.message());
    offset_ = start + sizeof header + size;
    ++framesRead_;
    return Status::ok();
}

// ---- writing

RecordingWriter::~RecordingWriter()
{
    discard();
}

void RecordingWriter::discard()
{
    file_.abandon();
}

Status RecordingWriter::writeBytes(const void* data, std::size_t size)
{
    if (!file_.write(data, size)) {
        const Status s = Status::error(std::string(file_.error()) + " (recording not written)", file_.errorNumber());
        discard();
        return s;
    }
    return Status::ok();
}

// A frame record that could not be written whole: the format can be cut at a record boundary,
// so the file is cut back to the frames before it and stays open for finish() to keep them.
Status RecordingWriter::keepCompleteFrames(std::uint64_t completeBytes)
{
    failed_ = true;
    const std::string what = file_.error();
    const int err = file_.errorNumber();
    const std::string frames = std::to_string(framesWritten_) + " complete frame" + (framesWritten_ == 1 ? "" : "s");
    if (file_.truncate(completeBytes))
        return Status::error(what + " (the recording keeps the " + frames + " before it)", err);
    // A FIFO or device: what went out stays out; its reader sees a cut last frame.
    return Status::error(what + " (" + frames + " went out before it, then part of one)", err);
}

Status RecordingWriter::create(const std::string& path, const FrameFormat& format)
{
    if (Status valid = validate(format, path); !valid.isOk())
        return valid;
    path_ = path;
    format_ = format;
    framesWritten_ = 0;
    failed_ = finished_ = false;
    if (!file_.open(path.c_str()))
        return Status::error(path + ": cannot create recording (" + file_.reason() + ")", file_.errorNumber());
    std::uint8_t header[recording::kHeaderBytes] = {};
    std::memcpy(header, recording::kMagic, 8);
    putU16(header + 8, recording::kVersion);
    putU16(header + 10, recording::kHeaderBytes);
    putU32(header + 12, format.fourcc);
    putU32(header + 16, format.width);
    putU32(header + 20, format.height);
    putU32(header + 24, format.bytesPerLine);
    putU32(header + 28, 0);
    return writeBytes(header, sizeof header);
}

Status RecordingWriter::append(const Frame& frame)
{
    if (!file_.isOpen())
        return Status::error(path_ + ": recording is not open for writing");
    if (failed_)
        return Status::error(path_ + ": recording stopped at a failed write");
    if (Status ok = checkPayload(format_, frame, path_ + ": frame " + std::to_string(framesWritten_)); !ok.isOk())
        return ok;
    std::uint8_t header[recording::kFrameHeaderBytes];
    putU32(header, recording::kFrameMarker);
    putU32(header + 4, frame.sequence);
    putU64(header + 8, frame.timestampNs);
    putU32(header + 16, std::uint32_t(frame.payload.size()));
    putU32(header + 20, crcOf(frame.payload));
    const std::uint64_t complete = file_.bytesWritten();
    if (!file_.write(header, sizeof header) || !file_.write(frame.payload.data(), frame.payload.size()))
        return keepCompleteFrames(complete);
    ++framesWritten_;
    return Status::ok();
}

Status RecordingWriter::finish()
{
    if (!file_.isOpen())
        return Status::error(path_ + ": recording is not open for writing");
    if (!file_.commit()) {
        framesWritten_ = 0;  // nothing of it is in place
        return Status::error(std::string(file_.error()) + " (recording not written)", file_.errorNumber());
    }
    finished_ = true;
    return Status::ok();
}

}  // namespace aam::capture
