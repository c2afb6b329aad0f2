#include "v4l2_source.h"

#include "log.h"
#include "retry_ioctl.h"

#include <linux/videodev2.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

namespace aam::capture {

namespace {

using aam::output::retryIoctl;  // a signal during an ioctl is not a failure; 0 or -errno

bool meansDeviceGone(int err)
{
    return err == ENODEV || err == EIO || err == ENXIO;
}

std::string errnoName(int err)
{
    switch (err) {
    case ENODEV: return "ENODEV";
    case EIO: return "EIO";
    case ENXIO: return "ENXIO";
    case EBUSY: return "EBUSY";
    case EINVAL: return "EINVAL";
    default: return "errno " + std::to_string(err);
    }
}

Status openDeviceFile(const std::string& path, int& fd)
{
    fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd >= 0)
        return Status::ok();
    const int err = errno;
    if (err == ENOENT)
        return Status::error(path + ": no such device (is the camera connected? `aam-capture --list` shows devices)", err);
    if (err == EACCES)
        return Status::error(path + ": permission denied (is the user in the `video` group?)", err);
    return Status::error(withErrno(path + ": cannot open", err), err);
}

Status queryCapabilities(int fd, const std::string& path, v4l2_capability& cap, std::uint32_t& caps)
{
    cap = {};
    if (int e = retryIoctl(fd, VIDIOC_QUERYCAP, &cap); e < 0)
        return Status::error(e == -ENOTTY ? path + ": not a V4L2 device"
                                          : withErrno(path + ": VIDIOC_QUERYCAP failed", -e),
                             -e);
    caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
    return Status::ok();
}

std::vector<std::uint32_t> enumerateFourccs(int fd)
{
    std::vector<std::uint32_t> codes;
    for (std::uint32_t i = 0; i < 64; ++i) {
        v4l2_fmtdesc desc{};
        desc.index = i;
        desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        if (retryIoctl(fd, VIDIOC_ENUM_FMT, &desc) < 0)
            break;
        codes.push_back(desc.pixelformat);
    }
    return codes;
}

class V4l2Source : public FrameSource {
    struct Buffer {
        void* start;
        std::size_t length;
    };

public:
    V4l2Source(std::string path, int fd, int timeoutMs) : name_(std::move(path)), fd_(fd), timeoutMs_(timeoutMs) {}
    ~V4l2Source() override { release(); }

    const FrameFormat& format() const override { return format_; }
    const std::string& name() const override { return name_; }
    double frameRate() const override { return fps_; }

    Status configure(const V4l2Request& request)
    {
        v4l2_capability cap;
        std::uint32_t caps = 0;
        if (Status s = queryCapabilities(fd_, name_, cap, caps); !s.isOk())
            return s;
        if (!(caps & V4L2_CAP_VIDEO_CAPTURE))
            return Status::error(name_ + ": " + reinterpret_cast<const char*>(cap.card) +
                                 (caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE ? " is a multi-planar device, which aam-capture does not support"
                                                                       : " is not a video capture device"));
        if (!(caps & V4L2_CAP_STREAMING))
            return Status::error(name_ + ": the driver does not support streaming I/O");
        if (Status s = negotiateFormat(request); !s.isOk())
            return s;
        if (request.fps > 0)
            setFrameRate(request.fps);
        readFrameRate();
        return mapBuffers(std::clamp(request.buffers, 2u, 32u));
    }

    Status start() override
    {
        for (std::uint32_t i = 0; i < buffers_.size(); ++i)
            if (Status s = queue(i); !s.isOk())
                return s;
        v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        if (int e = retryIoctl(fd_, VIDIOC_STREAMON, &type); e < 0) {
            // A media-controller device (vimc, a board's ISP) checks at STREAMON that every
            // link's two ends agree on the format; the capture node alone cannot set them.
            if (e == -EPIPE)
                return Status::error(withErrno(name_ + ": VIDIOC_STREAMON failed", -e) +
                                         " (the formats along its media pipeline do not match this node's " +
                                         describe(format_) +
                                         ": set them with media-ctl, or capture through libcamera with --camera)",
                                     -e);
            return Status::error(withErrno(name_ + ": VIDIOC_STREAMON failed", -e), -e);
        }
        streaming_ = true;
        log::info(name_ + ": streaming " + describe(format_) + " with " + std::to_string(buffers_.size()) + " buffers");
        return Status::ok();
    }

