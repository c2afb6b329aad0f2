// Where aam-play's frames go: a Y4M stream (file or stdout), raw frames in the frame format, a
// folder of numbered images (PNG, PPM, PGM), or one image. Every byte written is checked and
// a failure is reported by return value with the file and the reason. Files go through
// aam::output::OutputFile: a regular file (or a symlink's target) is replaced only when
// complete, a FIFO or character device is written straight through.
#pragma once

#include "aamrt/renderer.h"
#include "output_file.h"

#include <cstdint>
#include <cstdio>
#include <vector>

namespace aam::player {

enum class Sink { Y4m, Raw, Folder, Image };
enum class ImageType { Png, Ppm, Pgm };

// The image type a path's extension names (.png, .ppm, .pgm, any case); false for others.
bool imageTypeOfPath(const char* path, ImageType* type);

class FrameWriter {
public:
    // `path` "-" means stdout (Y4M or raw). Buffers are sized here, before the first frame.
    bool open(Sink sink, const char* path, ImageType image, int width, int height, aamrt::PixelFormat format, int fps,
              bool monochrome);
    bool write(const aamrt::Frame& frame);
    // Puts a stream or single image in place; false on a write error.
    bool finish();
    // After an error: a stream file or single image keeps what it had; finished images in a
    // folder are kept.
    void abandon();
    const char* error() const { return error_; }

private:
    bool fail(const char* what, const char* path);
    bool failWith(const aam::output::OutputFile& file);
    bool writeStream(const aamrt::Frame& frame);
    bool writeImage(const aamrt::Frame& frame);
    // Encodes `frame` as image_ into `file` (open); false on a write error.
    bool encodeImage(const aamrt::Frame& frame, aam::output::OutputFile& file);

    Sink sink_ = Sink::Y4m;
    ImageType image_ = ImageType::Png;
    int width_ = 0, height_ = 0, fps_ = 25, index_ = 0;
    bool monochrome_ = false;
    aamrt::PixelFormat format_ = aamrt::PixelFormat::Rgb888;
    aam::output::OutputFile stream_;  // the Y4M or raw stream, or the single image
    aam::output::OutputFile frameFile_;  // one image of a folder
    char path_[4096] = {}, error_[8600] = {};
    std::vector<std::uint8_t> plane_;  // converted pixels (Y4M planes or image rows)
};

// Decodes one pixel of `frame` to R, G, B.
void pixelRgb(const aamrt::Frame& frame, int x, int y, std::uint8_t* rgb);

}  // namespace aam::player
