#include "aam_play_output.h"

#include <cerrno>
#include <cstring>
#include <sys/stat.h>
#include <unistd.h>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace aamplay {

using aamrt::PixelFormat;

void pixelRgb(const aamrt::Frame& f, int x, int y, std::uint8_t* rgb)
{
    const std::uint8_t* p = f.pixels + std::size_t(y) * f.stride + std::size_t(x) * aamrt::bytesPerPixel(f.format);
    switch (f.format) {
    case PixelFormat::Gray8: rgb[0] = rgb[1] = rgb[2] = p[0]; return;
    case PixelFormat::Rgb888: rgb[0] = p[0], rgb[1] = p[1], rgb[2] = p[2]; return;
    case PixelFormat::Rgb565:
    case PixelFormat::Rgb565Be: {
        const unsigned v = f.format == PixelFormat::Rgb565 ? unsigned(p[0] | (p[1] << 8)) : unsigned((p[0] << 8) | p[1]);
        const unsigned r = (v >> 11) & 31, g = (v >> 5) & 63, b = v & 31;
        rgb[0] = std::uint8_t((r << 3) | (r >> 2)), rgb[1] = std::uint8_t((g << 2) | (g >> 4)),
        rgb[2] = std::uint8_t((b << 3) | (b >> 2));
        return;
    }
    case PixelFormat::Xrgb8888: rgb[0] = p[2], rgb[1] = p[1], rgb[2] = p[0]; return;
    }
}

FrameWriter::~FrameWriter()
{
    if (file_ && !to_stdout_)
        abandon();
}

bool FrameWriter::fail(const char* what, const char* path)
{
    // Bounded precisions: a path of any length still leaves room for the reason.
    std::snprintf(error_, sizeof error_, "%.3800s: %.300s%s%.200s", path, what, errno ? ": " : "", errno ? std::strerror(errno) : "");
    return false;
}

bool FrameWriter::open(Sink sink, const char* path, ImageType image, int width, int height, PixelFormat format, int fps,
                       bool monochrome)
{
    sink_ = sink, image_ = image, width_ = width, height_ = height, format_ = format, fps_ = fps;
    monochrome_ = monochrome;
    errno = 0;
    if (std::strlen(path) >= sizeof path_ - 16)
        return fail("path too long", path);
    std::snprintf(path_, sizeof path_, "%s", path);
    plane_.assign(std::size_t(width) * height * 4, 0);
    if (sink == Sink::Folder) {
        if (mkdir(path, 0777) != 0 && errno != EEXIST)
            return fail("cannot create the output folder", path);
        struct stat st {};
        if (stat(path, &st) != 0 || !S_ISDIR(st.st_mode))
            return fail("not a folder", path);
        errno = 0;
        return true;
    }
    to_stdout_ = std::strcmp(path, "-") == 0;
    if (to_stdout_) {
        file_ = stdout;
    } else {
        std::snprintf(temp_, sizeof temp_, "%s.tmp-%ld", path, long(getpid()));
        file_ = std::fopen(temp_, "wb");
        if (!file_)
            return fail("cannot create", temp_);
    }
    if (sink == Sink::Y4m &&
        std::fprintf(file_, "YUV4MPEG2 W%d H%d F%d:1 Ip A1:1 %s\n", width, height, fps, monochrome ? "Cmono" : "C444") < 0)
        return fail("write error", path_);
    errno = 0;
    return true;
}

bool FrameWriter::write(const aamrt::Frame& frame)
{
    ++index_;
    return sink_ == Sink::Folder ? writeImage(frame) : writeStream(frame);
}

