// Pixel formats the capture code understands, named by their V4L2 fourcc codes (the same
// numbers as linux/videodev2.h, so recordings and devices agree without translation).
#pragma once

#include "capture_status.h"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace aam::capture {

constexpr std::uint32_t makeFourcc(char a, char b, char c, char d)
{
    return std::uint32_t(std::uint8_t(a)) | std::uint32_t(std::uint8_t(b)) << 8 |
           std::uint32_t(std::uint8_t(c)) << 16 | std::uint32_t(std::uint8_t(d)) << 24;
}

constexpr std::uint32_t kFourccYuyv = makeFourcc('Y', 'U', 'Y', 'V');   // packed 4:2:2, Y0 U Y1 V
constexpr std::uint32_t kFourccGrey = makeFourcc('G', 'R', 'E', 'Y');   // 8-bit luminance
constexpr std::uint32_t kFourccNv12 = makeFourcc('N', 'V', '1', '2');   // Y plane, then interleaved UV at half size
constexpr std::uint32_t kFourccMjpeg = makeFourcc('M', 'J', 'P', 'G');  // one JPEG image per frame
constexpr std::uint32_t kFourccJpeg = makeFourcc('J', 'P', 'E', 'G');   // the same, as some drivers name it
// Planar Y, U, V (V4L2's YUV420 and YUV444M; Y4M's C420* and C444): chroma planes of
// ceil(width/2) x ceil(height/2), or full size, each with its own tight rows after the luma.
constexpr std::uint32_t kFourccYuv420 = makeFourcc('Y', 'U', '1', '2');
constexpr std::uint32_t kFourccYuv444 = makeFourcc('Y', 'M', '2', '4');
// Packed 24-bit RGB, full range (V4L2's RGB24 and BGR24): bytes R, G, B and B, G, R a pixel. What
// libcamera's vimc and simple pipelines deliver (its BGR888 and RGB888: DRM names the order of a
// little-endian word, so libcamera's BGR888 is the bytes R, G, B).
constexpr std::uint32_t kFourccRgb24 = makeFourcc('R', 'G', 'B', '3');
constexpr std::uint32_t kFourccBgr24 = makeFourcc('B', 'G', 'R', '3');

// The layout of every frame of a stream.
struct FrameFormat {
    std::uint32_t fourcc = 0;
    std::uint32_t width = 0;
    std::uint32_t height = 0;
    std::uint32_t bytesPerLine = 0;  // 0 for compressed formats
};

// Largest width or height accepted from a file or a driver (8K is far beyond any webcam).
constexpr std::uint32_t kMaxDimension = 8192;

// "YUYV", or "0x12345678" for codes that are not four printable characters.
std::string fourccName(std::uint32_t fourcc);
// Parses a user's name for a format: yuyv, mjpeg (or mjpg, jpeg), grey (or gray), nv12, yu12 (or
// i420, yuv420), yuv444 (or ym24), rgb24 (or rgb3), bgr24 (or bgr3).
std::optional<std::uint32_t> parseFormatName(const std::string& name);
bool isSupportedFourcc(std::uint32_t fourcc);
bool isCompressed(std::uint32_t fourcc);
// Smallest bytes per line that holds one row of `width` pixels (0 for compressed formats).
std::uint32_t minBytesPerLine(std::uint32_t fourcc, std::uint32_t width);
// Bytes of one chroma plane of a planar format (YU12: ceil(bytesPerLine/2) x ceil(height/2)), 0
// for the others.
std::size_t chromaPlaneBytes(const FrameFormat& format);
// Exact payload size of an uncompressed frame (0 for compressed formats, whose size varies).
std::size_t uncompressedFrameBytes(const FrameFormat& format);
// Largest payload accepted for one frame of `format`: the exact size when uncompressed, a
// generous bound for JPEG (an image is never near 4 bytes a pixel).
std::size_t maxFrameBytes(const FrameFormat& format);
// "160x128 YUYV (320 bytes per line)".
std::string describe(const FrameFormat& format);
// Checks that a format read from a file or negotiated with a driver is one this code can use.
// `where` names the file or device for the message.
Status validate(const FrameFormat& format, const std::string& where);

}  // namespace aam::capture
