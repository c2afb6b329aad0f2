// Runs inside a qemu guest with the kernel's vkms driver as /dev/dri/card0
// (scripts/ci/50-player-qemu.sh): plays frames through the player's DRM/KMS output (mode set,
// two dumb buffers, page flips with events, dirty rectangles), then asks the kernel which
// framebuffer the CRTC scans out (drmModeGetCrtc, drmModeGetFB on a second file descriptor),
// maps it and compares its pixels with a render of the last frame into a file-backed
// framebuffer of the same layout. Once unrotated from XRGB8888, once rotated by 90 from RGB565.
// Prints "PLAYER-QEMU-DRM PASS" or what differed; exit status 0 on success.
#include "drm_display.h"
#include "fbdev_display.h"
#include "parameter_space.h"
#include "player.h"
#include "test_pattern.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>
#include <vector>
#include <xf86drm.h>
#include <xf86drmMode.h>

using namespace aam::player;

namespace {

void drawFrame(const ParameterSpace& space, const float* c, const Frame& frame, int index)
{
    renderTestPattern(space, c, frame);
    for (int y = 0; y < frame.height / 2; ++y)
        for (int x = 0; x < frame.width; ++x)
            writePixel(frame, x, y, {uint8_t(x * 7 + y + index), uint8_t(y * 5), uint8_t((x ^ y) * 3)});
}

// The bytes of the framebuffer the first CRTC scans out now, read through the kernel.
bool scanout(const char* card, std::vector<uint8_t>& bytes, uint32_t* pitch, uint32_t* width, uint32_t* height)
{
    int fd = ::open(card, O_RDWR | O_CLOEXEC);
    if (fd < 0)
        return false;
    bool ok = false;
    drmModeRes* res = drmModeGetResources(fd);
    for (int i = 0; res && i < res->count_crtcs && !ok; ++i) {
        drmModeCrtc* crtc = drmModeGetCrtc(fd, res->crtcs[i]);
        if (crtc && crtc->buffer_id) {
            drmModeFB* fb = drmModeGetFB(fd, crtc->buffer_id);
            if (fb && fb->handle) {
                drm_mode_map_dumb map{};
                map.handle = fb->handle;
                size_t size = size_t(fb->pitch) * fb->height;
                if (drmIoctl(fd, DRM_IOCTL_MODE_MAP_DUMB, &map) == 0) {
                    void* p = mmap(nullptr, size, PROT_READ, MAP_SHARED, fd, off_t(map.offset));
                    if (p != MAP_FAILED) {
                        bytes.assign(static_cast<uint8_t*>(p), static_cast<uint8_t*>(p) + size);
                        munmap(p, size);
                        *pitch = fb->pitch;
                        *width = fb->width;
                        *height = fb->height;
                        ok = true;
                    }
                }
            }
            if (fb)
                drmModeFreeFB(fb);
        }
        if (crtc)
            drmModeFreeCrtc(crtc);
    }
    if (res)
        drmModeFreeResources(res);
    ::close(fd);
    return ok;
}

bool run(const char* card, int rotation, PixelFormat format, const ParameterSpace& space)
{
    PlayerOptions o;
    o.display = DisplayKind::Drm;
    o.displayPath = card;
    o.drmWidth = 640;
    o.drmHeight = 480;
    o.rotate = rotation;
    o.fps = 30;
    o.frames = 12;
    o.script = "/tmp/probe.script";
    o.onStop = StopAction::Keep;
    o.verbose = 1;
    Player player;
    Diagnostic diag;
    if (player.open(o, space, diag) < 0) {
        std::printf("PLAYER-QEMU-DRM FAIL open: %s\n", diag.text);
        return false;
    }
    auto* drm = static_cast<DrmDisplay*>(player.display());
    std::printf("PLAYER-QEMU-DRM connector %s, frame %dx%d, page flips %s\n", drm->connectorName().c_str(),
                drm->frameWidth(), drm->frameHeight(), drm->pageFlips() ? "yes" : "no");
    Frame frame;
    frame.width = drm->frameWidth();
    frame.height = drm->frameHeight();
    frame.format = format;
    frame.stride = frame.width * bytesPerPixel(format);
    std::vector<uint8_t> pixels(size_t(frame.stride) * frame.height);
    frame.pixels = pixels.data();
    const float* c = nullptr;
    int index = 0;
    while (player.beginFrame(&c, diag) == 1) {
        drawFrame(space, c, frame, index++);
        if (player.endFrame(frame, diag) < 0) {
            std::printf("PLAYER-QEMU-DRM FAIL frame %d: %s\n", index, diag.text);
            return false;
        }
    }
    // Let the last flip land before asking what is on screen.
    usleep(100000);
    std::vector<uint8_t> shown;
    uint32_t pitch = 0, width = 0, height = 0;
    if (!scanout(card, shown, &pitch, &width, &height)) {
        std::printf("PLAYER-QEMU-DRM FAIL cannot read the scanout buffer back: %s\n", std::strerror(errno));
        return false;
    }
    ScreenLayout layout = xrgb8888Layout(int(width), int(height));
    layout.lineLength = int(pitch);
    layout.rotation = rotation;
    FbdevSettings s;
    s.path = "/tmp/drm-reference.fb";
    s.haveFileLayout = true;
    s.fileLayout = layout;
    s.rotation = rotation;
    ::unlink(s.path);
    FbdevDisplay file;
    if (file.open(s, diag) < 0 || file.present(frame, diag) < 0) {
        std::printf("PLAYER-QEMU-DRM FAIL file render: %s\n", diag.text);
        return false;
    }
    file.close();
    FILE* f = std::fopen(s.path, "rb");
    std::vector<uint8_t> expected(shown.size());
    size_t got = f ? std::fread(expected.data(), 1, expected.size(), f) : 0;
    if (f)
        std::fclose(f);
    // Compare the colour channels only (the X byte carries nothing).
    size_t differences = 0, first = SIZE_MAX;
    for (size_t i = 0; i < shown.size(); ++i) {
        if (i % 4 != 3 && shown[i] != expected[i]) {
            ++differences;
            if (first == SIZE_MAX)
                first = i;
        }
    }
    player.finish(diag);
    bool ok = got == shown.size() && differences == 0 && player.framesShown() == 12;
    std::printf("PLAYER-QEMU-DRM %s: rotation %d from %s, %ux%u pitch %u, %zu differing bytes (first %zd), "
                "%llu frames, %llu dropped\n",
                ok ? "PASS" : "FAIL", rotation, pixelFormatName(format), width, height, pitch, differences,
                first == SIZE_MAX ? ssize_t(-1) : ssize_t(first), (unsigned long long)player.framesShown(),
                (unsigned long long)player.dropped());
    return ok;
}

// What the first active CRTC scans out once the player has closed the device (docs/player.md:
// on-stop keep cannot keep a frame on DRM; this shows what is left instead).
void reportAfterClose(const char* card)
{
    int fd = ::open(card, O_RDWR | O_CLOEXEC);
    drmModeRes* res = fd >= 0 ? drmModeGetResources(fd) : nullptr;
    unsigned buffer = 0, crtcs = 0;
    for (int i = 0; res && i < res->count_crtcs; ++i)
        if (drmModeCrtc* crtc = drmModeGetCrtc(fd, res->crtcs[i])) {
            buffer = buffer ? buffer : crtc->buffer_id;
            ++crtcs;
            drmModeFreeCrtc(crtc);
        }
    if (res)
        drmModeFreeResources(res);
    if (fd >= 0)
        ::close(fd);
    std::printf("PLAYER-QEMU-DRM after close with on-stop keep: %u CRTC(s), scanning out framebuffer %u%s\n", crtcs,
                buffer, buffer ? "" : " (none: the player's framebuffers went with its descriptor)");
}

}  // namespace

int main(int argc, char** argv)
{
    const char* card = argc > 1 ? argv[1] : "/dev/dri/card0";
    if (std::FILE* script = std::fopen("/tmp/probe.script", "w")) {
        std::fputs("0 neutral\n0.4 smile 1\n", script);
        std::fclose(script);
    }
    ExpressionTable space({3.0f, 3.0f, 3.0f});
    space.add("smile", {2.0f, -1.0f, 0.5f});
    bool ok = run(card, 0, PixelFormat::Xrgb8888, space);
    ok = run(card, 90, PixelFormat::Rgb565, space) && ok;
    reportAfterClose(card);
    return ok ? 0 : 1;
}