    Status next(Frame& frame) override
    {
        using Clock = std::chrono::steady_clock;
        const auto deadline = Clock::now() + std::chrono::milliseconds(timeoutMs_);
        for (;;) {
            if (stopRequested())
                return Status::interrupted();
            const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
            if (left <= 0)
                return Status::error(name_ + ": no frame within " + std::to_string(timeoutMs_) + " ms (after " +
                                         std::to_string(delivered_) + " frames)",
                                     ETIMEDOUT);
            pollfd p{fd_, POLLIN, 0};
            const int r = ::poll(&p, 1, int(left));
            if (r < 0 && errno == EINTR)
                continue;  // a signal: the loop top looks at the stop flag
            if (r < 0)
                return Status::error(withErrno(name_ + ": poll failed", errno), errno);
            if (r == 0)
                continue;
            bool got = false;
            if (Status s = dequeue(frame, got); !s.isOk())
                return s;
            if (got) {
                ++delivered_;
                return Status::ok();
            }
            if (p.revents & POLLERR)  // nothing dequeued and an error flagged: do not spin
                ::usleep(10000);
        }
    }

    void stop() override
    {
        if (!streaming_)
            return;
        streaming_ = false;
        v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        retryIoctl(fd_, VIDIOC_STREAMOFF, &type);  // fails harmlessly when the device is gone
    }

private:
    Status negotiateFormat(const V4l2Request& request)
    {
        v4l2_format fmt{};
        fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        if (int e = retryIoctl(fd_, VIDIOC_G_FMT, &fmt); e < 0)
            return Status::error(withErrno(name_ + ": VIDIOC_G_FMT failed", -e), -e);
        std::uint32_t wanted = request.fourcc;
        if (wanted == 0) {
            wanted = fmt.fmt.pix.pixelformat;
            if (!isSupportedFourcc(wanted)) {
                const auto offered = enumerateFourccs(fd_);
                const auto it = std::find_if(offered.begin(), offered.end(), isSupportedFourcc);
                if (it == offered.end())
                    return Status::error(name_ + ": offers no format aam-capture can convert (YUYV, MJPG, GREY, NV12)");
                wanted = *it;
            }
        }
        fmt.fmt.pix.pixelformat = wanted;
        if (request.width != 0 && request.height != 0) {
            fmt.fmt.pix.width = request.width;
            fmt.fmt.pix.height = request.height;
        }
        fmt.fmt.pix.field = V4L2_FIELD_NONE;
        fmt.fmt.pix.bytesperline = 0;
        fmt.fmt.pix.sizeimage = 0;
        const std::uint32_t askedWidth = fmt.fmt.pix.width, askedHeight = fmt.fmt.pix.height;
        if (int e = retryIoctl(fd_, VIDIOC_S_FMT, &fmt); e < 0)
            return Status::error(e == -EBUSY ? name_ + ": device busy (another program is streaming from it)"
                                             : withErrno(name_ + ": VIDIOC_S_FMT failed", -e),
                                 -e);
        const v4l2_pix_format& pix = fmt.fmt.pix;
        if (pix.pixelformat != wanted) {
            if (!isSupportedFourcc(pix.pixelformat))
                return Status::error(name_ + ": driver offers " + fourccName(pix.pixelformat) + " instead of " +
                                     fourccName(wanted) + ", which aam-capture cannot convert");
            log::warning(name_ + ": driver chose " + fourccName(pix.pixelformat) + " instead of " + fourccName(wanted));
        }
        if (pix.width != askedWidth || pix.height != askedHeight)
            log::warning(name_ + ": driver adjusted " + std::to_string(askedWidth) + "x" + std::to_string(askedHeight) +
                         " to " + std::to_string(pix.width) + "x" + std::to_string(pix.height));
        format_.fourcc = pix.pixelformat;
        format_.width = pix.width;
        format_.height = pix.height;
        format_.bytesPerLine = isCompressed(pix.pixelformat) ? 0 : pix.bytesperline;
        // Distrust the driver's sizes (as the kernel's capture example does): lines at least one
        // row of pixels, an image at least all its lines.
        const std::uint32_t minLine = minBytesPerLine(format_.fourcc, format_.width);
        if (!isCompressed(format_.fourcc) && format_.bytesPerLine < minLine) {
            log::warning(name_ + ": driver reported " + std::to_string(format_.bytesPerLine) +
                         " bytes per line, using " + std::to_string(minLine));
            format_.bytesPerLine = minLine;
        }
        if (Status s = validate(format_, name_); !s.isOk())
            return s;
        sizeImage_ = std::max<std::size_t>(pix.sizeimage, uncompressedFrameBytes(format_));
        if (isCompressed(format_.fourcc) && pix.sizeimage == 0)
            sizeImage_ = maxFrameBytes(format_);
        if (pix.field != V4L2_FIELD_NONE && pix.field != V4L2_FIELD_ANY)
            log::warning(name_ + ": driver delivers interlaced fields (field order " + std::to_string(pix.field) +
                         "); frames are saved as they come");
        return Status::ok();
    }

