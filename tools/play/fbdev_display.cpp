#include "fbdev_display.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <linux/fb.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include "retry_ioctl.h"

#include <sys/stat.h>
#include <unistd.h>

namespace aam::player {

namespace {

using aam::output::retryIoctl;  // a signal during an ioctl is not a failure

ChannelField fieldOf(const fb_bitfield& f)
{
    return {uint8_t(f.offset), uint8_t(f.length)};
}

}  // namespace

FbdevDisplay::~FbdevDisplay() { close(); }

void FbdevDisplay::close()
{
    if (map_)
        ::munmap(map_, mapSize_);
    if (fd_ >= 0)
        ::close(fd_);
    map_ = nullptr;
    fd_ = -1;
}

int FbdevDisplay::open(const FbdevSettings& s, Diagnostic& diag)
{
    close();
    std::snprintf(path_, sizeof path_, "%s", s.path);
    int fd = ::open(s.path, O_RDWR | O_CLOEXEC | (s.haveFileLayout ? O_CREAT : 0), 0644);
    if (fd < 0)
        return diag.failAt(-errno, s.path, 0, "cannot open framebuffer: %s", std::strerror(errno));

    ScreenLayout layout;
    fb_var_screeninfo var{};
    fb_fix_screeninfo fix{};
    int r = retryIoctl(fd, FBIOGET_VSCREENINFO, &var);
    if (r == 0)
        r = retryIoctl(fd, FBIOGET_FSCREENINFO, &fix);
    bool device = r == 0;
    if (device) {
        layout.width = int(var.xres);
        layout.height = int(var.yres);
        layout.bitsPerPixel = int(var.bits_per_pixel);
        layout.lineLength = int(fix.line_length);
        layout.red = fieldOf(var.red);
        layout.green = fieldOf(var.green);
        layout.blue = fieldOf(var.blue);
        if (fix.type != FB_TYPE_PACKED_PIXELS || fix.visual != FB_VISUAL_TRUECOLOR) {
            ::close(fd);
            return diag.failAt(-ENOTSUP, s.path, 0,
                               "framebuffer type %u visual %u: only packed true-colour pixels are supported",
                               fix.type, fix.visual);
        }
    } else if (s.haveFileLayout) {
        layout = s.fileLayout;
    } else {
        ::close(fd);
        return diag.failAt(-ENOTTY, s.path, 0,
                           "not a framebuffer device (FBIOGET_VSCREENINFO: %s); give fb-mode to use a file",
                           std::strerror(-r));
    }
    layout.byteSwap = s.byteSwap;
    layout.rotation = s.rotation;
    if (int v = validateLayout(layout, diag); v < 0) {
        ::close(fd);
        char why[sizeof diag.text];
        std::snprintf(why, sizeof why, "%s", diag.text);
        return diag.failAt(v, s.path, 0, "%s", why);
    }

    size_t needed = size_t(layout.lineLength) * size_t(layout.height);
    if (device && fix.smem_len < needed) {
        ::close(fd);
        return diag.failAt(-EINVAL, s.path, 0, "framebuffer memory %u bytes is smaller than one screen (%zu)",
                           fix.smem_len, needed);
    }
    if (!device) {
        struct stat st{};
        if (::fstat(fd, &st) == 0 && size_t(st.st_size) < needed && ::ftruncate(fd, off_t(needed)) < 0) {
            int e = errno;
            ::close(fd);
            return diag.failAt(-e, s.path, 0, "cannot size the fake framebuffer file: %s", std::strerror(e));
        }
    }
    void* map = ::mmap(nullptr, needed, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    if (map == MAP_FAILED) {
        int e = errno;
        ::close(fd);
        return diag.failAt(-e, s.path, 0, "cannot map the framebuffer: %s", std::strerror(e));
    }
    if (device) {
        // Show the first page from the top-left corner and wake a blanked screen; drivers that
        // cannot pan or blank (many cannot) are fine as they are.
        if (var.xoffset != 0 || var.yoffset != 0) {
            fb_var_screeninfo pan = var;
            pan.xoffset = 0;
            pan.yoffset = 0;
            retryIoctl(fd, FBIOPAN_DISPLAY, &pan);
        }
        retryIoctl(fd, FBIOBLANK, reinterpret_cast<void*>(FB_BLANK_UNBLANK));
    }
    fd_ = fd;
    map_ = static_cast<uint8_t*>(map);
    mapSize_ = needed;
    isDevice_ = device;
    layout_ = layout;
    return 0;
}

PixelFormat FbdevDisplay::preferredFormat() const
{
    PixelFormat format = PixelFormat::Rgb888;
    if (layout_.rotation == 0)
        matchingFrameFormat(layout_, &format);
    return format;
}

int FbdevDisplay::present(const Frame& frame, Diagnostic& diag)
{
    if (!map_)
        return diag.fail(-EBADF, "framebuffer is not open");
    if (blitToScreen(frame, layout_, map_) < 0)
        return diag.failAt(-EINVAL, path_, 0, "frame %dx%d does not fit the display's %dx%d",
                           frame.width, frame.height, frameWidth(), frameHeight());
    return 0;
}

int FbdevDisplay::clear(Rgb colour, Diagnostic& diag)
{
    if (!map_)
        return diag.fail(-EBADF, "framebuffer is not open");
    fillScreen(layout_, map_, colour);
    if (!isDevice_ && ::msync(map_, mapSize_, MS_SYNC) < 0)
        return diag.failAt(-errno, path_, 0, "cannot write the fake framebuffer: %s", std::strerror(errno));
    return 0;
}

}  // namespace aam::player
