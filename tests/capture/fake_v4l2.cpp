// fake_v4l2: an LD_PRELOAD library that makes a V4L2 capture device appear at a path and
// serves the frames of a recording through the real kernel API calls a program makes: open,
// ioctl (QUERYCAP, ENUM_FMT/FRAMESIZES/FRAMEINTERVALS, G/S/TRY_FMT, G/S_PARM, REQBUFS,
// QUERYBUF, QBUF, DQBUF, STREAMON, STREAMOFF), mmap, munmap, poll and close. Faults are
// injected at chosen frames, so the capture code's error paths run without a camera.
//
// Environment:
//   AAM_FAKE_V4L2_RECORDING  recording to serve (required; without it nothing is intercepted)
//   AAM_FAKE_V4L2_DEVICE     device path (default /dev/video0)
//   AAM_FAKE_V4L2_FAULTS     comma list; KIND@N acts at the N-th frame (0-based):
//     eintr@N    poll() fails once with EINTR          eagain@N  DQBUF fails once with EAGAIN
//     short@N    frame N has half its bytes            error@N   frame N carries V4L2_BUF_FLAG_ERROR
//     oversize@N bytesused larger than the buffer      stall@N   frame N never arrives
//     eio@N      DQBUF fails with EIO, then the device is gone (every call fails with ENODEV)
//     enodev@N   the same with ENODEV
//     zero-sizes the driver reports bytesperline and sizeimage as 0 (the client must compute them)
//   AAM_FAKE_V4L2_FPS        the device's frame interval as a rate: 1/N s (default 30)
//   AAM_FAKE_FULL_DISK_DIR, AAM_FAKE_FULL_DISK_BYTES  writes to files opened under that folder
//     fail with ENOSPC once that many bytes in total have been written there.
// The fake offers exactly one format, the recording's, and adjusts every S_FMT/TRY_FMT to it,
// as a driver with one mode does; its frame interval is fixed (1/30 s unless AAM_FAKE_V4L2_FPS
// says otherwise; frames are served as fast as they are asked for, stamped with the time).
#include "recording.h"

#include <linux/videodev2.h>

#include <dlfcn.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