    // The negotiated rate, asked for or not: timeperframe from VIDIOC_G_PARM (0 when the driver
    // does not say).
    void readFrameRate()
    {
        v4l2_streamparm parm{};
        parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        fps_ = 0;
        if (retryIoctl(fd_, VIDIOC_G_PARM, &parm) < 0)
            return;
        const v4l2_fract& t = parm.parm.capture.timeperframe;
        if (t.numerator > 0 && t.denominator > 0) {
            const double fps = double(t.denominator) / t.numerator;
            fps_ = fps >= 0.01 && fps <= 1000 ? fps : 0;
        }
    }

    void setFrameRate(double fps)
    {
        v4l2_streamparm parm{};
        parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        if (retryIoctl(fd_, VIDIOC_G_PARM, &parm) < 0 || !(parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
            log::warning(name_ + ": driver cannot set the frame rate; keeping its own");
            return;
        }
        parm.parm.capture.timeperframe.numerator = 1000;
        parm.parm.capture.timeperframe.denominator = std::uint32_t(std::lround(fps * 1000));
        if (int e = retryIoctl(fd_, VIDIOC_S_PARM, &parm); e < 0) {
            log::warning(withErrno(name_ + ": VIDIOC_S_PARM failed; keeping the driver's frame rate", -e));
            return;
        }
        const v4l2_fract& t = parm.parm.capture.timeperframe;
        const double actual = t.numerator ? double(t.denominator) / t.numerator : 0;
        if (std::abs(actual - fps) > 0.01 * fps)
            log::warning(name_ + ": driver set " + std::to_string(actual) + " fps instead of " + std::to_string(fps));
    }

    Status mapBuffers(unsigned count)
    {
        v4l2_requestbuffers req{};
        req.count = count;
        req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        req.memory = V4L2_MEMORY_MMAP;
        if (int e = retryIoctl(fd_, VIDIOC_REQBUFS, &req); e < 0)
            return Status::error(e == -EINVAL ? name_ + ": driver does not support mmap streaming"
                                              : withErrno(name_ + ": VIDIOC_REQBUFS failed", -e),
                                 -e);
        requested_ = true;
        if (req.count < 2)
            return Status::error(name_ + ": driver granted " + std::to_string(req.count) +
                                 " buffers, at least 2 are needed (insufficient buffer memory)");
        for (std::uint32_t i = 0; i < req.count; ++i) {
            v4l2_buffer buf{};
            buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
            buf.memory = V4L2_MEMORY_MMAP;
            buf.index = i;
            if (int e = retryIoctl(fd_, VIDIOC_QUERYBUF, &buf); e < 0)
                return Status::error(withErrno(name_ + ": VIDIOC_QUERYBUF " + std::to_string(i) + " failed", -e), -e);
            if (buf.length < uncompressedFrameBytes(format_))
                return Status::error(name_ + ": driver buffer " + std::to_string(i) + " holds " +
                                     std::to_string(buf.length) + " bytes, a " + describe(format_) + " frame needs " +
                                     std::to_string(uncompressedFrameBytes(format_)));
            void* start = ::mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buf.m.offset);
            if (start == MAP_FAILED)
                return Status::error(withErrno(name_ + ": mmap of buffer " + std::to_string(i) + " failed", errno), errno);
            buffers_.push_back({start, buf.length});
        }
        return Status::ok();
    }

    Status queue(std::uint32_t index)
    {
        v4l2_buffer buf{};
        buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        buf.memory = V4L2_MEMORY_MMAP;
        buf.index = index;
        if (int e = retryIoctl(fd_, VIDIOC_QBUF, &buf); e < 0)
            return deviceError("VIDIOC_QBUF", -e);
        return Status::ok();
    }

