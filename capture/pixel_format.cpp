#include "pixel_format.h"

#include <algorithm>
#include <cctype>

namespace aam::capture {

std::string fourccName(std::uint32_t fourcc)
{
    std::string name;
    for (int i = 0; i < 4; ++i) {
        const char c = char((fourcc >> (8 * i)) & 0xff);
        if (!std::isprint(static_cast<unsigned char>(c))) {
            char hex[16];
            std::snprintf(hex, sizeof hex, "0x%08x", fourcc);
            return hex;
        }
        name += c;
    }
    return name;
}

std::optional<std::uint32_t> parseFormatName(const std::string& name)
{
    std::string lower = name;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (lower == "yuyv" || lower == "yuy2")
        return kFourccYuyv;
    if (lower == "mjpeg" || lower == "mjpg")
        return kFourccMjpeg;
    if (lower == "jpeg" || lower == "jpg")
        return kFourccJpeg;
    if (lower == "grey" || lower == "gray" || lower == "y8")
        return kFourccGrey;
    if (lower == "nv12")
        return kFourccNv12;
    if (lower == "yu12" || lower == "i420" || lower == "yuv420")
        return kFourccYuv420;
    if (lower == "yuv444" || lower == "ym24")
        return kFourccYuv444;
    if (lower == "rgb24" || lower == "rgb3")
        return kFourccRgb24;
    if (lower == "bgr24" || lower == "bgr3")
        return kFourccBgr24;
    return std::nullopt;
}

bool isSupportedFourcc(std::uint32_t fourcc)
{
    return fourcc == kFourccYuyv || fourcc == kFourccGrey || fourcc == kFourccNv12 || fourcc == kFourccYuv420 ||
           fourcc == kFourccYuv444 || fourcc == kFourccRgb24 || fourcc == kFourccBgr24 || isCompressed(fourcc);
}

bool isCompressed(std::uint32_t fourcc)
{
    return fourcc == kFourccMjpeg || fourcc == kFourccJpeg;
}

std::uint32_t minBytesPerLine(std::uint32_t fourcc, std::uint32_t width)
{
    if (fourcc == kFourccYuyv)
        return 2 * width;
    if (fourcc == kFourccRgb24 || fourcc == kFourccBgr24)
        return 3 * width;
    if (fourcc == kFourccGrey || fourcc == kFourccNv12 || fourcc == kFourccYuv420 || fourcc == kFourccYuv444)
        return width;
    return 0;
}

std::size_t chromaPlaneBytes(const FrameFormat& format)
{
    if (format.fourcc == kFourccYuv420)
        return std::size_t((format.bytesPerLine + 1) / 2) * ((format.height + 1) / 2);
    if (format.fourcc == kFourccYuv444)
        return std::size_t(format.bytesPerLine) * format.height;
    return 0;
}

std::size_t uncompressedFrameBytes(const FrameFormat& format)
{
    const std::size_t plane = std::size_t(format.bytesPerLine) * format.height;
    if (format.fourcc == kFourccNv12)
        return plane + plane / 2;
    if (format.fourcc == kFourccYuv420)
        return plane + 2 * chromaPlaneBytes(format);
    if (format.fourcc == kFourccYuv444)
        return 3 * plane;
    if (format.fourcc == kFourccYuyv || format.fourcc == kFourccGrey || format.fourcc == kFourccRgb24 ||
        format.fourcc == kFourccBgr24)
        return plane;
    return 0;
}

std::size_t maxFrameBytes(const FrameFormat& format)
{
    if (isCompressed(format.fourcc))
        return std::size_t(format.width) * format.height * 4 + 65536;
    return uncompressedFrameBytes(format);
}

std::string describe(const FrameFormat& format)
{
    std::string text = std::to_string(format.width) + "x" + std::to_string(format.height) + " " + fourccName(format.fourcc);
    if (format.bytesPerLine != 0)
        text += " (" + std::to_string(format.bytesPerLine) + " bytes per line)";
    return text;
}

Status validate(const FrameFormat& format, const std::string& where)
{
    if (!isSupportedFourcc(format.fourcc))
        return Status::error(where + ": unsupported pixel format " + fourccName(format.fourcc) +
                             " (supported: YUYV, MJPG, JPEG, GREY, NV12, YU12, YM24, RGB3, BGR3)");
    if (format.width == 0 || format.height == 0 || format.width > kMaxDimension || format.height > kMaxDimension)
        return Status::error(where + ": frame size " + std::to_string(format.width) + "x" +
                             std::to_string(format.height) + " is out of range (1 to " +
                             std::to_string(kMaxDimension) + ")");
    if ((format.fourcc == kFourccYuyv || format.fourcc == kFourccNv12) && format.width % 2 != 0)
        return Status::error(where + ": " + fourccName(format.fourcc) + " needs an even width, got " +
                             std::to_string(format.width));
    if (format.fourcc == kFourccNv12 && format.height % 2 != 0)
        return Status::error(where + ": NV12 needs an even height, got " + std::to_string(format.height));
    if (isCompressed(format.fourcc)) {
        if (format.bytesPerLine != 0)
            return Status::error(where + ": compressed format " + fourccName(format.fourcc) +
                                 " cannot have bytes per line " + std::to_string(format.bytesPerLine));
        return Status::ok();
    }
    const std::uint32_t minimum = minBytesPerLine(format.fourcc, format.width);
    // Drivers pad lines for alignment, never by more than a few times the row itself.
    if (format.bytesPerLine < minimum || format.bytesPerLine > 4 * minimum + 4096)
        return Status::error(where + ": bytes per line " + std::to_string(format.bytesPerLine) + " does not fit " +
                             std::to_string(format.width) + " pixels of " + fourccName(format.fourcc) +
                             " (at least " + std::to_string(minimum) + ")");
    return Status::ok();
}

}  // namespace aam::capture
