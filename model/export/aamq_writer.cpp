#include "aamq_writer.h"

#include "aamrt/crc32.h"
#include "aamrt/format.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>

namespace aam::aamq {

namespace {

namespace fmt = aamrt::format;

class Bytes {
public:
    void pad(std::size_t align)
    {
        while (data_.size() % align)
            data_.push_back(0);
    }
    template <class T>
    void put(const T& v)
    {
        const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
        data_.insert(data_.end(), p, p + sizeof v);
    }
    template <class T>
    void putAll(const std::vector<T>& values)
    {
        for (const T& v : values)
            put(v);
    }
    std::size_t size() const { return data_.size(); }
    std::vector<std::uint8_t>& data() { return data_; }

private:
    std::vector<std::uint8_t> data_;
};

void require(bool ok, const char* what)
{
    if (!ok)
        throw std::invalid_argument(std::string("aamq writer: ") + what);
}

void putU32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) { std::memcpy(b.data() + at, &v, 4); }
void putF32(std::vector<std::uint8_t>& b, std::size_t at, float v) { std::memcpy(b.data() + at, &v, 4); }

void putCodes(Bytes& out, const std::int32_t* codes, std::size_t count, int bits)
{
    for (std::size_t i = 0; i < count; ++i) {
        if (bits == 8)
            out.put(std::int8_t(codes[i]));
        else if (bits == 16)
            out.put(std::int16_t(codes[i]));
        else
            out.put(codes[i]);
    }
}

struct CopyRun {
    std::uint16_t x, y, length;
    std::uint32_t sample;
};

// Pixels in row order; a pixel right of the previous one whose sample follows the previous
// sample extends the run (dense sampling numbers samples row by row, so rows become runs).
std::vector<CopyRun> copyRuns(std::vector<CopyPixel> pixels)
{
    std::sort(pixels.begin(), pixels.end(), [](const CopyPixel& a, const CopyPixel& b) {
        return a.y != b.y ? a.y < b.y : a.x < b.x;
    });
    std::vector<CopyRun> runs;
    for (const CopyPixel& p : pixels) {
        if (!runs.empty()) {
            CopyRun& r = runs.back();
            if (r.y == p.y && r.x + r.length == p.x && r.sample + r.length == p.sample && r.length < 65535) {
                ++r.length;
                continue;
            }
        }
        runs.push_back({p.x, p.y, 1, p.sample});
    }
    return runs;
}

struct BlendTables {
    struct Run {
        std::uint16_t x, y, length;
        std::uint32_t first;
    };
    struct Entry {
        std::uint32_t triangle;
        std::uint16_t w0, w1;
    };
    std::vector<Run> runs;
    std::vector<std::array<std::uint32_t, 3>> triangles;
    std::vector<Entry> entries;
    int index_bits = 16;
};

// Pixels in raster order; one entry per pixel, entry k for the k-th pixel, so runs (pixels right
// of each other in a row) have contiguous entries. A subdivided model's blend pixels share the
// few thousand triangles of the subdivided mesh: a triangle table and 6-byte entries take about a
// third of version 1's 24 bytes per pixel.
BlendTables blendTables(std::vector<BlendPixel> pixels, std::uint32_t samples, int index_bits)
{
    std::sort(pixels.begin(), pixels.end(), [](const BlendPixel& a, const BlendPixel& b) {
        return a.y != b.y ? a.y < b.y : a.x < b.x;
    });
    BlendTables t;
    std::map<std::array<std::uint32_t, 3>, std::uint32_t> triangle_of;
    for (const BlendPixel& p : pixels) {
        require(p.weight[0] + p.weight[1] + p.weight[2] == fmt::kWeightOne, "blend weights must sum to 32768");
        for (std::uint32_t s : p.sample)
            require(s < samples, "blend sample index beyond the samples");
        const auto [it, added] = triangle_of.emplace(p.sample, std::uint32_t(t.triangles.size()));
        if (added)
            t.triangles.push_back(p.sample);
        const std::uint32_t entry = std::uint32_t(t.entries.size());
        t.entries.push_back({it->second, p.weight[0], p.weight[1]});
        if (!t.runs.empty()) {
            BlendTables::Run& r = t.runs.back();
            require(r.y != p.y || r.x + r.length <= p.x, "two blend pixels at the same place");
            if (r.y == p.y && r.x + r.length == p.x && r.length < 65535) {
                ++r.length;
                continue;
            }
        }
        t.runs.push_back({p.x, p.y, 1, entry});
    }
    const bool fits16 = samples <= 65536 && t.triangles.size() <= 65536;  // every index < 65536
    t.index_bits = index_bits ? index_bits : (fits16 ? 16 : 32);
    require(t.index_bits == 32 || (t.index_bits == 16 && fits16), "blend index bits must be 16 (when indices fit) or 32");
    return t;
}

template <class I>
void putBlend(Bytes& out, const BlendTables& t, bool triangles)
{
    if (triangles)
        for (const auto& tri : t.triangles)
            for (std::uint32_t s : tri)
                out.put(I(s));
    else
        for (const auto& e : t.entries)
            out.put(I(e.triangle)), out.put(e.w0), out.put(e.w1);
}

}  // namespace