namespace {

using namespace aam::capture;

template <typename F>
F realFunction(const char* name)
{
    return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}

struct Fault {
    std::string kind;
    long frame = -1;  // -1: applies to the whole stream
    bool used = false;
};

struct FakeBuffer {
    std::uint32_t offset = 0, length = 0;
    void* mapped = nullptr;
    bool queued = false;
};

struct FakeDevice {
    bool loaded = false;
    std::string path, recordingPath;
    FrameFormat format;
    std::uint32_t sizeImage = 0;
    std::vector<Frame> frames;
    std::vector<Fault> faults;
    int fd = -1;
    std::vector<FakeBuffer> buffers;
    std::deque<std::uint32_t> queue;
    bool streaming = false;
    long nextFrame = 0;
    int deadErrno = 0;
    std::uint32_t fps = 30;
};

// Full-disk emulation, configured from the environment on first use.
struct FullDisk {
    bool configured = false;
    const char* dir = nullptr;  // from getenv: no allocation this early in a process's life
    long long left = -1;
    std::set<int> fds;
};

std::recursive_mutex& lock()
{
    static std::recursive_mutex m;
    return m;
}

FullDisk& fullDisk()
{
    static FullDisk disk;
    if (!disk.configured) {
        disk.configured = true;
        if (const char* dir = std::getenv("AAM_FAKE_FULL_DISK_DIR")) {
            disk.dir = dir;
            const char* bytes = std::getenv("AAM_FAKE_FULL_DISK_BYTES");
            disk.left = bytes ? std::atoll(bytes) : 0;
        }
    }
    return disk;
}

// The fake's device path, or null when no recording is configured. Reads only the environment:
// libraries open files from their constructors, long before the recording can be loaded.
const char* fakePath()
{
    if (!std::getenv("AAM_FAKE_V4L2_RECORDING"))
        return nullptr;
    const char* path = std::getenv("AAM_FAKE_V4L2_DEVICE");
    return path ? path : "/dev/video0";
}

// Loads the recording, the first time the device is opened (from main, never earlier).
void loadRecording(FakeDevice& d)
{
    d.loaded = true;
    const char* recording = std::getenv("AAM_FAKE_V4L2_RECORDING");
    d.recordingPath = recording;
    d.path = fakePath();
    RecordingReader reader;
    Status s = reader.open(recording);
    Frame frame;
    while (s.isOk() && (s = reader.next(frame)).isOk())
        d.frames.push_back(frame);
    if (!s.isEnd() || d.frames.empty()) {
        std::fprintf(stderr, "fake_v4l2: cannot serve %s: %s\n", recording, s.message().c_str());
        d.path.clear();
        return;
    }
    d.format = reader.format();
    if (const char* fps = std::getenv("AAM_FAKE_V4L2_FPS"); fps && std::atoi(fps) > 0)
        d.fps = std::uint32_t(std::atoi(fps));
    d.sizeImage = std::uint32_t(uncompressedFrameBytes(d.format));
    if (isCompressed(d.format.fourcc))
        for (const Frame& f : d.frames)
            d.sizeImage = std::max<std::uint32_t>(d.sizeImage, std::uint32_t(f.payload.size() + 4096));
    if (const char* faults = std::getenv("AAM_FAKE_V4L2_FAULTS")) {
        std::string list = faults;
        std::size_t start = 0;
        while (start <= list.size()) {
            const std::size_t comma = std::min(list.find(',', start), list.size());
            const std::string item = list.substr(start, comma - start);
            if (!item.empty()) {
                Fault f;
                const std::size_t at = item.find('@');
                f.kind = item.substr(0, at);
                if (at != std::string::npos)
                    f.frame = std::atol(item.c_str() + at + 1);
                d.faults.push_back(f);
            }
            start = comma + 1;
        }
    }
}

FakeDevice& device()
{
    static FakeDevice d;
    return d;
}

// The unused fault of this kind for this frame (or for the stream), marked used when `consume`.
bool takeFault(FakeDevice& d, const char* kind, long frame, bool consume = true)
{
    for (Fault& f : d.faults)
        if (!f.used && f.kind == kind && (f.frame == frame || f.frame == -1)) {
            if (consume && f.frame != -1)
                f.used = true;
            return true;
        }
    return false;
}

bool isOurs(int fd)
{
    return fd >= 0 && fd == device().fd;
}

int fail(int err)
{
    errno = err;
    return -1;
}

void fillFormat(const FakeDevice& d, v4l2_format& fmt)
{
    const bool zero = takeFault(const_cast<FakeDevice&>(d), "zero-sizes", -1, false);
    v4l2_pix_format& pix = fmt.fmt.pix;
    std::memset(&pix, 0, sizeof pix);
    pix.width = d.format.width;
    pix.height = d.format.height;
    pix.pixelformat = d.format.fourcc;
    pix.field = V4L2_FIELD_NONE;
    pix.bytesperline = zero ? 0 : d.format.bytesPerLine;
    pix.sizeimage = zero ? 0 : d.sizeImage;
    pix.colorspace = isCompressed(d.format.fourcc) ? V4L2_COLORSPACE_JPEG : V4L2_COLORSPACE_SMPTE170M;
}

void fillBuffer(const FakeDevice& d, std::uint32_t index, v4l2_buffer& buf)
{
    const FakeBuffer& b = d.buffers[index];
    buf.index = index;
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.m.offset = b.offset;
    buf.length = b.length;
    buf.field = V4L2_FIELD_NONE;
    buf.flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | (b.mapped ? V4L2_BUF_FLAG_MAPPED : 0) |
                (b.queued ? V4L2_BUF_FLAG_QUEUED : 0);
}

int dequeue(FakeDevice& d, v4l2_buffer& buf)
{
    if (buf.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || buf.memory != V4L2_MEMORY_MMAP)
        return fail(EINVAL);
    const long n = d.nextFrame;
    if (takeFault(d, "eio", n)) {
        d.deadErrno = ENODEV;
        return fail(EIO);
    }
    if (takeFault(d, "enodev", n)) {
        d.deadErrno = ENODEV;
        return fail(ENODEV);
    }
    if (takeFault(d, "eagain", n) || d.queue.empty() || !d.streaming || takeFault(d, "stall", n, false))
        return fail(EAGAIN);
    const std::uint32_t index = d.queue.front();
    d.queue.pop_front();
    FakeBuffer& b = d.buffers[index];
    b.queued = false;
    const Frame& frame = d.frames[std::size_t(n) % d.frames.size()];
    std::uint32_t used = std::uint32_t(frame.payload.size());
    if (b.mapped)
        std::memcpy(b.mapped, frame.payload.data(), std::min<std::size_t>(used, b.length));
    fillBuffer(d, index, buf);
    if (takeFault(d, "short", n))
        used /= 2;
    if (takeFault(d, "oversize", n))
        used = b.length + 4096;
    if (takeFault(d, "error", n))
        buf.flags |= V4L2_BUF_FLAG_ERROR;
    buf.flags |= V4L2_BUF_FLAG_DONE;
    buf.bytesused = used;
    buf.sequence = std::uint32_t(n);
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    buf.timestamp.tv_sec = now.tv_sec;
    buf.timestamp.tv_usec = now.tv_nsec / 1000;
    ++d.nextFrame;
    return 0;
}

int requestBuffers(FakeDevice& d, v4l2_requestbuffers& req)
{
    if (req.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || req.memory != V4L2_MEMORY_MMAP)
        return fail(EINVAL);
    if (d.streaming)
        return fail(EBUSY);
    d.buffers.clear();
    d.queue.clear();
    if (req.count == 0)
        return 0;
    req.count = std::min<std::uint32_t>(std::max<std::uint32_t>(req.count, 2), 8);
    const std::uint32_t page = std::uint32_t(sysconf(_SC_PAGESIZE));
    const std::uint32_t length = (d.sizeImage + page - 1) / page * page;  // offsets must be page-aligned
    for (std::uint32_t i = 0; i < req.count; ++i)
        d.buffers.push_back({i * length, length, nullptr, false});
    req.capabilities = V4L2_BUF_CAP_SUPPORTS_MMAP;
    return 0;
}

int fakeIoctl(FakeDevice& d, unsigned long request, void* arg)
{
    if (d.deadErrno)
        return fail(d.deadErrno);
    switch (request) {
    case VIDIOC_QUERYCAP: {
        auto& cap = *static_cast<v4l2_capability*>(arg);
        std::memset(&cap, 0, sizeof cap);
        std::snprintf(reinterpret_cast<char*>(cap.driver), sizeof cap.driver, "aam_fake_v4l2");
        std::snprintf(reinterpret_cast<char*>(cap.card), sizeof cap.card, "aam fake camera");
        std::snprintf(reinterpret_cast<char*>(cap.bus_info), sizeof cap.bus_info, "shim:recording");
        cap.version = 0x060100;
        cap.device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
        cap.capabilities = cap.device_caps | V4L2_CAP_DEVICE_CAPS;
        return 0;
    }
    case VIDIOC_ENUM_FMT: {
        auto& desc = *static_cast<v4l2_fmtdesc*>(arg);
        if (desc.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || desc.index > 1)
            return fail(EINVAL);
        if (desc.index == 1) {  // a format aam-capture cannot convert, as real cameras list many
            desc.pixelformat = V4L2_PIX_FMT_SBGGR8;
            desc.flags = 0;
            std::snprintf(reinterpret_cast<char*>(desc.description), sizeof desc.description, "raw Bayer");
            return 0;
        }
        desc.pixelformat = d.format.fourcc;
        desc.flags = isCompressed(d.format.fourcc) ? V4L2_FMT_FLAG_COMPRESSED : 0;
        std::snprintf(reinterpret_cast<char*>(desc.description), sizeof desc.description, "recorded %s",
                      fourccName(d.format.fourcc).c_str());
        return 0;
    }
    case VIDIOC_ENUM_FRAMESIZES: {
        auto& size = *static_cast<v4l2_frmsizeenum*>(arg);
        if (size.index != 0 || size.pixel_format != d.format.fourcc)
            return fail(EINVAL);
        size.type = V4L2_FRMSIZE_TYPE_DISCRETE;
        size.discrete = {d.format.width, d.format.height};
        return 0;
    }
    case VIDIOC_ENUM_FRAMEINTERVALS: {
        auto& ival = *static_cast<v4l2_frmivalenum*>(arg);
        if (ival.index != 0 || ival.pixel_format != d.format.fourcc || ival.width != d.format.width ||
            ival.height != d.format.height)
            return fail(EINVAL);
        ival.type = V4L2_FRMIVAL_TYPE_DISCRETE;
        ival.discrete = {1, 30};
        return 0;
    }
    case VIDIOC_G_FMT:
    case VIDIOC_S_FMT:
    case VIDIOC_TRY_FMT: {
        auto& fmt = *static_cast<v4l2_format*>(arg);
        if (fmt.type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
            return fail(EINVAL);
        if (request == VIDIOC_S_FMT && !d.buffers.empty())
            return fail(EBUSY);
        fillFormat(d, fmt);
        return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
        auto& parm = *static_cast<v4l2_streamparm*>(arg);
        if (parm.type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
            return fail(EINVAL);
        std::memset(&parm.parm, 0, sizeof parm.parm);
        parm.parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
        parm.parm.capture.timeperframe = {1, d.fps};
        return 0;
    }
    case VIDIOC_REQBUFS:
        return requestBuffers(d, *static_cast<v4l2_requestbuffers*>(arg));
    case VIDIOC_QUERYBUF: {
        auto& buf = *static_cast<v4l2_buffer*>(arg);
        if (buf.index >= d.buffers.size())
            return fail(EINVAL);
        fillBuffer(d, buf.index, buf);
        return 0;
    }
    case VIDIOC_QBUF: {
        auto& buf = *static_cast<v4l2_buffer*>(arg);
        if (buf.index >= d.buffers.size() || d.buffers[buf.index].queued || buf.memory != V4L2_MEMORY_MMAP)
            return fail(EINVAL);
        d.buffers[buf.index].queued = true;
        d.queue.push_back(buf.index);
        return 0;
    }
    case VIDIOC_DQBUF:
        return dequeue(d, *static_cast<v4l2_buffer*>(arg));
    case VIDIOC_STREAMON:
        if (d.buffers.empty())
            return fail(EINVAL);
        d.streaming = true;
        return 0;
    case VIDIOC_STREAMOFF:
        d.streaming = false;
        d.queue.clear();
        for (FakeBuffer& b : d.buffers)
            b.queued = false;
        return 0;
    default:
        return fail(ENOTTY);
    }
}

int fakePoll(FakeDevice& d, pollfd* fds, nfds_t count, int timeout)
{
    pollfd* ours = nullptr;
    for (nfds_t i = 0; i < count; ++i) {
        fds[i].revents = 0;
        if (fds[i].fd == d.fd)
            ours = &fds[i];
    }
    const long n = d.nextFrame;
    if (d.deadErrno) {
        ours->revents = POLLERR;
        return 1;
    }
    if (takeFault(d, "eintr", n))
        return fail(EINTR);
    if (takeFault(d, "eio", n, false) || takeFault(d, "enodev", n, false)) {
        ours->revents = POLLIN | POLLERR;
        return 1;
    }
    if (!d.streaming) {
        ours->revents = POLLERR;
        return 1;
    }
    if (d.queue.empty() || takeFault(d, "stall", n, false)) {
        if (timeout != 0)
            usleep(useconds_t(timeout < 0 ? 1000000 : timeout) * 1000u);
        return 0;
    }
    ours->revents = POLLIN | POLLRDNORM;
    return 1;
}

int openCommon(const char* path, int flags, mode_t mode, int (*real)(const char*, int, ...))
{
    std::lock_guard guard(lock());
    const char* fake = fakePath();
    if (fake && path && std::strcmp(fake, path) == 0) {
        FakeDevice& d = device();
        if (!d.loaded)
            loadRecording(d);
        if (d.path.empty())
            return fail(EIO);  // the recording could not be loaded (said on stderr)
        if (d.fd >= 0)
            return fail(EBUSY);  // one opener at a time keeps the fake simple
        d.fd = real("/dev/null", O_RDWR | (flags & O_CLOEXEC));
        d.nextFrame = 0;
        d.streaming = false;
        d.buffers.clear();
        d.queue.clear();
        return d.fd;
    }
    const int fd = real(path, flags, mode);
    FullDisk& disk = fullDisk();
    if (fd >= 0 && disk.dir && path && std::strncmp(path, disk.dir, std::strlen(disk.dir)) == 0)
        disk.fds.insert(fd);
    return fd;
}

mode_t modeArgument(int flags, va_list args)
{
    return (flags & (O_CREAT | O_TMPFILE)) ? mode_t(va_arg(args, int)) : 0;
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) int open(const char* path, int flags, ...)
{
    va_list args;
    va_start(args, flags);
    const mode_t mode = modeArgument(flags, args);
    va_end(args);
    static auto real = realFunction<int (*)(const char*, int, ...)>("open");
    return openCommon(path, flags, mode, real);
}

__attribute__((visibility("default"))) int open64(const char* path, int flags, ...)
{
    va_list args;
    va_start(args, flags);
    const mode_t mode = modeArgument(flags, args);
    va_end(args);
    static auto real = realFunction<int (*)(const char*, int, ...)>("open64");
    return openCommon(path, flags, mode, real);
}

__attribute__((visibility("default"))) int __open_2(const char* path, int flags)
{
    static auto real = realFunction<int (*)(const char*, int, ...)>("open");
    return openCommon(path, flags, 0, real);
}

__attribute__((visibility("default"))) int __open64_2(const char* path, int flags)
{
    static auto real = realFunction<int (*)(const char*, int, ...)>("open64");
    return openCommon(path, flags, 0, real);
}

__attribute__((visibility("default"))) int close(int fd)
{
    static auto real = realFunction<int (*)(int)>("close");
    {
        std::lock_guard guard(lock());
        FakeDevice& d = device();
        fullDisk().fds.erase(fd);
        if (isOurs(fd)) {
            d.fd = -1;
            d.streaming = false;
            d.deadErrno = 0;
        }
    }
    return real(fd);
}

__attribute__((visibility("default"))) int ioctl(int fd, unsigned long request, ...)
{
    va_list args;
    va_start(args, request);
    void* arg = va_arg(args, void*);
    va_end(args);
    static auto real = realFunction<int (*)(int, unsigned long, void*)>("ioctl");
    std::lock_guard guard(lock());
    if (isOurs(fd))
        return fakeIoctl(device(), request, arg);
    return real(fd, request, arg);
}

__attribute__((visibility("default"))) void* mmap(void* address, size_t length, int prot, int flags, int fd, off_t offset)
{
    static auto real = realFunction<void* (*)(void*, size_t, int, int, int, off_t)>("mmap");
    std::lock_guard guard(lock());
    if (!isOurs(fd))
        return real(address, length, prot, flags, fd, offset);
    for (FakeBuffer& b : device().buffers)
        if (off_t(b.offset) == offset && length <= b.length && !b.mapped) {
            b.mapped = real(nullptr, length, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
            return b.mapped;
        }
    errno = EINVAL;
    return MAP_FAILED;
}

__attribute__((visibility("default"))) void* mmap64(void* address, size_t length, int prot, int flags, int fd, off_t offset)
{
    return mmap(address, length, prot, flags, fd, offset);
}

__attribute__((visibility("default"))) int munmap(void* address, size_t length)
{
    static auto real = realFunction<int (*)(void*, size_t)>("munmap");
    {
        std::lock_guard guard(lock());
        for (FakeBuffer& b : device().buffers)
            if (b.mapped == address)
                b.mapped = nullptr;
    }
    return real(address, length);
}

__attribute__((visibility("default"))) int poll(pollfd* fds, nfds_t count, int timeout)
{
    static auto real = realFunction<int (*)(pollfd*, nfds_t, int)>("poll");
    {
        std::lock_guard guard(lock());
        FakeDevice& d = device();
        for (nfds_t i = 0; i < count; ++i)
            if (isOurs(fds[i].fd))
                return fakePoll(d, fds, count, timeout);
    }
    return real(fds, count, timeout);
}

__attribute__((visibility("default"))) ssize_t write(int fd, const void* data, size_t size)
{
    static auto real = realFunction<ssize_t (*)(int, const void*, size_t)>("write");
    {
        std::lock_guard guard(lock());
        FullDisk& disk = fullDisk();
        if (disk.fds.count(fd)) {
            if (disk.left <= 0) {
                errno = ENOSPC;
                return -1;
            }
            size = std::min<size_t>(size, size_t(disk.left));  // a short write, then ENOSPC
            disk.left -= (long long)size;
        }
    }
    return real(fd, data, size);
}

}  // extern "C"
