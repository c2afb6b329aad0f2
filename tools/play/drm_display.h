// DRM/KMS output with dumb buffers (built when libdrm is found: AAM_PLAYER_HAVE_DRM). Picks a
// connected connector (by name, e.g. "HDMI-A-1" or "SPI-1", or the first connected) and a mode
// (the preferred one, or WxH), makes two XRGB8888 dumb buffers and shows them by page flips,
// waiting for the previous flip's event before the next. After drawing it tells the kernel the
// damaged rectangle (DRM_IOCTL_MODE_DIRTYFB): SPI panels driven by panel-mipi-dbi only send
// what was damaged. Drivers without page flips get one buffer, updated in place and marked dirty.
#pragma once

#include "display.h"

#include <cstddef>
#include <cstdint>
#include <string>

namespace aam::player {

struct DrmSettings {
    const char* path = "/dev/dri/card0";
    const char* connector = "";  // empty: the first connected
    int width = 0, height = 0;   // 0: preferred mode
    bool byteSwap = false;
    int rotation = 0;
};

class DrmDisplay final : public Display {
public:
    DrmDisplay();
    ~DrmDisplay() override;
    DrmDisplay(const DrmDisplay&) = delete;
    DrmDisplay& operator=(const DrmDisplay&) = delete;

    // False when the player was built without libdrm (open() then fails with -ENOTSUP).
    static bool available();
    int open(const DrmSettings& settings, Diagnostic& diag);
    void close();

    int frameWidth() const override { return logicalWidth(layout_); }
    int frameHeight() const override { return logicalHeight(layout_); }
    PixelFormat preferredFormat() const override;
    int present(const Frame& frame, Diagnostic& diag) override;
    int clear(Rgb colour, Diagnostic& diag) override;

    const std::string& connectorName() const { return connectorName_; }
    bool pageFlips() const { return pageFlips_; }

private:
    int waitForFlip(int timeoutMs);
    int show(int buffer, Diagnostic& diag);

    struct Buffer {
        uint32_t handle = 0, fbId = 0;
        uint8_t* map = nullptr;
        size_t size = 0;
    };
    int fd_ = -1;
    uint32_t crtcId_ = 0, connectorId_ = 0;
    void* savedCrtc_ = nullptr;  // drmModeCrtc* to restore at close
    Buffer buffers_[2];
    int front_ = 0;
    bool flipPending_ = false;
    bool pageFlips_ = true;
    ScreenLayout layout_;
    std::string connectorName_;
    alignas(8) unsigned char mode_[128] = {};  // drmModeModeInfo (kept opaque in the header)
};

}  // namespace aam::player
