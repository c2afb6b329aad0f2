#include "y4m_source.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>
#include <vector>

namespace aam::capture {

namespace {

// The stream header of ffmpeg's writer is about 60 bytes; a frame header is "FRAME\n" unless a
// writer adds parameters. Longer lines mean the input is not Y4M.
constexpr std::size_t kMaxHeaderLine = 4096;
constexpr std::size_t kMaxFrameLine = 1024;

// Reads a file descriptor through a buffer: lines for the headers, exact byte counts for planes.
class FdReader {
public:
    FdReader(int fd, std::string name) : fd_(fd), name_(std::move(name)), buffer_(1 << 16) {}
    ~FdReader()
    {
        if (fd_ > 2)
            ::close(fd_);
    }
    const std::string& name() const { return name_; }
    std::uint64_t offset() const { return consumed_; }

    // Reads up to `max` bytes into `out` until a '\n' (not stored). false at the end of the
    // input (`out` then holds what came before it) or an error (`error_` set).
    bool readLine(std::string& out, std::size_t max, bool& too_long)
    {
        out.clear();
        too_long = false;
        for (;;) {
            if (begin_ == end_ && !fill())
                return false;
            const auto* start = buffer_.data() + begin_;
            const auto* nl = static_cast<const std::uint8_t*>(std::memchr(start, '\n', end_ - begin_));
            const std::size_t take = nl ? std::size_t(nl - start) : end_ - begin_;
            if (out.size() + take > max) {
                too_long = true;
                return false;
            }
            out.append(reinterpret_cast<const char*>(start), take);
            begin_ += take + (nl ? 1 : 0);
            consumed_ += take + (nl ? 1 : 0);
            if (nl)
                return true;
        }
    }

    // Reads exactly `size` bytes; returns how many arrived before the end or an error.
    std::size_t readExact(std::uint8_t* out, std::size_t size)
    {
        std::size_t got = 0;
        while (got < size) {
            if (begin_ == end_) {
                // Large reads go straight into the frame: no copy through the buffer.
                if (size - got >= buffer_.size()) {
                    const ssize_t n = readSome(out + got, size - got);
                    if (n <= 0)
                        break;
                    got += std::size_t(n);
                    consumed_ += std::uint64_t(n);
                    continue;
                }
                if (!fill())
                    break;
            }
            const std::size_t take = std::min(size - got, end_ - begin_);
            std::memcpy(out + got, buffer_.data() + begin_, take);
            begin_ += take, got += take, consumed_ += take;
        }
        return got;
    }

    int error() const { return error_; }
    bool interrupted() const { return interrupted_; }

private:
    bool fill()
    {
        const ssize_t n = readSome(buffer_.data(), buffer_.size());
        if (n <= 0)
            return false;
        begin_ = 0, end_ = std::size_t(n);
        return true;
    }
    ssize_t readSome(std::uint8_t* out, std::size_t size)
    {
        for (;;) {
            const ssize_t n = ::read(fd_, out, size);
            if (n >= 0)
                return n;
            if (errno == EINTR) {
                if (stopRequested()) {
                    interrupted_ = true;
                    return -1;
                }
                continue;
            }
            error_ = errno;
            return -1;
        }
    }

