#include "replay_source.h"

#include "recording.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <vector>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <thread>

namespace aam::capture {

std::atomic<bool>& stopRequested()
{
    static std::atomic<bool> flag{false};
    return flag;
}

namespace {

void raiseStop(int)
{
    stopRequested() = true;
}

}  // namespace

void stopOnSignals()
{
    struct sigaction action {};
    action.sa_handler = raiseStop;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
}

double rateFromTimestamps(const std::uint64_t* timestamps_ns, std::size_t count)
{
    std::vector<std::uint64_t> intervals;
    for (std::size_t i = 1; i < count; ++i) {
        if (timestamps_ns[i] <= timestamps_ns[i - 1])
            return 0;
        intervals.push_back(timestamps_ns[i] - timestamps_ns[i - 1]);
    }
    if (intervals.empty())
        return 0;
    std::nth_element(intervals.begin(), intervals.begin() + std::ptrdiff_t(intervals.size() / 2), intervals.end());
    const double fps = 1e9 / double(intervals[intervals.size() / 2]);
    if (!(fps >= 1 && fps <= 1000))
        return 0;
    static const double common[] = {10, 12, 15, 20, 24000.0 / 1001, 24, 25, 30000.0 / 1001, 30, 48, 50, 60000.0 / 1001, 60, 90, 100, 120};
    double best = 0;  // the nearest common rate within 1%
    for (double c : common)
        if (std::fabs(fps - c) <= 0.01 * c && (best == 0 || std::fabs(fps - c) < std::fabs(fps - best)))
            best = c;
    if (best > 0)
        return best;
    return fps;
}

namespace {

// Sleeps until `deadline` in short steps so that a stop request is noticed.
bool sleepUntil(std::chrono::steady_clock::time_point deadline)
{
    while (std::chrono::steady_clock::now() < deadline) {
        if (stopRequested())
            return false;
        const auto left = deadline - std::chrono::steady_clock::now();
        std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(left, std::chrono::milliseconds(50)));
    }
    return !stopRequested();
}

class RecordingSource : public FrameSource {
public:
    RecordingSource(std::unique_ptr<RecordingReader> reader, ReplayPace pace)
        : reader_(std::move(reader)), pace_(pace), name_(reader_->path())
    {
    }
    const FrameFormat& format() const override { return reader_->format(); }
    const std::string& name() const override { return name_; }
    double frameRate() const override { return rate_; }
    Status start() override { return Status::ok(); }
    void stop() override {}

    // A recording stores no rate, but every frame's timestamp (the camera's clock): the rate is
    // measured from the first kRateFrames frames, read ahead here and returned by next() as usual.
    void measureRate()
    {
        std::vector<std::uint64_t> stamps;
        while (ahead_.size() < kRateFrames) {
            Frame frame;
            Status s = reader_->next(frame);
            if (!s.isOk()) {
                aheadEnd_ = s;
                break;
            }
            stamps.push_back(frame.timestampNs);
            ahead_.push_back(std::move(frame));
        }
        rate_ = rateFromTimestamps(stamps.data(), stamps.size());
    }

