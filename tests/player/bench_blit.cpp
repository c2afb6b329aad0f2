// Prints how long the player takes to put one frame on a display (conversion, rotation, byte
// swap into display memory), per frame format, display layout and rotation: median and p99 of
// 300 frames. A benchmark, not a test: `./tests/player_bench_blit [WIDTH HEIGHT]`.
#include "frame_clock.h"
#include "screen_layout.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

using namespace aam::player;

int main(int argc, char** argv)
{
    const int w = argc > 2 ? std::atoi(argv[1]) : 240, h = argc > 2 ? std::atoi(argv[2]) : 240;
    std::printf("display %dx%d: median / p99 microseconds per frame (300 frames each)\n", w, h);
    struct Case {
        const char* name;
        ScreenLayout layout;
    };
    ScreenLayout bgr = rgb565Layout(w, h);
    bgr.red = {0, 5};
    bgr.blue = {11, 5};
    ScreenLayout swapped = rgb565Layout(w, h);
    swapped.byteSwap = true;
    const Case layouts[] = {{"RGB565", rgb565Layout(w, h)}, {"RGB565 swapped", swapped}, {"BGR565", bgr},
                            {"XRGB8888", xrgb8888Layout(w, h)}};
    const PixelFormat formats[] = {PixelFormat::Rgb565, PixelFormat::Rgb565Be, PixelFormat::Rgb888,
                                   PixelFormat::Xrgb8888};
    for (const Case& c : layouts) {
        std::vector<uint8_t> screen(size_t(c.layout.lineLength) * h);
        for (PixelFormat format : formats) {
            std::printf("  %-15s from %-9s", c.name, pixelFormatName(format));
            for (int rotation : {0, 90}) {
                ScreenLayout l = c.layout;
                l.rotation = rotation;
                Frame frame;
                frame.width = logicalWidth(l);
                frame.height = logicalHeight(l);
                frame.format = format;
                frame.stride = frame.width * bytesPerPixel(format);
                std::vector<uint8_t> pixels(size_t(frame.stride) * frame.height);
                for (size_t i = 0; i < pixels.size(); ++i)
                    pixels[i] = uint8_t(i * 31 + (i >> 7));
                frame.pixels = pixels.data();
                std::vector<int64_t> times;
                for (int i = 0; i < 300; ++i) {
                    int64_t t0 = monotonicNanoseconds();
                    blitToScreen(frame, l, screen.data());
                    times.push_back(monotonicNanoseconds() - t0);
                }
                std::sort(times.begin(), times.end());
                std::printf("   rot %3d: %7.1f / %7.1f", rotation, times[150] / 1e3, times[296] / 1e3);
            }
            std::printf("\n");
        }
    }
    return 0;
}