    Status deviceError(const char* step, int err)
    {
        if (meansDeviceGone(err))
            return Status::error(name_ + ": camera vanished while streaming (" + step + ": " + errnoName(err) + ", " +
                                     std::strerror(err) + ") after " + std::to_string(delivered_) + " frames",
                                 err);
        return Status::error(withErrno(name_ + ": " + step + " failed", err), err);
    }

    // Takes one filled buffer off the queue, checks it, copies its payload and gives the buffer
    // back. `got` stays false when nothing was ready or the frame was unusable (dropped).
    Status dequeue(Frame& frame, bool& got)
    {
        v4l2_buffer buf{};
        buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        buf.memory = V4L2_MEMORY_MMAP;
        const int e = retryIoctl(fd_, VIDIOC_DQBUF, &buf);
        if (e == -EAGAIN)
            return Status::ok();  // poll woke us early: not ready yet
        if (e < 0)
            return deviceError("VIDIOC_DQBUF", -e);
        if (buf.index >= buffers_.size())
            return Status::error(name_ + ": driver returned buffer index " + std::to_string(buf.index) + " of " +
                                 std::to_string(buffers_.size()));
        const Buffer& b = buffers_[buf.index];
        const std::string problem = checkFilled(buf, b);
        if (problem.empty()) {
            const std::size_t size = isCompressed(format_.fourcc) ? buf.bytesused : uncompressedFrameBytes(format_);
            const auto* data = static_cast<const std::uint8_t*>(b.start);
            frame.payload.assign(data, data + size);
            frame.sequence = buf.sequence;
            frame.timestampNs = std::uint64_t(buf.timestamp.tv_sec) * 1000000000ull + std::uint64_t(buf.timestamp.tv_usec) * 1000ull;
        }
        if (Status s = queue(buf.index); !s.isOk())
            return s;
        if (!problem.empty()) {
            log::warning(name_ + ": dropped frame " + std::to_string(buf.sequence) + ": " + problem);
            if (++droppedInARow_ >= kMaxDroppedInARow)
                return Status::error(name_ + ": " + std::to_string(droppedInARow_) + " unusable frames in a row (last: " +
                                     problem + ")");
            return Status::ok();
        }
        droppedInARow_ = 0;
        got = true;
        return Status::ok();
    }

    std::string checkFilled(const v4l2_buffer& buf, const Buffer& b) const;

    void release()
    {
        stop();
        for (const Buffer& b : buffers_)
            ::munmap(b.start, b.length);
        buffers_.clear();
        if (requested_) {
            v4l2_requestbuffers req{};
            req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
            req.memory = V4L2_MEMORY_MMAP;
            retryIoctl(fd_, VIDIOC_REQBUFS, &req);  // count 0 frees the driver's buffers
            requested_ = false;
        }
        if (fd_ >= 0)
            ::close(fd_);
        fd_ = -1;
    }

    static constexpr int kMaxDroppedInARow = 30;

    std::string name_;
    int fd_;
    int timeoutMs_;
    double fps_ = 0;  // the negotiated rate, 0 when the driver does not say
    FrameFormat format_;
    std::size_t sizeImage_ = 0;
    std::vector<Buffer> buffers_;
    bool requested_ = false;
    bool streaming_ = false;
    std::uint32_t delivered_ = 0;
    int droppedInARow_ = 0;
};

std::string V4l2Source::checkFilled(const v4l2_buffer& buf, const Buffer& b) const
{
    if (buf.flags & V4L2_BUF_FLAG_ERROR)
        return "the driver marked it corrupt";
    if (buf.bytesused > b.length)
        return "driver claims " + std::to_string(buf.bytesused) + " bytes in a " + std::to_string(b.length) +
               "-byte buffer";
    const auto* data = static_cast<const std::uint8_t*>(b.start);
    if (isCompressed(format_.fourcc)) {
        if (buf.bytesused < 4 || data[0] != 0xff || data[1] != 0xd8)
            return "not a JPEG image (" + std::to_string(buf.bytesused) + " bytes)";
        return {};
    }
    // bytesused 0 from an uncompressed driver is a short frame too: nothing says the image is there.
    if (buf.bytesused < uncompressedFrameBytes(format_))
        return "short frame (" + std::to_string(buf.bytesused) + " of " + std::to_string(uncompressedFrameBytes(format_)) +
               " bytes)";
    return {};
}

}  // namespace

