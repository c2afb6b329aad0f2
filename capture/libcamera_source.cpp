#include "libcamera_source.h"

#include "log.h"

#include <libcamera/libcamera.h>

#include <sys/mman.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>

namespace aam::capture {

namespace {

using namespace std::chrono_literals;

// libcamera names formats by DRM fourcc; they equal the V4L2 codes except for grey (R8) and the
// 24-bit RGBs, whose DRM names give the order of a little-endian word: libcamera's BGR888 is
// the bytes R, G, B (V4L2's RGB24), its RGB888 the bytes B, G, R (BGR24). vimc delivers only these.
std::optional<libcamera::PixelFormat> toLibcamera(std::uint32_t fourcc)
{
    switch (fourcc) {
    case kFourccYuyv: return libcamera::formats::YUYV;
    case kFourccNv12: return libcamera::formats::NV12;
    case kFourccGrey: return libcamera::formats::R8;
    case kFourccMjpeg:
    case kFourccJpeg: return libcamera::formats::MJPEG;
    case kFourccRgb24: return libcamera::formats::BGR888;
    case kFourccBgr24: return libcamera::formats::RGB888;
    default: return std::nullopt;
    }
}

std::uint32_t fromLibcamera(const libcamera::PixelFormat& format)
{
    if (format == libcamera::formats::YUYV)
        return kFourccYuyv;
    if (format == libcamera::formats::NV12)
        return kFourccNv12;
    if (format == libcamera::formats::R8)
        return kFourccGrey;
    if (format == libcamera::formats::MJPEG)
        return kFourccMjpeg;
    if (format == libcamera::formats::BGR888)
        return kFourccRgb24;
    if (format == libcamera::formats::RGB888)
        return kFourccBgr24;
    return 0;
}

std::shared_ptr<libcamera::Camera> findCamera(libcamera::CameraManager& manager, const std::string& wanted)
{
    const auto cameras = manager.cameras();
    for (std::size_t i = 0; i < cameras.size(); ++i)
        if (std::to_string(i) == wanted || cameras[i]->id() == wanted)
            return cameras[i];
    return nullptr;
}

class LibcameraSource : public FrameSource {
public:
    explicit LibcameraSource(int timeoutMs) : timeoutMs_(timeoutMs) {}
    ~LibcameraSource() override { release(); }

    const FrameFormat& format() const override { return format_; }
    const std::string& name() const override { return name_; }
    // The rate asked as FrameDurationLimits; 0 (unknown: aam-track measures it from the frames'
    // timestamps) when none was asked or the camera has no such control.
    double frameRate() const override
    {
        return fps_ > 0 && camera_->controls().count(&libcamera::controls::FrameDurationLimits) ? fps_ : 0;
    }

    Status configure(const LibcameraRequest& request)
    {
        manager_ = std::make_unique<libcamera::CameraManager>();
        if (int e = manager_->start(); e < 0)
            return Status::error(withErrno("libcamera: camera manager failed to start", -e), -e);
        if (manager_->cameras().empty())
            return Status::error("libcamera: no cameras found");
        camera_ = findCamera(*manager_, request.camera);
        if (!camera_)
            return Status::error("libcamera: no camera '" + request.camera + "' (" +
                                 std::to_string(manager_->cameras().size()) + " found; `aam-capture --list` names them)");
        name_ = "libcamera camera " + camera_->id();
        if (camera_->acquire() < 0)
            return Status::error(name_ + ": busy (another program holds it)", EBUSY);
        acquired_ = true;
        const auto role = request.still ? libcamera::StreamRole::StillCapture : libcamera::StreamRole::Viewfinder;
        config_ = camera_->generateConfiguration({role});
        if (!config_ || config_->empty())
            return Status::error(name_ + ": cannot generate a stream configuration");
        libcamera::StreamConfiguration& stream = config_->at(0);
        if (request.fourcc != 0) {
            const auto wanted = toLibcamera(request.fourcc);
            if (!wanted)
                return Status::error(name_ + ": format " + fourccName(request.fourcc) + " has no libcamera equivalent");
            stream.pixelFormat = *wanted;
        }
        if (request.width != 0 && request.height != 0)
            stream.size = libcamera::Size(request.width, request.height);
        const std::string asked = stream.toString();
        const auto validation = config_->validate();
        if (validation == libcamera::CameraConfiguration::Invalid)
            return Status::error(name_ + ": configuration " + asked + " is invalid");
        if (validation == libcamera::CameraConfiguration::Adjusted)
            log::warning(name_ + ": camera adjusted " + asked + " to " + stream.toString());
        if (int e = camera_->configure(config_.get()); e < 0)
            return Status::error(withErrno(name_ + ": configure failed", -e), -e);
        format_.fourcc = fromLibcamera(stream.pixelFormat);
        if (format_.fourcc == 0)
            return Status::error(name_ + ": camera delivers " + stream.pixelFormat.toString() +
                                 ", which aam-capture cannot convert");
        format_.width = stream.size.width;
        format_.height = stream.size.height;
        format_.bytesPerLine = isCompressed(format_.fourcc) ? 0 : stream.stride;
        if (Status s = validate(format_, name_); !s.isOk())
            return s;
        stream_ = stream.stream();
        fps_ = request.fps;
        return allocate();
    }