    Status next(Frame& frame) override
    {
        if (stopRequested())
            return Status::interrupted();
        Status s;
        if (!ahead_.empty()) {
            frame = std::move(ahead_.front());
            ahead_.pop_front();
        } else if (aheadEnd_) {
            s = *aheadEnd_;
        } else {
            s = reader_->next(frame);
        }
        if (!s.isOk() || pace_ == ReplayPace::Fast)
            return s;
        const auto now = std::chrono::steady_clock::now();
        if (first_) {
            first_ = false;
            startClock_ = now;
            startStamp_ = frame.timestampNs;
            return s;
        }
        // Timestamps that run backwards replay at once rather than never.
        const std::uint64_t offset = frame.timestampNs > startStamp_ ? frame.timestampNs - startStamp_ : 0;
        if (!sleepUntil(startClock_ + std::chrono::nanoseconds(offset)))
            return Status::interrupted();
        return s;
    }

private:
    static constexpr std::size_t kRateFrames = 9;
    std::unique_ptr<RecordingReader> reader_;
    ReplayPace pace_;
    std::string name_;
    std::deque<Frame> ahead_;
    std::optional<Status> aheadEnd_;  // what ended the read-ahead: the end, or a bad frame
    double rate_ = 0;
    bool first_ = true;
    std::chrono::steady_clock::time_point startClock_;
    std::uint64_t startStamp_ = 0;
};

class RawDumpSource : public FrameSource {
public:
    RawDumpSource(std::string path, std::FILE* file, FrameFormat format, double fps)
        : name_(std::move(path)), file_(file), format_(format), fps_(fps), periodNs_(std::uint64_t(1e9 / fps))
    {
    }
    ~RawDumpSource() override { std::fclose(file_); }
    const FrameFormat& format() const override { return format_; }
    const std::string& name() const override { return name_; }
    double frameRate() const override { return fps_; }
    Status start() override { return Status::ok(); }
    void stop() override {}

    Status next(Frame& frame) override
    {
        if (!failure_.isOk())
            return failure_;
        if (stopRequested())
            return Status::interrupted();
        const std::uint64_t start = offset_;
        Status s = isCompressed(format_.fourcc) ? readJpeg(frame) : readFixed(frame);
        if (s.isError())
            return failure_ = Status::error(name_ + ": frame " + std::to_string(index_) + " at offset " +
                                            std::to_string(start) + ": " + s.message());
        if (s.isOk()) {
            frame.sequence = index_;
            frame.timestampNs = std::uint64_t(index_) * periodNs_;
            ++index_;
        }
        return s;
    }

private:
    Status readFixed(Frame& frame)
    {
        const std::size_t size = uncompressedFrameBytes(format_);
        frame.payload.resize(size);
        const std::size_t got = std::fread(frame.payload.data(), 1, size, file_);
        offset_ += got;
        if (got == 0 && std::feof(file_))
            return Status::endOfStream();
        if (got < size)
            return Status::error("truncated frame (" + std::to_string(got) + " of " + std::to_string(size) + " bytes)");
        return Status::ok();
    }

    // Cuts one JPEG by walking its markers: segments carry their length (so an EXIF thumbnail's
    // own FF D9 inside APP1 is skipped), and after start-of-scan the entropy-coded data runs to
    // the next marker (FF followed by anything but 00 stuffing or a restart marker D0..D7).
    Status readJpeg(Frame& frame)
    {
        frame.payload.clear();
        int c = getByte(frame);
        if (c == EOF)
            return Status::endOfStream();
        if (c != 0xff || getByte(frame) != 0xd8)
            return Status::error("no JPEG start-of-image marker");
        int marker = -1;  // a marker the entropy-coded data ended at
        for (;;) {
            if (frame.payload.size() > maxFrameBytes(format_))
                return Status::error("JPEG longer than " + std::to_string(maxFrameBytes(format_)) + " bytes");
            if (marker < 0) {
                c = getByte(frame);
                if (c == EOF)
                    return truncatedJpeg(frame);
                if (c != 0xff)
                    return Status::error("JPEG marker expected at byte " + std::to_string(frame.payload.size() - 1) +
                                         " of the image");
                marker = getByte(frame);
            }
            while (marker == 0xff)  // fill bytes before a marker
                marker = getByte(frame);
            if (marker == EOF)
                return truncatedJpeg(frame);
            if (marker == 0xd9)
                return Status::ok();
            const int current = marker;
            marker = -1;
            if (current == 0x01 || (current >= 0xd0 && current <= 0xd7))
                continue;  // markers without a length
            const int high = getByte(frame), low = getByte(frame);
            if (low == EOF)
                return truncatedJpeg(frame);
            const int length = high << 8 | low;
            if (length < 2)
                return Status::error("JPEG segment with length " + std::to_string(length));
            for (int i = 0; i < length - 2; ++i)
                if (getByte(frame) == EOF)
                    return truncatedJpeg(frame);
            if (current == 0xda)
                if (Status s = skipEntropyCoded(frame, marker); !s.isOk())
                    return s;
        }
    }

