#include "drm_display.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

#ifdef AAM_PLAYER_HAVE_DRM
#include <drm_fourcc.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/mman.h>
#include <unistd.h>
#include <xf86drm.h>
#include <xf86drmMode.h>
#endif

namespace aam::player {

DrmDisplay::DrmDisplay() = default;
DrmDisplay::~DrmDisplay() { close(); }

PixelFormat DrmDisplay::preferredFormat() const
{
    PixelFormat format = PixelFormat::Rgb888;
    if (layout_.rotation == 0)
        matchingFrameFormat(layout_, &format);
    return format;
}

#ifndef AAM_PLAYER_HAVE_DRM

bool DrmDisplay::available() { return false; }
void DrmDisplay::close() {}
int DrmDisplay::open(const DrmSettings& s, Diagnostic& diag)
{
    return diag.failAt(-ENOTSUP, s.path, 0, "this aam-play was built without libdrm (DRM/KMS output)");
}
int DrmDisplay::present(const Frame&, Diagnostic& diag) { return diag.fail(-ENOTSUP, "no DRM support"); }
int DrmDisplay::clear(Rgb, Diagnostic& diag) { return diag.fail(-ENOTSUP, "no DRM support"); }
int DrmDisplay::waitForFlip(int) { return -ENOTSUP; }
int DrmDisplay::show(int, Diagnostic& diag) { return diag.fail(-ENOTSUP, "no DRM support"); }

#else

static_assert(sizeof(drmModeModeInfo) <= 128, "mode_ buffer too small");

bool DrmDisplay::available() { return true; }

namespace {

std::string nameOf(const drmModeConnector* c)
{
    const char* type = drmModeGetConnectorTypeName(c->connector_type);
    char name[64];
    std::snprintf(name, sizeof name, "%s-%u", type ? type : "Unknown", c->connector_type_id);
    return name;
}

void onPageFlip(int, unsigned, unsigned, unsigned, void* data)
{
    *static_cast<bool*>(data) = false;
}

// A CRTC that can drive the connector: its current encoder's, else any possible one.
uint32_t findCrtc(int fd, const drmModeRes* res, const drmModeConnector* conn)
{
    if (conn->encoder_id) {
        if (drmModeEncoder* enc = drmModeGetEncoder(fd, conn->encoder_id)) {
            uint32_t crtc = enc->crtc_id;
            drmModeFreeEncoder(enc);
            if (crtc)
                return crtc;
        }
    }
    for (int e = 0; e < conn->count_encoders; ++e) {
        drmModeEncoder* enc = drmModeGetEncoder(fd, conn->encoders[e]);
        if (!enc)
            continue;
        for (int c = 0; c < res->count_crtcs; ++c) {
            if (enc->possible_crtcs & (1u << c)) {
                drmModeFreeEncoder(enc);
                return res->crtcs[c];
            }
        }
        drmModeFreeEncoder(enc);
    }
    return 0;
}

}  // namespace

void DrmDisplay::close()
{
    if (fd_ < 0)
        return;
    if (flipPending_)
        waitForFlip(200);
    if (savedCrtc_) {
        auto* crtc = static_cast<drmModeCrtc*>(savedCrtc_);
        if (crtc->buffer_id)
            drmModeSetCrtc(fd_, crtc->crtc_id, crtc->buffer_id, crtc->x, crtc->y, &connectorId_, 1, &crtc->mode);
        drmModeFreeCrtc(crtc);
        savedCrtc_ = nullptr;
    }
    for (Buffer& b : buffers_) {
        if (b.map)
            munmap(b.map, b.size);
        if (b.fbId)
            drmModeRmFB(fd_, b.fbId);
        if (b.handle) {
            drm_mode_destroy_dumb destroy{};
            destroy.handle = b.handle;
            drmIoctl(fd_, DRM_IOCTL_MODE_DESTROY_DUMB, &destroy);
        }
        b = Buffer{};
    }
    ::close(fd_);
    fd_ = -1;
}

int DrmDisplay::open(const DrmSettings& s, Diagnostic& diag)
{
    close();
    fd_ = ::open(s.path, O_RDWR | O_CLOEXEC);
    if (fd_ < 0)
        return diag.failAt(-errno, s.path, 0, "cannot open DRM device: %s", std::strerror(errno));
    // Anything else (a framebuffer, a file) fails every DRM ioctl; say what it is not.
    if (drmVersionPtr version = drmGetVersion(fd_)) {
        drmFreeVersion(version);
    } else {
        close();
        return diag.failAt(-ENOTTY, s.path, 0, "is not a DRM device (/dev/dri/cardN; a framebuffer /dev/fbN is fbdev:PATH)");
    }
    uint64_t dumb = 0;
    if (drmGetCap(fd_, DRM_CAP_DUMB_BUFFER, &dumb) < 0 || !dumb) {
        close();
        return diag.failAt(-ENOTSUP, s.path, 0, "driver has no dumb buffers");
    }
    drmModeRes* res = drmModeGetResources(fd_);
    if (!res) {
        int e = errno;
        close();
        return diag.failAt(-e, s.path, 0, "not a KMS device (drmModeGetResources: %s)", std::strerror(e));
    }
    drmModeConnector* chosen = nullptr;
    std::string seen;
    for (int i = 0; i < res->count_connectors && !chosen; ++i) {
        drmModeConnector* c = drmModeGetConnector(fd_, res->connectors[i]);
        if (!c)
            continue;
        std::string name = nameOf(c);
        seen += (seen.empty() ? "" : ", ") + name + (c->connection == DRM_MODE_CONNECTED ? "" : " (not connected)");
        bool wanted = s.connector[0] ? name == s.connector : c->connection == DRM_MODE_CONNECTED;
        if (wanted && c->count_modes > 0) {
            chosen = c;
            connectorName_ = name;
        } else {
            drmModeFreeConnector(c);
        }
    }
    if (!chosen) {
        drmModeFreeResources(res);
        close();
        return diag.failAt(-ENODEV, s.path, 0, "no %s%s connector with modes (connectors: %s)",
                           s.connector[0] ? "connector " : "connected", s.connector, seen.c_str());
    }
    const drmModeModeInfo* mode = nullptr;
    for (int m = 0; m < chosen->count_modes; ++m) {
        const drmModeModeInfo& mi = chosen->modes[m];
        bool match = s.width > 0 ? (mi.hdisplay == s.width && mi.vdisplay == s.height)
                                 : (mi.type & DRM_MODE_TYPE_PREFERRED) != 0;
        if (match) {
            mode = &mi;
            break;
        }
    }
    if (!mode && s.width == 0)
        mode = &chosen->modes[0];
    if (!mode) {
        drmModeFreeConnector(chosen);
        drmModeFreeResources(res);
        close();
        return diag.failAt(-EINVAL, s.path, 0, "connector %s has no %dx%d mode", connectorName_.c_str(), s.width,
                           s.height);
    }
    std::memcpy(mode_, mode, sizeof *mode);
    connectorId_ = chosen->connector_id;
    crtcId_ = findCrtc(fd_, res, chosen);
    drmModeFreeConnector(chosen);
    drmModeFreeResources(res);
    if (!crtcId_) {
        close();
        return diag.failAt(-ENODEV, s.path, 0, "no CRTC can drive connector %s", connectorName_.c_str());
    }
    const auto* mi = reinterpret_cast<const drmModeModeInfo*>(mode_);
    layout_ = xrgb8888Layout(mi->hdisplay, mi->vdisplay);
    layout_.byteSwap = s.byteSwap;
    layout_.rotation = s.rotation;

    for (Buffer& b : buffers_) {
        drm_mode_create_dumb create{};
        create.width = mi->hdisplay;
        create.height = mi->vdisplay;
        create.bpp = 32;
        if (drmIoctl(fd_, DRM_IOCTL_MODE_CREATE_DUMB, &create) < 0) {
            int e = errno;
            close();
            return diag.failAt(-e, s.path, 0, "cannot create a dumb buffer: %s", std::strerror(e));
        }
        b.handle = create.handle;
        b.size = create.size;
        layout_.lineLength = int(create.pitch);
        uint32_t handles[4] = {b.handle}, pitches[4] = {create.pitch}, offsets[4] = {0};
        if (drmModeAddFB2(fd_, create.width, create.height, DRM_FORMAT_XRGB8888, handles, pitches, offsets, &b.fbId,
                          0) < 0) {
            int e = errno;
            close();
            return diag.failAt(-e, s.path, 0, "cannot add a framebuffer: %s", std::strerror(e));
        }
        drm_mode_map_dumb map{};
        map.handle = b.handle;
        if (drmIoctl(fd_, DRM_IOCTL_MODE_MAP_DUMB, &map) < 0) {
            int e = errno;
            close();
            return diag.failAt(-e, s.path, 0, "cannot map a dumb buffer: %s", std::strerror(e));
        }
        void* p = mmap(nullptr, b.size, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, off_t(map.offset));
        if (p == MAP_FAILED) {
            int e = errno;
            close();
            return diag.failAt(-e, s.path, 0, "cannot map a dumb buffer: %s", std::strerror(e));
        }
        b.map = static_cast<uint8_t*>(p);
        fillScreen(layout_, b.map, {0, 0, 0});
    }
    if (int v = validateLayout(layout_, diag); v < 0) {
        close();
        return v;
    }
    savedCrtc_ = drmModeGetCrtc(fd_, crtcId_);
    if (drmModeSetCrtc(fd_, crtcId_, buffers_[0].fbId, 0, 0, &connectorId_, 1,
                       reinterpret_cast<drmModeModeInfo*>(mode_)) < 0) {
        int e = errno;
        close();
        return diag.failAt(-e, s.path, 0, "cannot set mode %dx%d on %s: %s", layout_.width, layout_.height,
                           connectorName_.c_str(), std::strerror(e));
    }
    front_ = 0;
    pageFlips_ = true;
    return 0;
}

int DrmDisplay::waitForFlip(int timeoutMs)
{
    drmEventContext events{};
    events.version = 2;
    events.page_flip_handler = onPageFlip;
    while (flipPending_) {
        pollfd p{fd_, POLLIN, 0};
        int r = ::poll(&p, 1, timeoutMs);
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0) {
            flipPending_ = false;  // give up waiting; the next flip reports the real state
            return r == 0 ? -ETIMEDOUT : -errno;
        }
        // drmHandleEvent reads into a buffer on its stack and calls back: no allocation.
        events.page_flip_handler = onPageFlip;
        if (drmHandleEvent(fd_, &events) < 0)
            return -errno;
    }
    return 0;
}