    Status start() override
    {
        camera_->requestCompleted.connect(this, &LibcameraSource::onRequestCompleted);
        // Unplugging is seen two ways: libcamera's hotplug (udev's remove event) disconnects the
        // camera (libcamera 0.0.3 does so for UVC cameras only), or the kernel refuses the next
        // buffer and the request comes back cancelled (vimc, seen in the qemu test). Either
        // wakes next() at once instead of after --timeout.
        camera_->disconnected.connect(this, &LibcameraSource::onDisconnected);
        // A frame rate is a fixed frame duration: FrameDurationLimits {d, d} in microseconds, as
        // rpicam-apps asks for --framerate. Cameras without the control keep their own rate.
        libcamera::ControlList controls(libcamera::controls::controls);
        if (fps_ > 0) {
            if (camera_->controls().count(&libcamera::controls::FrameDurationLimits)) {
                const std::int64_t us = std::int64_t(1e6 / fps_ + 0.5);
                controls.set(libcamera::controls::FrameDurationLimits, {us, us});
            } else {
                log::warning(name_ + ": the camera has no frame duration control; --fps is ignored");
            }
        }
        if (int e = camera_->start(&controls); e < 0)
            return Status::error(withErrno(name_ + ": start failed", -e), -e);
        started_ = true;
        for (auto& request : requests_)
            if (int e = camera_->queueRequest(request.get()); e < 0)
                return Status::error(withErrno(name_ + ": queueing a request failed", -e), -e);
        return Status::ok();
    }

    Status next(Frame& frame) override
    {
        for (;;) {
            libcamera::Request* request = nullptr;
            {
                std::unique_lock lock(mutex_);
                const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeoutMs_);
                while (completed_.empty()) {
                    if (stopRequested())
                        return Status::interrupted();
                    if (disconnected_)
                        return vanished("libcamera says it was disconnected");
                    if (cond_.wait_until(lock, std::min(deadline, std::chrono::steady_clock::now() + 100ms)) ==
                            std::cv_status::timeout &&
                        std::chrono::steady_clock::now() >= deadline)
                        return Status::error(name_ + ": no frame within " + std::to_string(timeoutMs_) + " ms", ETIMEDOUT);
                }
                request = completed_.front();
                completed_.pop_front();
            }
            // libcamera cancels a request it cannot hand to the kernel (the device is gone: ENODEV
            // on VIDIOC_QBUF) and, only at stop(), the ones still queued; this source stops
            // after next() has returned, so a cancelled request here means the camera went away.
            if (request->status() == libcamera::Request::RequestCancelled)
                return vanished("its requests come back cancelled: unplugged, or its driver failed");
            const bool got = copyOut(request, frame);
            request->reuse(libcamera::Request::ReuseBuffers);
            if (int e = camera_->queueRequest(request); e < 0) {
                if (e == -ENODEV)  // what libcamera gives once the camera is disconnected
                    return vanished(withErrno("requeueing a request", -e));
                return Status::error(withErrno(name_ + ": requeueing a request failed", -e), -e);
            }
            if (got) {
                ++delivered_;
                return Status::ok();
            }
        }
    }

    void stop() override
    {
        if (started_) {
            camera_->stop();
            camera_->requestCompleted.disconnect(this, &LibcameraSource::onRequestCompleted);
            camera_->disconnected.disconnect(this, &LibcameraSource::onDisconnected);
            started_ = false;
        }
    }

private:
    Status allocate()
    {
        allocator_ = std::make_unique<libcamera::FrameBufferAllocator>(camera_);
        if (allocator_->allocate(stream_) < 0)
            return Status::error(name_ + ": cannot allocate frame buffers");
        for (const auto& buffer : allocator_->buffers(stream_)) {
            auto request = camera_->createRequest();
            if (!request || request->addBuffer(stream_, buffer.get()) < 0)
                return Status::error(name_ + ": cannot create a capture request");
            for (const auto& plane : buffer->planes()) {
                const int fd = plane.fd.get();
                if (mappings_.count(fd))
                    continue;
                std::size_t length = 0;  // planes may share one dmabuf: map the whole of it once
                for (const auto& other : buffer->planes())
                    if (other.fd.get() == fd)
                        length = std::max<std::size_t>(length, other.offset + other.length);
                void* address = ::mmap(nullptr, length, PROT_READ, MAP_SHARED, fd, 0);
                if (address == MAP_FAILED)
                    return Status::error(withErrno(name_ + ": mmap of a frame buffer failed", errno), errno);
                mappings_[fd] = {static_cast<std::uint8_t*>(address), length};
            }
            requests_.push_back(std::move(request));
        }
        return Status::ok();
    }