    // Reads the entropy-coded data after start-of-scan up to and including the marker that ends
    // it, which is returned in `marker`.
    Status skipEntropyCoded(Frame& frame, int& marker)
    {
        for (;;) {
            int c = getByte(frame);
            if (c == EOF)
                return truncatedJpeg(frame);
            if (c != 0xff)
                continue;
            const int next = getByte(frame);
            if (next == EOF)
                return truncatedJpeg(frame);
            if (next == 0x00 || (next >= 0xd0 && next <= 0xd7))
                continue;  // a stuffed FF or a restart marker: still inside the scan
            marker = next;
            return Status::ok();
        }
    }

    int getByte(Frame& frame)
    {
        const int c = std::fgetc(file_);
        if (c != EOF) {
            frame.payload.push_back(std::uint8_t(c));
            ++offset_;
        }
        return c;
    }

    static Status truncatedJpeg(const Frame& frame)
    {
        return Status::error("truncated JPEG (" + std::to_string(frame.payload.size()) + " bytes, no end-of-image marker)");
    }

    std::string name_;
    std::FILE* file_;
    FrameFormat format_;
    double fps_;
    std::uint64_t periodNs_;
    std::uint64_t offset_ = 0;
    std::uint32_t index_ = 0;
    Status failure_;
};

// ".NAME.tmp-PID-N" (or ".NAME.tmp-PID" of older builds), what a recording killed before
// finish() leaves (output/output_file.h).
bool isLeftoverTemporary(const std::string& path)
{
    const std::string name = path.substr(path.rfind('/') == std::string::npos ? 0 : path.rfind('/') + 1);
    const std::size_t tmp = name.rfind(".tmp-");
    return name.size() > 1 && name[0] == '.' && tmp != std::string::npos && tmp + 5 < name.size() &&
           name.find_first_not_of("0123456789-", tmp + 5) == std::string::npos;
}

// The first ".NAME.tmp-PID-N" beside `path` that is one, or "".
std::string leftoverTemporaryOf(const std::string& path)
{
    const std::size_t slash = path.rfind('/');
    const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash + (slash == 0));
    const std::string prefix = "." + path.substr(slash == std::string::npos ? 0 : slash + 1) + ".tmp-";
    std::error_code error;
    for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
        const std::string name = entry.path().filename().string();
        if (name.rfind(prefix, 0) == 0 && isLeftoverTemporary(name))
            return entry.path().string();
    }
    return "";
}

}  // namespace

Status openRecording(const std::string& path, ReplayPace pace, std::unique_ptr<FrameSource>& source)
{
    auto reader = std::make_unique<RecordingReader>();
    reader->acceptCutLastFrame(isLeftoverTemporary(path));
    if (Status s = reader->open(path); !s.isOk()) {
        if (s.errnoValue() != ENOENT)
            return s;
        const std::string leftover = leftoverTemporaryOf(path);
        if (leftover.empty())
            return s;
        return Status::error(s.message() + " (a recording stopped before it finished, e.g. by SIGKILL, is left as " +
                                 leftover + ": --replay takes that file)",
                             ENOENT);
    }
    auto recording = std::make_unique<RecordingSource>(std::move(reader), pace);
    recording->measureRate();
    source = std::move(recording);
    return Status::ok();
}

Status openRawDump(const std::string& path, FrameFormat format, double fps, std::unique_ptr<FrameSource>& source)
{
    if (format.bytesPerLine == 0)
        format.bytesPerLine = minBytesPerLine(format.fourcc, format.width);
    if (Status s = validate(format, path); !s.isOk())
        return s;
    if (!(fps > 0 && fps <= 1000))
        return Status::error(path + ": frame rate " + std::to_string(fps) + " is out of range");
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (!file)
        return Status::error(withErrno(path + ": cannot open raw dump", errno), errno);
    source = std::make_unique<RawDumpSource>(path, file, format, fps);
    return Status::ok();
}

}  // namespace aam::capture