    int fd_;
    std::string name_;
    std::vector<std::uint8_t> buffer_;
    std::size_t begin_ = 0, end_ = 0;
    std::uint64_t consumed_ = 0;
    int error_ = 0;
    bool interrupted_ = false;
};

struct Header {
    FrameFormat format;
    Y4mInfo info;
};

bool parsePositive(const std::string& text, std::uint32_t& out)
{
    if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos)
        return false;
    out = std::uint32_t(std::strtoul(text.c_str(), nullptr, 10));
    return out > 0;
}

// "25:1" -> 25; "30000:1001" -> 29.97. A zero on either side ("0:0", "25:0") is no rate: it is
// refused rather than guessed (a reader that took it as 25 fps paced and stamped every frame wrong).
bool parseRate(const std::string& text, double& fps)
{
    const auto colon = text.find(':');
    if (colon == std::string::npos)
        return false;
    const std::string num = text.substr(0, colon), den = text.substr(colon + 1);
    if (num.empty() || den.empty() || num.size() > 9 || den.size() > 9 ||
        (num + den).find_first_not_of("0123456789") != std::string::npos)
        return false;
    const double n = std::strtod(num.c_str(), nullptr), d = std::strtod(den.c_str(), nullptr);
    if (!(n > 0 && d > 0))
        return false;
    fps = n / d;
    return true;
}

Status colourSpaceFormat(const std::string& name, const std::string& cs, std::uint32_t& fourcc)
{
    if (cs == "420" || cs == "420jpeg" || cs == "420paldv" || cs == "420mpeg2")
        fourcc = kFourccYuv420;
    else if (cs == "444")
        fourcc = kFourccYuv444;
    else if (cs == "mono")
        fourcc = kFourccGrey;
    else
        return Status::error(name + ": Y4M colour space C" + cs +
                             " is not supported (8-bit 4:2:0, 4:4:4 or mono only: write the stream with "
                             "ffmpeg's -pix_fmt yuv420p, yuv444p or gray)");
    return Status::ok();
}

Status parseHeader(const std::string& name, const std::string& line, Header& h)
{
    static const char kMagic[] = "YUV4MPEG2";
    if (line.compare(0, sizeof kMagic - 1, kMagic) != 0 || (line.size() > 9 && line[9] != ' '))
        return Status::error(name + ": not a Y4M stream (it does not start with \"YUV4MPEG2 \")");
    std::string cs = "420jpeg";  // the format's default
    bool have_w = false, have_h = false;
    std::size_t pos = sizeof kMagic - 1;
    while (pos < line.size()) {
        while (pos < line.size() && line[pos] == ' ')
            ++pos;
        if (pos >= line.size())
            break;
        const std::size_t end = std::min(line.find(' ', pos), line.size());
        const std::string token = line.substr(pos, end - pos);
        pos = end;
        const char tag = token[0];
        const std::string value = token.substr(1);
        if (tag == 'W') {
            if (!parsePositive(value, h.format.width))
                return Status::error(name + ": Y4M header has a bad width '" + token + "'");
            have_w = true;
        } else if (tag == 'H') {
            if (!parsePositive(value, h.format.height))
                return Status::error(name + ": Y4M header has a bad height '" + token + "'");
            have_h = true;
        } else if (tag == 'F') {
            if (!parseRate(value, h.info.fps))
                return Status::error(name + ": Y4M header has an invalid frame rate '" + token +
                                     "' (F then two whole numbers above 0, e.g. F25:1 or F30000:1001)");
        } else if (tag == 'C') {
            cs = value;
        }
        // I (interlacing), A (aspect), X (extensions): frames are read the same whatever they say.
    }
    if (!have_w || !have_h)
        return Status::error(name + ": Y4M header gives no " + std::string(have_w ? "height (H)" : "width (W)"));
    h.info.colourSpace = cs;
    if (Status s = colourSpaceFormat(name, cs, h.format.fourcc); !s.isOk())
        return s;
    h.format.bytesPerLine = h.format.width;
    return validate(h.format, name);
}

class Y4mSource : public FrameSource {
public:
    Y4mSource(std::unique_ptr<FdReader> reader, Header header)
        : reader_(std::move(reader)), name_(reader_->name()), header_(std::move(header)),
          frameBytes_(uncompressedFrameBytes(header_.format)),
          periodNs_(header_.info.fps > 0 ? std::uint64_t(1e9 / header_.info.fps) : 40000000u)
    {
    }
    const FrameFormat& format() const override { return header_.format; }
    const std::string& name() const override { return name_; }
    double frameRate() const override { return header_.info.fps; }
    Status start() override { return Status::ok(); }
    void stop() override {}

