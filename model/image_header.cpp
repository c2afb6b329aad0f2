#include "image_header.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstdint>
#include <fstream>

namespace aam {

namespace {

std::uint32_t bigEndian(const unsigned char* p, int bytes)
{
    std::uint32_t v = 0;
    for (int i = 0; i < bytes; ++i)
        v = v << 8 | p[i];
    return v;
}

std::int32_t littleEndian32(const unsigned char* p)
{
    return std::int32_t(std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
                        std::uint32_t(p[3]) << 24);
}

bool readExactly(std::istream& in, unsigned char* out, std::streamsize n)
{
    return bool(in.read(reinterpret_cast<char*>(out), n));
}

// PNG: the IHDR chunk comes first, right after the 8-byte signature.
std::optional<cv::Size> pngSize(std::istream& in)
{
    unsigned char h[24];
    if (!readExactly(in, h, sizeof h) || std::string(reinterpret_cast<char*>(h + 12), 4) != "IHDR")
        return std::nullopt;
    return cv::Size(int(std::min<std::uint32_t>(bigEndian(h + 16, 4), INT32_MAX)),
                    int(std::min<std::uint32_t>(bigEndian(h + 20, 4), INT32_MAX)));
}

// JPEG: segments are walked by their lengths (EXIF and thumbnails come first) to the first
// start-of-frame marker, which holds the height and width.
std::optional<cv::Size> jpegSize(std::istream& in)
{
    in.seekg(2);
    for (int segment = 0; segment < 1000; ++segment) {
        unsigned char marker[2];
        if (!readExactly(in, marker, 2) || marker[0] != 0xFF)
            return std::nullopt;
        const unsigned char m = marker[1];
        if (m == 0xFF) {  // fill byte
            in.seekg(-1, std::ios::cur);
            continue;
        }
        if (m == 0x01 || (m >= 0xD0 && m <= 0xD7))  // no length
            continue;
        unsigned char length[2];
        if (!readExactly(in, length, 2))
            return std::nullopt;
        const bool frame = m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
        if (frame) {
            unsigned char f[5];
            if (!readExactly(in, f, sizeof f))
                return std::nullopt;
            return cv::Size(int(bigEndian(f + 3, 2)), int(bigEndian(f + 1, 2)));
        }
        const std::uint32_t skip = bigEndian(length, 2);
        if (skip < 2)
            return std::nullopt;
        in.seekg(std::streamoff(skip - 2), std::ios::cur);
    }
    return std::nullopt;
}

// BMP: width and height (negative for top-down rows) at bytes 18 and 22 of the info header.
std::optional<cv::Size> bmpSize(std::istream& in)
{
    unsigned char h[26];
    if (!readExactly(in, h, sizeof h))
        return std::nullopt;
    const std::int64_t w = littleEndian32(h + 18), hh = littleEndian32(h + 22);
    return cv::Size(int(std::min<std::int64_t>(std::abs(w), INT32_MAX)),
                    int(std::min<std::int64_t>(std::abs(hh), INT32_MAX)));
}

// PNM: "P5 W H ..." in text, comments from '#' to the end of a line.
std::optional<cv::Size> pnmSize(std::istream& in)
{
    in.seekg(2);
    long long values[2];
    for (long long& v : values) {
        int c = in.get();
        while (c != EOF && (std::isspace(c) || c == '#')) {
            if (c == '#')
                while (c != EOF && c != '\n')
                    c = in.get();
            c = in.get();
        }
        if (c == EOF || !std::isdigit(c))
            return std::nullopt;
        for (v = 0; c != EOF && std::isdigit(c) && v < INT32_MAX; c = in.get())
            v = v * 10 + (c - '0');
    }
    return cv::Size(int(std::min<long long>(values[0], INT32_MAX)), int(std::min<long long>(values[1], INT32_MAX)));
}

}  // namespace

std::optional<cv::Size> imageSizeFromHeader(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    unsigned char magic[8] = {};
    if (!readExactly(in, magic, sizeof magic))
        return std::nullopt;
    in.seekg(0);
    if (magic[0] == 0x89 && magic[1] == 'P' && magic[2] == 'N' && magic[3] == 'G')
        return pngSize(in);
    if (magic[0] == 0xFF && magic[1] == 0xD8)
        return jpegSize(in);
    if (magic[0] == 'B' && magic[1] == 'M')
        return bmpSize(in);
    if (magic[0] == 'P' && magic[1] >= '1' && magic[1] <= '6')
        return pnmSize(in);
    return std::nullopt;
}

}  // namespace aam