Status openV4l2(const V4l2Request& request, std::unique_ptr<FrameSource>& source)
{
    if (request.timeoutMs <= 0)
        return Status::error("timeout must be positive, got " + std::to_string(request.timeoutMs) + " ms");
    int fd = -1;
    if (Status s = openDeviceFile(request.device, fd); !s.isOk())
        return s;
    auto v4l2 = std::make_unique<V4l2Source>(request.device, fd, request.timeoutMs);
    if (Status s = v4l2->configure(request); !s.isOk())
        return s;  // the source's destructor unmaps, frees and closes what was set up
    source = std::move(v4l2);
    return Status::ok();
}

Status queryV4l2Device(const std::string& path, V4l2DeviceInfo& info)
{
    int fd = -1;
    if (Status s = openDeviceFile(path, fd); !s.isOk())
        return s;
    info = {};
    info.path = path;
    v4l2_capability cap;
    std::uint32_t caps = 0;
    Status s = queryCapabilities(fd, path, cap, caps);
    if (s.isOk()) {
        info.card = reinterpret_cast<const char*>(cap.card);
        info.driver = reinterpret_cast<const char*>(cap.driver);
        info.busInfo = reinterpret_cast<const char*>(cap.bus_info);
        info.canCapture = caps & V4L2_CAP_VIDEO_CAPTURE;
    }
    for (std::uint32_t i = 0; s.isOk() && info.canCapture && i < 64; ++i) {
        v4l2_fmtdesc desc{};
        desc.index = i;
        desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        if (retryIoctl(fd, VIDIOC_ENUM_FMT, &desc) < 0)
            break;
        V4l2FormatInfo format;
        format.fourcc = desc.pixelformat;
        format.description = reinterpret_cast<const char*>(desc.description);
        format.supported = isSupportedFourcc(desc.pixelformat);
        for (std::uint32_t j = 0; j < 64; ++j) {
            v4l2_frmsizeenum size{};
            size.index = j;
            size.pixel_format = desc.pixelformat;
            if (retryIoctl(fd, VIDIOC_ENUM_FRAMESIZES, &size) < 0)
                break;
            V4l2SizeInfo sizeInfo;
            if (size.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
                sizeInfo.width = sizeInfo.minWidth = size.discrete.width;
                sizeInfo.height = sizeInfo.minHeight = size.discrete.height;
            } else {
                sizeInfo.minWidth = size.stepwise.min_width;
                sizeInfo.minHeight = size.stepwise.min_height;
                sizeInfo.width = size.stepwise.max_width;
                sizeInfo.height = size.stepwise.max_height;
            }
            for (std::uint32_t k = 0; k < 32; ++k) {
                v4l2_frmivalenum ival{};
                ival.index = k;
                ival.pixel_format = desc.pixelformat;
                ival.width = sizeInfo.width;
                ival.height = sizeInfo.height;
                if (retryIoctl(fd, VIDIOC_ENUM_FRAMEINTERVALS, &ival) < 0)
                    break;
                const v4l2_fract& t = ival.type == V4L2_FRMIVAL_TYPE_DISCRETE ? ival.discrete : ival.stepwise.min;
                if (t.numerator != 0)
                    sizeInfo.fps.push_back(double(t.denominator) / t.numerator);
                if (ival.type != V4L2_FRMIVAL_TYPE_DISCRETE)
                    break;
            }
            format.sizes.push_back(sizeInfo);
            if (size.type != V4L2_FRMSIZE_TYPE_DISCRETE)
                break;
        }
        info.formats.push_back(format);
    }
    ::close(fd);
    return s;
}

std::vector<V4l2DeviceInfo> listV4l2Devices()
{
    std::vector<V4l2DeviceInfo> devices;
    for (int i = 0; i < 64; ++i) {
        V4l2DeviceInfo info;
        const std::string path = "/dev/video" + std::to_string(i);
        Status s = queryV4l2Device(path, info);
        if (s.isOk())
            devices.push_back(info);
        else if (s.errnoValue() != ENOENT)
            log::warning(s.message());
    }
    return devices;
}

}  // namespace aam::capture