    Status next(Frame& frame) override
    {
        if (stopRequested())
            return Status::interrupted();
        const std::uint64_t at = reader_->offset();
        std::string line;
        bool too_long = false;
        if (!reader_->readLine(line, kMaxFrameLine, too_long)) {
            if (Status s = readFailure(at); !s.isOk())
                return s;
            if (too_long)
                return frameError(at, "frame header line is longer than " + std::to_string(kMaxFrameLine) + " bytes");
            if (line.empty())
                return Status::endOfStream();
            return frameError(at, "the stream ends inside a frame header");
        }
        if (line.compare(0, 5, "FRAME") != 0 || (line.size() > 5 && line[5] != ' '))
            return frameError(at, "expected \"FRAME\", found '" + printable(line) + "'");
        frame.payload.resize(frameBytes_);  // the same size every frame: allocated once
        const std::size_t got = reader_->readExact(frame.payload.data(), frameBytes_);
        if (got != frameBytes_) {
            if (Status s = readFailure(at); !s.isOk())
                return s;
            return frameError(at, "frame is truncated (" + std::to_string(got) + " of " + std::to_string(frameBytes_) +
                                      " bytes)");
        }
        frame.sequence = sequence_;
        frame.timestampNs = std::uint64_t(sequence_) * periodNs_;
        ++sequence_;
        return Status::ok();
    }

private:
    Status readFailure(std::uint64_t at) const
    {
        if (reader_->interrupted())
            return Status::interrupted();
        if (reader_->error() != 0)
            return Status::error(withErrno(name_ + ": reading frame " + std::to_string(sequence_) + " at byte " +
                                               std::to_string(at),
                                           reader_->error()),
                                 reader_->error());
        return Status::ok();
    }
    Status frameError(std::uint64_t at, const std::string& what) const
    {
        return Status::error(name_ + ": frame " + std::to_string(sequence_) + " at byte " + std::to_string(at) + ": " + what);
    }
    static std::string printable(const std::string& text)
    {
        std::string out;
        for (char c : text.substr(0, 24))
            out += (c >= 32 && c < 127) ? c : '?';
        return out;
    }

    std::unique_ptr<FdReader> reader_;
    std::string name_;
    Header header_;
    std::size_t frameBytes_;
    std::uint64_t periodNs_;
    std::uint32_t sequence_ = 0;
};

}  // namespace

Status openY4mFd(int fd, const std::string& name, std::unique_ptr<FrameSource>& source, Y4mInfo* info)
{
    auto reader = std::make_unique<FdReader>(fd, name);
    std::string line;
    bool too_long = false;
    if (!reader->readLine(line, kMaxHeaderLine, too_long)) {
        if (reader->error() != 0)
            return Status::error(withErrno(name + ": reading the Y4M header", reader->error()), reader->error());
        if (reader->interrupted())
            return Status::interrupted();
        if (too_long || line.size() >= 9)
            return Status::error(name + ": not a Y4M stream (no header line within " + std::to_string(kMaxHeaderLine) +
                                 " bytes)");
        return Status::error(name + (line.empty() ? ": empty input, not a Y4M stream" : ": not a Y4M stream (too short)"));
    }
    Header header;
    if (Status s = parseHeader(name, line, header); !s.isOk())
        return s;
    if (info)
        *info = header.info;
    source = std::make_unique<Y4mSource>(std::move(reader), std::move(header));
    return Status::ok();
}

Status openY4m(const std::string& path, std::unique_ptr<FrameSource>& source, Y4mInfo* info)
{
    if (path == "-")
        return openY4mFd(0, "standard input", source, info);
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        const int err = errno;
        return Status::error(withErrno(path + ": cannot open", err), err);
    }
    return openY4mFd(fd, path, source, info);
}

}  // namespace aam::capture