// Y4M: planar Y'CbCr, BT.601 studio range, 4:4:4 (or luma only for grey formats).
bool FrameWriter::writeStream(const aamrt::Frame& frame)
{
    const std::size_t n = std::size_t(width_) * height_;
    if (sink_ == Sink::Raw) {
        const std::size_t row = std::size_t(width_) * aamrt::bytesPerPixel(format_);
        for (int y = 0; y < height_; ++y)
            if (std::fwrite(frame.pixels + std::size_t(y) * frame.stride, 1, row, file_) != row)
                return fail("write error", path_);
        return true;
    }
    if (std::fputs("FRAME\n", file_) < 0)
        return fail("write error", path_);
    std::uint8_t* Y = plane_.data();
    std::uint8_t* U = Y + n;
    std::uint8_t* V = U + n;
    for (int y = 0; y < height_; ++y)
        for (int x = 0; x < width_; ++x) {
            std::uint8_t rgb[3] = {0, 0, 0};
            pixelRgb(frame, x, y, rgb);
            const int r = rgb[0], g = rgb[1], b = rgb[2];
            const std::size_t i = std::size_t(y) * width_ + x;
            Y[i] = std::uint8_t((66 * r + 129 * g + 25 * b + 128 + (16 << 8)) >> 8);
            U[i] = std::uint8_t((-38 * r - 74 * g + 112 * b + 128 + (128 << 8)) >> 8);
            V[i] = std::uint8_t((112 * r - 94 * g - 18 * b + 128 + (128 << 8)) >> 8);
        }
    const std::size_t bytes = monochrome_ ? n : 3 * n;
    if (std::fwrite(Y, 1, bytes, file_) != bytes)
        return fail("write error", path_);
    return true;
}

bool FrameWriter::writeImage(const aamrt::Frame& frame)
{
    static const char* const ext[] = {"png", "ppm", "pgm"};
    char name[4200], temp[4300];
    std::snprintf(name, sizeof name, "%s/%06d.%s", path_, index_, ext[int(image_)]);
    std::snprintf(temp, sizeof temp, "%s.tmp-%ld", name, long(getpid()));
    const bool grey = image_ == ImageType::Pgm || (image_ == ImageType::Png && monochrome_);
    const int comp = grey ? 1 : 3;
    for (int y = 0; y < height_; ++y)
        for (int x = 0; x < width_; ++x) {
            std::uint8_t rgb[3] = {0, 0, 0};
            pixelRgb(frame, x, y, rgb);
            std::uint8_t* out = plane_.data() + (std::size_t(y) * width_ + x) * comp;
            if (grey)
                out[0] = std::uint8_t((77 * rgb[0] + 150 * rgb[1] + 29 * rgb[2] + 128) >> 8);
            else
                out[0] = rgb[0], out[1] = rgb[1], out[2] = rgb[2];
        }
    errno = 0;
    bool ok;
    if (image_ == ImageType::Png) {
        ok = stbi_write_png(temp, width_, height_, comp, plane_.data(), width_ * comp) != 0;
    } else {
        std::FILE* f = std::fopen(temp, "wb");
        const std::size_t bytes = std::size_t(width_) * height_ * comp;
        ok = f && std::fprintf(f, "P%d\n%d %d\n255\n", grey ? 5 : 6, width_, height_) > 0 &&
             std::fwrite(plane_.data(), 1, bytes, f) == bytes;
        if (f && std::fclose(f) != 0)
            ok = false;
    }
    if (!ok) {
        std::remove(temp);
        return fail("cannot write the image", name);
    }
    if (std::rename(temp, name) != 0) {
        std::remove(temp);
        return fail("cannot rename into place", name);
    }
    return true;
}

bool FrameWriter::finish()
{
    if (sink_ == Sink::Folder || !file_)
        return true;
    errno = 0;
    if (to_stdout_) {
        file_ = nullptr;
        return std::fflush(stdout) == 0 || fail("write error", "stdout");
    }
    const bool flushed = std::fflush(file_) == 0 && fsync(fileno(file_)) == 0;
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!flushed || !closed) {
        std::remove(temp_);
        return fail("write error (disk full?)", path_);
    }
    if (std::rename(temp_, path_) != 0) {
        std::remove(temp_);
        return fail("cannot rename into place", path_);
    }
    return true;
}

void FrameWriter::abandon()
{
    if (file_ && !to_stdout_) {
        std::fclose(file_);
        std::remove(temp_);
    }
    file_ = nullptr;
}

}  // namespace aamplay
