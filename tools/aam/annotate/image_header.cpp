#include "image_header.h"

#include <cctype>
#include <fstream>
#include <string>

namespace aam::annotate {

namespace {

using Bytes = std::string;

long long bigEndian(const Bytes& b, std::size_t at, int n)
{
    long long v = 0;
    for (int k = 0; k < n; ++k)
        v = (v << 8) | (unsigned char)b[at + std::size_t(k)];
    return v;
}

long long littleEndian(const Bytes& b, std::size_t at, int n)
{
    long long v = 0;
    for (int k = n - 1; k >= 0; --k)
        v = (v << 8) | (unsigned char)b[at + std::size_t(k)];
    return v;
}

std::optional<HeaderSize> png(const Bytes& b)
{
    if (b.size() < 24 || b.compare(12, 4, "IHDR") != 0)
        return std::nullopt;
    return HeaderSize{bigEndian(b, 16, 4), bigEndian(b, 20, 4)};
}

// The frame header (SOF0-SOF15 but DHT, JPG and DAC) follows any number of other segments.
std::optional<HeaderSize> jpeg(std::ifstream& in)
{
    in.seekg(2);
    for (;;) {
        int c = in.get();
        if (c != 0xff)
            return std::nullopt;
        int marker = in.get();
        while (marker == 0xff)
            marker = in.get();
        if (marker == EOF || marker == 0xd9 || marker == 0xda)
            return std::nullopt;
        if (marker == 0x01 || (marker >= 0xd0 && marker <= 0xd7))
            continue;  // markers without a length
        Bytes len(2, '\0');
        if (!in.read(len.data(), 2))
            return std::nullopt;
        const long long length = bigEndian(len, 0, 2);
        if (length < 2)
            return std::nullopt;
        const bool frame = marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc;
        if (frame) {
            Bytes sof(5, '\0');
            if (!in.read(sof.data(), 5))
                return std::nullopt;
            return HeaderSize{bigEndian(sof, 3, 2), bigEndian(sof, 1, 2)};
        }
        in.seekg(length - 2, std::ios::cur);
    }
}

std::optional<HeaderSize> bmp(const Bytes& b)
{
    if (b.size() < 26)
        return std::nullopt;
    if (littleEndian(b, 14, 4) == 12)  // OS/2 header: 16-bit sizes
        return HeaderSize{littleEndian(b, 18, 2), littleEndian(b, 20, 2)};
    long long height = littleEndian(b, 22, 4);
    if (height >= 0x80000000LL)
        height = 0x100000000LL - height;  // top-down rows: a negative height
    return HeaderSize{littleEndian(b, 18, 4), height};
}

// "P5 640 480 255": whitespace and # comments between the fields.
std::optional<HeaderSize> pnm(const Bytes& b)
{
    std::size_t at = 2;
    long long fields[2] = {0, 0};
    for (long long& field : fields) {
        for (;;) {
            while (at < b.size() && std::isspace((unsigned char)b[at]))
                ++at;
            if (at < b.size() && b[at] == '#') {
                while (at < b.size() && b[at] != '\n')
                    ++at;
                continue;
            }
            break;
        }
        if (at >= b.size() || !std::isdigit((unsigned char)b[at]))
            return std::nullopt;
        for (; at < b.size() && std::isdigit((unsigned char)b[at]) && field < (1LL << 40); ++at)
            field = field * 10 + (b[at] - '0');
    }
    return HeaderSize{fields[0], fields[1]};
}

}  // namespace

std::optional<HeaderSize> readHeaderSize(const std::filesystem::path& path)
{
    std::ifstream in(path, std::ios::binary);
    Bytes head(256, '\0');
    in.read(head.data(), std::streamsize(head.size()));
    head.resize(std::size_t(in.gcount()));
    in.clear();
    if (head.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0)
        return png(head);
    if (head.size() >= 3 && (unsigned char)head[0] == 0xff && (unsigned char)head[1] == 0xd8)
        return jpeg(in);
    if (head.compare(0, 2, "BM") == 0)
        return bmp(head);
    if (head.size() >= 2 && head[0] == 'P' && head[1] >= '1' && head[1] <= '6')
        return pnm(head);
    return std::nullopt;
}

}  // namespace aam::annotate
