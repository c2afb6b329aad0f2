// The Linux framebuffer (/dev/fbN), or a regular file standing in for one. The layout comes
// from FBIOGET_VSCREENINFO/FBIOGET_FSCREENINFO; a file has no such ioctls, so its layout must
// be given (FbdevSettings::fileLayout), and the file is grown to hold one screen.
#pragma once

#include "display.h"

#include <cstddef>
#include <cstdint>

namespace aam::player {

struct FbdevSettings {
    const char* path = "/dev/fb0";
    // Used when path is not a framebuffer device (the FBIOGET ioctls fail): a file-backed fake.
    bool haveFileLayout = false;
    ScreenLayout fileLayout;
    bool byteSwap = false;
    int rotation = 0;
};

class FbdevDisplay final : public Display {
public:
    FbdevDisplay() = default;
    ~FbdevDisplay() override;
    FbdevDisplay(const FbdevDisplay&) = delete;
    FbdevDisplay& operator=(const FbdevDisplay&) = delete;

    // Opens and maps the device; on failure nothing stays open.
    int open(const FbdevSettings& settings, Diagnostic& diag);
    void close();

    int frameWidth() const override { return logicalWidth(layout_); }
    int frameHeight() const override { return logicalHeight(layout_); }
    PixelFormat preferredFormat() const override;
    int present(const Frame& frame, Diagnostic& diag) override;
    int clear(Rgb colour, Diagnostic& diag) override;

    const ScreenLayout& layout() const { return layout_; }
    bool isDevice() const { return isDevice_; }

private:
    int fd_ = -1;
    uint8_t* map_ = nullptr;
    size_t mapSize_ = 0;
    bool isDevice_ = false;
    ScreenLayout layout_;
    char path_[256] = {};
};

}  // namespace aam::player