void quantizeColumns(const double* values, int rows, int modes, int bits, std::vector<float>& scales,
                     std::vector<std::int32_t>& codes)
{
    const double code_max = bits == 8 ? 127.0 : bits == 16 ? 32767.0 : 2147483647.0;
    scales.assign(std::size_t(modes), 0.0f);
    codes.assign(std::size_t(rows) * modes, 0);
    for (int j = 0; j < modes; ++j) {
        const double* col = values + std::size_t(j) * rows;
        double peak = 0;
        for (int i = 0; i < rows; ++i)
            peak = std::fmax(peak, std::fabs(col[i]));
        if (peak == 0)
            continue;
        const float scale = float(peak / code_max);
        scales[std::size_t(j)] = scale;
        for (int i = 0; i < rows; ++i) {
            const double q = std::nearbyint(col[i] / double(scale));  // the float scale, as the device uses it
            codes[std::size_t(j) * rows + i] = std::int32_t(std::fmax(-code_max, std::fmin(code_max, q)));
        }
    }
}

std::vector<std::uint8_t> write(const Content& c)
{
    const std::size_t m = std::size_t(c.modes), n2 = 2 * std::size_t(c.points);
    const std::size_t length = std::size_t(c.samples) * c.channels;
    const std::size_t padded = fmt::paddedTextureLength(std::uint64_t(c.channels), std::uint64_t(c.samples));
    require(c.channels == 1 || c.channels == 3, "channels must be 1 or 3");
    require(c.mode_sd.size() == m && c.shape_scale.size() == m && c.texture_scale.size() == m, "per-mode arrays");
    require(c.shape_mean.size() == n2 && c.ref_shape.size() == n2 && c.shape_basis.size() == m * n2, "shape arrays");
    require(c.texture_mean.size() == length && c.texture_basis.size() == m * length, "texture arrays");
    for (const auto& e : c.expressions)
        require(!e.name.empty() && e.name.size() < fmt::kExpressionNameBytes && e.c.size() == m, "expression");
    require(c.head3d.empty() || c.head3d.size() == fmt::kHead3dHeaderFloats + (m + 1) * std::size_t(c.points), "head3d");
    require(c.c_by_angles.empty() || (!c.head3d.empty() && c.c_by_angles.size() == 3 * m), "c_by_angles");
    const std::uint32_t section_count =
        fmt::kRequiredSections + (c.head3d.empty() ? 0 : 1) + (c.c_by_angles.empty() ? 0 : 1);

    Bytes out;
    out.data().resize(fmt::kHeaderBytes + section_count * fmt::kSectionEntryBytes, 0);
    struct Entry {
        std::uint32_t id, offset, bytes;
    };
    std::vector<Entry> entries;
    auto section = [&](fmt::SectionId id, auto&& emit) {
        out.pad(fmt::kSectionAlign);
        const std::size_t start = out.size();
        emit();
        entries.push_back({std::uint32_t(id), std::uint32_t(start), std::uint32_t(out.size() - start)});
    };
    section(fmt::SectionId::ModeSd, [&] { out.putAll(c.mode_sd); });
    section(fmt::SectionId::ShapeMean, [&] { out.putAll(c.shape_mean); });
    section(fmt::SectionId::ShapeScale, [&] { out.putAll(c.shape_scale); });
    section(fmt::SectionId::ShapeBasis, [&] { putCodes(out, c.shape_basis.data(), c.shape_basis.size(), c.shape_bits); });
    section(fmt::SectionId::TextureMean, [&] {
        for (std::size_t i = 0; i < padded; ++i) {
            const std::uint16_t v = i < length ? c.texture_mean[i] : 0;
            if (c.mean_bits == 8)
                out.put(std::uint8_t(v));
            else
                out.put(v);
        }
    });
    section(fmt::SectionId::TextureScale, [&] { out.putAll(c.texture_scale); });
    section(fmt::SectionId::TextureBasis, [&] {
        // Blocked: for each block of kTextureBlock values, every mode's slice of that block.
        std::vector<std::int32_t> block(fmt::kTextureBlock);
        for (std::size_t b = 0; b < padded; b += fmt::kTextureBlock)
            for (std::size_t j = 0; j < m; ++j) {
                for (std::size_t k = 0; k < fmt::kTextureBlock; ++k)
                    block[k] = b + k < length ? c.texture_basis[j * length + b + k] : 0;
                putCodes(out, block.data(), block.size(), c.texture_bits);
            }
    });
    section(fmt::SectionId::Triangles, [&] {
        for (const auto& t : c.triangles)
            out.put(t);
    });
    section(fmt::SectionId::RefShape, [&] { out.putAll(c.ref_shape); });
    const auto runs = copyRuns(c.copy_pixels);
    section(fmt::SectionId::CopyPixels, [&] {
        for (const auto& r : runs) {
            out.put(r.x), out.put(r.y), out.put(r.length), out.put(std::uint16_t(0)), out.put(r.sample);
        }
    });
    const BlendTables blend = blendTables(c.blend_pixels, std::uint32_t(c.samples), c.blend_index_bits);
    section(fmt::SectionId::BlendRuns, [&] {
        for (const auto& r : blend.runs)
            out.put(r.x), out.put(r.y), out.put(r.length), out.put(std::uint16_t(0)), out.put(r.first);
    });
    section(fmt::SectionId::Expressions, [&] {
        for (const auto& e : c.expressions) {
            char name[fmt::kExpressionNameBytes] = {};
            std::memcpy(name, e.name.data(), e.name.size());
            out.put(name);
            out.putAll(e.c);
        }
    });
    for (bool triangles : {true, false})
        section(triangles ? fmt::SectionId::BlendTriangles : fmt::SectionId::BlendEntries, [&] {
            if (blend.index_bits == 16)
                putBlend<std::uint16_t>(out, blend, triangles);
            else
                putBlend<std::uint32_t>(out, blend, triangles);
        });
    if (!c.head3d.empty())
        section(fmt::SectionId::Head3d, [&] { out.putAll(c.head3d); });
    if (!c.c_by_angles.empty())
        section(fmt::SectionId::CByAngles, [&] { out.putAll(c.c_by_angles); });
    out.pad(fmt::kSectionAlign);

    std::vector<std::uint8_t>& b = out.data();
    namespace h = fmt::header;
    std::memcpy(b.data(), fmt::kMagic, sizeof fmt::kMagic);
    putU32(b, h::kVersionOffset, fmt::kVersion);
    putU32(b, h::kEndianOffset, fmt::kEndianTag);
    putU32(b, h::kHeaderBytesOffset, fmt::kHeaderBytes);
    putU32(b, h::kFileBytesOffset, std::uint32_t(b.size()));
    putU32(b, h::kSectionCountOffset, section_count);
    putU32(b, h::kChannels, std::uint32_t(c.channels));
    putU32(b, h::kPointCount, std::uint32_t(c.points));
    putU32(b, h::kTriangleCount, std::uint32_t(c.triangles.size()));
    putU32(b, h::kModeCount, std::uint32_t(c.modes));
    putU32(b, h::kSampleCount, std::uint32_t(c.samples));
    putU32(b, h::kRefWidth, std::uint32_t(c.ref_width));
    putU32(b, h::kRefHeight, std::uint32_t(c.ref_height));
    putU32(b, h::kCopyPixelCount, std::uint32_t(runs.size()));
    putU32(b, h::kBlendEntryCount, std::uint32_t(blend.entries.size()));
    putU32(b, h::kBlendRunCount, std::uint32_t(blend.runs.size()));
    putU32(b, h::kBlendTriangleCount, std::uint32_t(blend.triangles.size()));
    putU32(b, h::kBlendIndexBits, std::uint32_t(blend.index_bits));
    putU32(b, h::kShapeBasisBits, std::uint32_t(c.shape_bits));
    putU32(b, h::kTextureBasisBits, std::uint32_t(c.texture_bits));
    putU32(b, h::kTextureMeanBits, std::uint32_t(c.mean_bits));
    putU32(b, h::kExpressionCount, std::uint32_t(c.expressions.size()));
    putU32(b, h::kSampling, c.subdivided ? 1 : 0);
    putU32(b, h::kTextureBlockOffset, fmt::kTextureBlock);
    putF32(b, h::kAnchorX, c.anchor_x);
    putF32(b, h::kAnchorY, c.anchor_y);
    putF32(b, h::kBoxWidth, c.box_width);
    putF32(b, h::kBoxHeight, c.box_height);
    for (std::size_t i = 0; i < entries.size(); ++i) {
        const std::size_t at = fmt::kHeaderBytes + i * fmt::kSectionEntryBytes;
        putU32(b, at, entries[i].id);
        putU32(b, at + 4, entries[i].offset);
        putU32(b, at + 8, entries[i].bytes);
        putU32(b, at + 12, aamrt::crc32(b.data() + entries[i].offset, entries[i].bytes));
    }
    putU32(b, h::kTableCrcOffset, aamrt::crc32(b.data() + fmt::kHeaderBytes, section_count * fmt::kSectionEntryBytes));
    putU32(b, h::kHeaderCrcOffset, aamrt::crc32(b.data(), h::kHeaderCrcOffset));
    return b;
}

}  // namespace aam::aamq