    // Runs in libcamera's thread: hand the request over to next().
    void onRequestCompleted(libcamera::Request* request)
    {
        {
            std::lock_guard lock(mutex_);
            completed_.push_back(request);
        }
        cond_.notify_one();
    }

    // Runs in libcamera's thread when its hotplug handling removes the camera.
    void onDisconnected()
    {
        {
            std::lock_guard lock(mutex_);
            disconnected_ = true;
        }
        cond_.notify_one();
    }

    // The same words as the V4L2 source's, so a user (and a test) sees one message for both.
    Status vanished(const std::string& how) const
    {
        return Status::error(name_ + ": camera vanished while streaming (" + how + ") after " +
                                 std::to_string(delivered_) + " frames",
                             ENODEV);
    }

    bool copyOut(libcamera::Request* request, Frame& frame)
    {
        libcamera::FrameBuffer* buffer = request->findBuffer(stream_);
        if (!buffer || buffer->metadata().status != libcamera::FrameMetadata::FrameSuccess) {
            log::warning(name_ + ": dropped a frame the camera marked as failed");
            return false;
        }
        const auto& metadata = buffer->metadata();
        frame.payload.clear();
        const auto planes = buffer->planes();
        for (std::size_t i = 0; i < planes.size(); ++i) {
            const Mapping& map = mappings_[planes[i].fd.get()];
            const std::size_t used = i < metadata.planes().size() ? metadata.planes()[i].bytesused : planes[i].length;
            if (planes[i].offset + used > map.length) {
                log::warning(name_ + ": dropped a frame whose plane lies outside its buffer");
                return false;
            }
            const std::uint8_t* start = map.address + planes[i].offset;
            frame.payload.insert(frame.payload.end(), start, start + used);
        }
        if (!isCompressed(format_.fourcc))
            frame.payload.resize(uncompressedFrameBytes(format_));
        frame.sequence = metadata.sequence;
        frame.timestampNs = metadata.timestamp;
        return true;
    }

    void release()
    {
        stop();
        for (const auto& [fd, map] : mappings_)
            ::munmap(map.address, map.length);
        mappings_.clear();
        requests_.clear();
        if (allocator_ && stream_)
            allocator_->free(stream_);
        allocator_.reset();
        if (acquired_)
            camera_->release();
        acquired_ = false;
        camera_.reset();
        if (manager_)
            manager_->stop();
        manager_.reset();
    }

    struct Mapping {
        std::uint8_t* address = nullptr;
        std::size_t length = 0;
    };

    int timeoutMs_;
    std::string name_ = "libcamera";
    FrameFormat format_;
    std::unique_ptr<libcamera::CameraManager> manager_;
    std::shared_ptr<libcamera::Camera> camera_;
    std::unique_ptr<libcamera::CameraConfiguration> config_;
    std::unique_ptr<libcamera::FrameBufferAllocator> allocator_;
    libcamera::Stream* stream_ = nullptr;
    std::vector<std::unique_ptr<libcamera::Request>> requests_;
    std::map<int, Mapping> mappings_;
    std::mutex mutex_;
    std::condition_variable cond_;
    std::deque<libcamera::Request*> completed_;
    bool acquired_ = false, started_ = false;
    bool disconnected_ = false;  // guarded by mutex_
    std::uint64_t delivered_ = 0;
    double fps_ = 0;
};

}  // namespace

Status listLibcameraCameras(std::vector<LibcameraInfo>& cameras)
{
    cameras.clear();
    libcamera::CameraManager manager;
    if (int e = manager.start(); e < 0)
        return Status::error(withErrno("libcamera: camera manager failed to start", -e), -e);
    for (const auto& camera : manager.cameras()) {
        LibcameraInfo info;
        info.id = camera->id();
        if (auto model = camera->properties().get(libcamera::properties::Model))
            info.model = *model;
        cameras.push_back(info);
    }
    manager.stop();
    return Status::ok();
}

Status openLibcamera(const LibcameraRequest& request, std::unique_ptr<FrameSource>& source)
{
    if (request.timeoutMs <= 0)
        return Status::error("timeout must be positive, got " + std::to_string(request.timeoutMs) + " ms");
    auto camera = std::make_unique<LibcameraSource>(request.timeoutMs);
    if (Status s = camera->configure(request); !s.isOk())
        return s;
    source = std::move(camera);
    return Status::ok();
}

}  // namespace aam::capture
