#include "aam_play_output.h"

#include <cerrno>
#include <cstring>
#include <strings.h>
#include <sys/stat.h>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wunused-function"
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#define STBI_WRITE_NO_STDIO  // stb's own file writing does not check fwrite: encode to memory
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace aam::player {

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

bool imageTypeOfPath(const char* path, ImageType* type)
{
    const char* dot = std::strrchr(path, '.');
    if (!dot || std::strchr(dot, '/'))
        return false;
    static const char* const ext[] = {".png", ".ppm", ".pgm"};
    for (int i = 0; i < 3; ++i)
        if (!strcasecmp(dot, ext[i])) {
            *type = ImageType(i);
            return true;
        }
    return false;
}

bool FrameWriter::fail(const char* what, const char* path)
{
    // Bounded precisions: a path of any length still leaves room for the reason.
    std::snprintf(error_, sizeof error_, "%.3800s: %.300s%s%.200s", path, what, errno ? ": " : "", errno ? std::strerror(errno) : "");
    return false;
}

bool FrameWriter::failWith(const aam::output::OutputFile& file)
{
    std::snprintf(error_, sizeof error_, "%s", file.error());
    return false;
}

bool FrameWriter::open(Sink sink, const char* path, ImageType image, int width, int height, PixelFormat format, int fps,
                       bool monochrome)
{
    sink_ = sink, image_ = image, width_ = width, height_ = height, format_ = format, fps_ = fps;
    monochrome_ = monochrome;
    index_ = 0;
    errno = 0;
    if (std::strlen(path) >= sizeof path_ - 16)
        return fail("path too long", path);
    std::snprintf(path_, sizeof path_, "%s", path);
    // "FRAME\n" and three planes (Y4M), or image rows of up to 3 bytes a pixel.
    plane_.assign(6 + std::size_t(width) * height * 4, 0);
    if (sink == Sink::Folder) {
        if (mkdir(path, 0777) != 0 && errno != EEXIST)
            return fail("cannot create the output folder", path);
        struct stat st {};
        if (stat(path, &st) != 0 || !S_ISDIR(st.st_mode))
            return fail("not a folder", path);
        errno = 0;
        return true;
    }
    if (!stream_.open(path))
        return failWith(stream_);
    if (sink == Sink::Y4m) {
        char header[128];
        const int n = std::snprintf(header, sizeof header, "YUV4MPEG2 W%d H%d F%d:1 Ip A1:1 %s\n", width, height, fps,
                                    monochrome ? "Cmono" : "C444");
        if (!stream_.write(header, std::size_t(n)))
            return failWith(stream_);
    }
    errno = 0;
    return true;
}

bool FrameWriter::write(const aamrt::Frame& frame)
{
    ++index_;
    if (sink_ == Sink::Folder)
        return writeImage(frame);
    if (sink_ == Sink::Image) {
        errno = 0;
        if (index_ > 1)
            return fail("names one image, but there is more than one frame (a folder DIR/ or a .y4m stream takes them all)",
                        path_);
        return encodeImage(frame, stream_) || failWith(stream_);
    }
    return writeStream(frame);
}

// Y4M: planar Y'CbCr, BT.601 studio range, 4:4:4 (or luma only for grey formats), written with
// its FRAME line in one piece. Raw: the rows without the stride's padding.
bool FrameWriter::writeStream(const aamrt::Frame& frame)
{
    const std::size_t n = std::size_t(width_) * height_;
    if (sink_ == Sink::Raw) {
        const std::size_t row = std::size_t(width_) * aamrt::bytesPerPixel(format_);
        for (int y = 0; y < height_; ++y)
            std::memcpy(plane_.data() + std::size_t(y) * row, frame.pixels + std::size_t(y) * frame.stride, row);
        return stream_.write(plane_.data(), row * height_) || failWith(stream_);
    }
    std::memcpy(plane_.data(), "FRAME\n", 6);
    std::uint8_t* Y = plane_.data() + 6;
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
    const std::size_t bytes = 6 + (monochrome_ ? n : 3 * n);
    return stream_.write(plane_.data(), bytes) || failWith(stream_);
}

namespace {

// stb's PNG encoder hands its bytes here; a failed write is remembered for the caller.
struct PngSink {
    aam::output::OutputFile* file;
    bool ok;
};

void writePngBytes(void* context, void* data, int size)
{
    auto* sink = static_cast<PngSink*>(context);
    sink->ok = sink->ok && size >= 0 && sink->file->write(data, std::size_t(size));
}

}  // namespace

bool FrameWriter::encodeImage(const aamrt::Frame& frame, aam::output::OutputFile& file)
{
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
    if (image_ == ImageType::Png) {
        PngSink sink{&file, true};
        const bool encoded = stbi_write_png_to_func(writePngBytes, &sink, width_, height_, comp, plane_.data(),
                                                    width_ * comp) != 0;
        return encoded && sink.ok;
    }
    char header[64];
    const int n = std::snprintf(header, sizeof header, "P%d\n%d %d\n255\n", grey ? 5 : 6, width_, height_);
    return file.write(header, std::size_t(n)) && file.write(plane_.data(), std::size_t(width_) * height_ * comp);
}

bool FrameWriter::writeImage(const aamrt::Frame& frame)
{
    static const char* const ext[] = {"png", "ppm", "pgm"};
    char name[4200];
    std::snprintf(name, sizeof name, "%s/%06d.%s", path_, index_, ext[int(image_)]);
    // Each image is replaced only when complete: a failed write leaves the earlier file as it was.
    if (!frameFile_.open(name) || !encodeImage(frame, frameFile_) || !frameFile_.commit()) {
        failWith(frameFile_);
        frameFile_.abandon();
        return false;
    }
    return true;
}

bool FrameWriter::finish()
{
    if (sink_ == Sink::Folder)
        return true;
    errno = 0;
    if (sink_ == Sink::Image && index_ == 0) {
        stream_.abandon();
        return fail("no frame to write", path_);
    }
    return stream_.commit() || failWith(stream_);
}

void FrameWriter::abandon()
{
    stream_.abandon();
    frameFile_.abandon();
}

}  // namespace aam::player
