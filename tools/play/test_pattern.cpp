#include "test_pattern.h"

#include <algorithm>
#include <cmath>

namespace aam::player {

void renderTestPattern(const ParameterSpace& space, const float* c, const Frame& frame)
{
    static constexpr Rgb kBars[8] = {{255, 255, 255}, {255, 255, 0}, {0, 255, 255}, {0, 255, 0},
                                     {255, 0, 255},   {255, 0, 0},   {0, 0, 255},   {0, 0, 0}};
    const int w = frame.width, h = frame.height;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            writePixel(frame, x, y, kBars[std::min(7, x * 8 / w)]);
    // Top-left marker: a grey square an eighth of the smaller side.
    const int marker = std::max(1, std::min(w, h) / 8);
    for (int y = 0; y < marker; ++y)
        for (int x = 0; x < marker; ++x)
            writePixel(frame, x, y, {128, 128, 128});
    // One bar per parameter in the lower half: black track, white fill from the centre.
    const int bars = std::min(space.dimension(), 16);
    if (bars == 0 || h < 4)
        return;
    const int top = h / 2, rowHeight = std::max(1, (h - top) / bars);
    for (int i = 0; i < bars; ++i) {
        float limit = space.limit(i);
        float v = (limit > 0 && std::isfinite(c[i])) ? std::clamp(c[i] / limit, -1.0f, 1.0f) : 0.0f;
        int centre = w / 2, end = centre + int(std::lround(v * float(w / 2 - 1)));
        int x0 = std::min(centre, end), x1 = std::max(centre, end);
        for (int y = top + i * rowHeight; y < std::min(h, top + (i + 1) * rowHeight - (rowHeight > 2)); ++y)
            for (int x = 0; x < w; ++x)
                writePixel(frame, x, y, (x >= x0 && x <= x1) ? Rgb{255, 255, 255} : Rgb{0, 0, 0});
    }
}

Placement placeFace(double faceWidth, double faceHeight, int width, int height, double margin)
{
    Placement p;
    if (faceWidth <= 0 || faceHeight <= 0 || width <= 0 || height <= 0)
        return p;
    double border = margin * std::min(width, height);
    double availableW = std::max(1.0, width - 2 * border), availableH = std::max(1.0, height - 2 * border);
    p.scale = std::min(availableW / faceWidth, availableH / faceHeight);
    p.offsetX = (width - faceWidth * p.scale) / 2;
    p.offsetY = (height - faceHeight * p.scale) / 2;
    return p;
}

}  // namespace aam::player