int DrmDisplay::show(int buffer, Diagnostic& diag)
{
    // The whole frame is damaged (the player renders every pixel each frame).
    drmModeClip clip{0, 0, uint16_t(layout_.width), uint16_t(layout_.height)};
    int dirty = drmModeDirtyFB(fd_, buffers_[buffer].fbId, &clip, 1);
    if (dirty < 0 && dirty != -ENOSYS && dirty != -EINVAL && dirty != -ENOTSUP)
        return diag.fail(dirty, "DRM dirty framebuffer: %s", std::strerror(-dirty));
    if (!pageFlips_)
        return 0;
    if (drmModePageFlip(fd_, crtcId_, buffers_[buffer].fbId, DRM_MODE_PAGE_FLIP_EVENT, &flipPending_) < 0) {
        int e = errno;
        if (e == EINVAL || e == ENOSYS || e == EOPNOTSUPP) {
            // No page flips: show this buffer once and draw into it from now on.
            pageFlips_ = false;
            if (drmModeSetCrtc(fd_, crtcId_, buffers_[buffer].fbId, 0, 0, &connectorId_, 1,
                               reinterpret_cast<drmModeModeInfo*>(mode_)) < 0)
                return diag.fail(-errno, "DRM set CRTC: %s", std::strerror(errno));
            front_ = buffer;
            return 0;
        }
        if (e == EBUSY)  // the previous flip has still not landed: this frame is not shown
            return 0;
        return diag.fail(-e, "DRM page flip on %s: %s", connectorName_.c_str(), std::strerror(e));
    }
    flipPending_ = true;
    front_ = buffer;
    return 0;
}

int DrmDisplay::present(const Frame& frame, Diagnostic& diag)
{
    if (fd_ < 0)
        return diag.fail(-EBADF, "DRM display is not open");
    if (flipPending_)
        waitForFlip(100);
    int target = pageFlips_ ? 1 - front_ : front_;
    if (blitToScreen(frame, layout_, buffers_[target].map) < 0)
        return diag.fail(-EINVAL, "frame %dx%d does not fit the display's %dx%d", frame.width, frame.height,
                         frameWidth(), frameHeight());
    return show(target, diag);
}

int DrmDisplay::clear(Rgb colour, Diagnostic& diag)
{
    if (fd_ < 0)
        return diag.fail(-EBADF, "DRM display is not open");
    if (flipPending_)
        waitForFlip(100);
    int target = pageFlips_ ? 1 - front_ : front_;
    fillScreen(layout_, buffers_[target].map, colour);
    int r = show(target, diag);
    if (flipPending_)
        waitForFlip(100);
    return r;
}

#endif

}  // namespace aam::player
