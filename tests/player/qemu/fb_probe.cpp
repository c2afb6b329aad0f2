// Runs inside a qemu guest with the kernel's vfb driver as /dev/fb0 (scripts/ci/50-player-qemu.sh):
// shows frames on the real framebuffer through the player (layout from the FBIOGET ioctls),
// reads the device back with read() (not the player's mapping), and compares the bytes with a
// render of the same frames into a file-backed framebuffer of the same layout. Covers every
// frame format, rotation and byte order, and the frame loop with a script at a fixed rate.
// Prints "PLAYER-QEMU PASS" or what differed; exit status 0 on success.
#include "fbdev_display.h"
#include "parameter_space.h"
#include "player.h"
#include "test_pattern.h"

#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <string>
#include <unistd.h>
#include <vector>

using namespace aam::player;

namespace {

int failures = 0;

std::vector<uint8_t> readAll(const char* path, size_t size)
{
    std::vector<uint8_t> bytes(size);
    int fd = ::open(path, O_RDONLY);
    size_t got = 0;
    while (fd >= 0 && got < size) {
        ssize_t n = ::pread(fd, bytes.data() + got, size - got, off_t(got));
        if (n <= 0)
            break;
        got += size_t(n);
    }
    if (fd >= 0)
        ::close(fd);
    bytes.resize(got);
    return bytes;
}

// A frame of the display's logical size: the test pattern for c plus a diagonal gradient, so
// every pixel differs from its neighbours and rotations cannot hide.
void drawFrame(const ParameterSpace& space, const float* c, const Frame& frame)
{
    renderTestPattern(space, c, frame);
    for (int y = 0; y < frame.height / 2; ++y)
        for (int x = 0; x < frame.width; ++x)
            writePixel(frame, x, y, {uint8_t(x * 7 + y), uint8_t(y * 5), uint8_t((x ^ y) * 3)});
}

struct OwnedFrame {
    std::vector<uint8_t> pixels;
    Frame frame;
    OwnedFrame(int w, int h, PixelFormat format)
    {
        frame.width = w;
        frame.height = h;
        frame.format = format;
        frame.stride = w * bytesPerPixel(format);
        pixels.assign(size_t(frame.stride) * h, 0);
        frame.pixels = pixels.data();
    }
};

bool compareWithFileRender(const char* device, const ScreenLayout& layout, const Frame& frame, const char* what)
{
    Diagnostic diag;
    FbdevSettings fileSettings;
    fileSettings.path = "/tmp/reference.fb";
    fileSettings.haveFileLayout = true;
    fileSettings.fileLayout = layout;
    fileSettings.rotation = layout.rotation;
    fileSettings.byteSwap = layout.byteSwap;
    ::unlink(fileSettings.path);
    FbdevDisplay file;
    if (file.open(fileSettings, diag) < 0 || file.present(frame, diag) < 0) {
        std::printf("PLAYER-QEMU FAIL %s: file render: %s\n", what, diag.text);
        return false;
    }
    file.close();
    size_t size = size_t(layout.lineLength) * size_t(layout.height);
    std::vector<uint8_t> shown = readAll(device, size), expected = readAll(fileSettings.path, size);
    if (shown.size() != size || expected != shown) {
        size_t first = 0;
        while (first < shown.size() && first < expected.size() && shown[first] == expected[first])
            ++first;
        std::printf("PLAYER-QEMU FAIL %s: %zu of %zu bytes read, first difference at byte %zu\n", what, shown.size(),
                    size, first);
        return false;
    }
    return true;
}

}  // namespace

int main(int argc, char** argv)
{
    const char* device = argc > 1 ? argv[1] : "/dev/fb0";
    ExpressionTable space({3.0f, 3.0f, 3.0f});
    space.add("smile", {2.0f, -1.0f, 0.5f});
    const float c[3] = {1.5f, -2.0f, 0.7f};
    Diagnostic diag;

    // 1. Every frame format x rotation x byte order through the device.
    const PixelFormat formats[] = {PixelFormat::Gray8, PixelFormat::Rgb888, PixelFormat::Rgb565,
                                   PixelFormat::Rgb565Be, PixelFormat::Xrgb8888};
    int checks = 0;
    for (int rotation : {0, 90, 180, 270}) {
        for (bool swap : {false, true}) {
            FbdevSettings s;
            s.path = device;
            s.rotation = rotation;
            s.byteSwap = swap;
            FbdevDisplay display;
            if (display.open(s, diag) < 0) {
                std::printf("PLAYER-QEMU FAIL open: %s\n", diag.text);
                return 1;
            }
            if (!display.isDevice()) {
                std::printf("PLAYER-QEMU FAIL %s is not a framebuffer device\n", device);
                return 1;
            }
            const ScreenLayout& l = display.layout();
            if (checks == 0)
                std::printf("PLAYER-QEMU layout %dx%d %d bpp line %d red %d/%d green %d/%d blue %d/%d\n", l.width,
                            l.height, l.bitsPerPixel, l.lineLength, l.red.offset, l.red.length, l.green.offset,
                            l.green.length, l.blue.offset, l.blue.length);
            for (PixelFormat format : formats) {
                OwnedFrame f(display.frameWidth(), display.frameHeight(), format);
                drawFrame(space, c, f.frame);
                if (display.present(f.frame, diag) < 0) {
                    std::printf("PLAYER-QEMU FAIL present: %s\n", diag.text);
                    return 1;
                }
                char what[96];
                std::snprintf(what, sizeof what, "rotation %d swap %d from %s", rotation, int(swap),
                              pixelFormatName(format));
                failures += !compareWithFileRender(device, l, f.frame, what);
                ++checks;
            }
        }
    }

    // 2. The frame loop at 30 fps with a script, on the device; the last frame must be on it.
    const char* scriptPath = "/tmp/probe.script";
    if (std::FILE* script = std::fopen(scriptPath, "w")) {
        std::fputs("0 neutral\n0.3 smile 1\n", script);
        std::fclose(script);
    }
    PlayerOptions o;
    o.display = DisplayKind::Fbdev;
    o.displayPath = device;
    o.script = scriptPath;
    o.fps = 30;
    o.frames = 15;
    o.onStop = StopAction::Keep;
    o.verbose = 1;
    Player player;
    if (player.open(o, space, diag) < 0) {
        std::printf("PLAYER-QEMU FAIL player open: %s\n", diag.text);
        return 1;
    }
    Display& d = *player.display();
    OwnedFrame f(d.frameWidth(), d.frameHeight(), d.preferredFormat());
    const float* now = nullptr;
    while (player.beginFrame(&now, diag) == 1) {
        drawFrame(space, now, f.frame);
        if (player.endFrame(f.frame, diag) < 0) {
            std::printf("PLAYER-QEMU FAIL frame: %s\n", diag.text);
            return 1;
        }
    }
    player.finish(diag);
    auto* fb = static_cast<FbdevDisplay*>(&d);
    failures += !compareWithFileRender(device, fb->layout(), f.frame, "frame loop, last frame");
    if (player.framesShown() != 15) {
        std::printf("PLAYER-QEMU FAIL frame loop showed %llu frames\n", (unsigned long long)player.framesShown());
        ++failures;
    }
    std::printf("PLAYER-QEMU %s: %d format/rotation/byte-order checks, frame loop %llu frames, %llu dropped\n",
                failures ? "FAIL" : "PASS", checks, (unsigned long long)player.framesShown(),
                (unsigned long long)player.dropped());
    return failures ? 1 : 0;
}
