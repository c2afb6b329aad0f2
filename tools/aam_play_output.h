// Where aam-play's frames go: a Y4M stream (file or stdout), raw frames in the frame format, or a
// folder of numbered images (PNG, PPM, PGM). Every writer reports failure by return value; files
// are written to a temporary name and renamed when complete.
#pragma once

#include "aamrt/renderer.h"

#include <cstdint>
#include <cstdio>
#include <vector>

namespace aamplay {

enum class Sink { Y4m, Raw, Folder };
enum class ImageType { Png, Ppm, Pgm };

class FrameWriter {
public:
    // `path` "-" means stdout (Y4M or raw). Buffers are sized here, before the first frame.
    bool open(Sink sink, const char* path, ImageType image, int width, int height, aamrt::PixelFormat format, int fps,
              bool monochrome);
    bool write(const aamrt::Frame& frame);
    // Renames the temporary into place (stream sinks); false on a write error.
    bool finish();
    // Removes the temporary after an error so nothing half-written is left behind.
    void abandon();
    const char* error() const { return error_; }
    ~FrameWriter();

private:
    bool fail(const char* what, const char* path);
    bool writeStream(const aamrt::Frame& frame);
    bool writeImage(const aamrt::Frame& frame);

    Sink sink_ = Sink::Y4m;
    ImageType image_ = ImageType::Png;
    int width_ = 0, height_ = 0, fps_ = 25, index_ = 0;
    bool monochrome_ = false, to_stdout_ = false;
    aamrt::PixelFormat format_ = aamrt::PixelFormat::Rgb888;
    std::FILE* file_ = nullptr;
    char path_[4096] = {}, temp_[4200] = {}, error_[4400] = {};
    std::vector<std::uint8_t> plane_;  // converted pixels (Y4M planes or image rows)
};

// Decodes one pixel of `frame` to R, G, B.
void pixelRgb(const aamrt::Frame& frame, int x, int y, std::uint8_t* rgb);

}  // namespace aamplay
