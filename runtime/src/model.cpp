// The .aamq loader: every offset, size, index and number is checked before the model is used,
// so a hostile file gets a Status and a message, never an out-of-bounds read.
#include "aamrt/model.h"

#include "aamrt/crc32.h"
#include "aamrt/format.h"
#include "diagnostic.h"
#include "fixed_point.h"

#include <bit>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>

namespace aamrt {

namespace {

using namespace format;

// Limits on dimensions: generous for any face model, small enough that no size computation
// below can overflow 64 bits and no index overflows the fixed-point ranges.
constexpr std::uint32_t kMaxPoints = 4096;
constexpr std::uint32_t kMaxTriangles = 16384;
constexpr std::uint32_t kMaxModes = 1024;
constexpr std::uint32_t kMaxSamples = 1u << 24;
constexpr std::uint32_t kMaxReferenceSide = 4096;
constexpr std::uint32_t kMaxExpressions = 4096;
constexpr float kMaxReferenceCoordinate = 16384.0f;  // pixels; 2^30 in the Q16 shape mean

std::uint32_t readU32(const std::uint8_t* p)
{
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
}

float readF32(const std::uint8_t* p)
{
    float v;
    std::memcpy(&v, p, 4);
    return v;
}

struct Dimensions {
    std::uint32_t channels, points, triangles, modes, samples, width, height;
    std::uint32_t copy_count, shape_bits, texture_bits, mean_bits, expressions;
    std::uint32_t blend_runs, blend_triangles, blend_entries, blend_index_bits;
    std::uint32_t sampling;
    std::uint64_t texture_length;
};

struct Check {
    const char* name;
    std::uint32_t value, low, high;
};

Status readDimensions(const std::uint8_t* h, Dimensions& d, Diagnostic* diagnostic)
{
    d.channels = readU32(h + header::kChannels);
    d.points = readU32(h + header::kPointCount);
    d.triangles = readU32(h + header::kTriangleCount);
    d.modes = readU32(h + header::kModeCount);
    d.samples = readU32(h + header::kSampleCount);
    d.width = readU32(h + header::kRefWidth);
    d.height = readU32(h + header::kRefHeight);
    d.copy_count = readU32(h + header::kCopyPixelCount);
    d.blend_entries = readU32(h + header::kBlendEntryCount);
    d.blend_runs = readU32(h + header::kBlendRunCount);
    d.blend_triangles = readU32(h + header::kBlendTriangleCount);
    d.blend_index_bits = readU32(h + header::kBlendIndexBits);
    d.shape_bits = readU32(h + header::kShapeBasisBits);
    d.texture_bits = readU32(h + header::kTextureBasisBits);
    d.mean_bits = readU32(h + header::kTextureMeanBits);
    d.expressions = readU32(h + header::kExpressionCount);
    d.sampling = readU32(h + header::kSampling);
    const Check checks[] = {
        {"channels", d.channels, 1, 3},
        {"point count", d.points, 3, kMaxPoints},
        {"triangle count", d.triangles, 1, kMaxTriangles},
        {"mode count", d.modes, 1, kMaxModes},
        {"sample count", d.samples, 1, kMaxSamples},
        {"reference width", d.width, 1, kMaxReferenceSide},
        {"reference height", d.height, 1, kMaxReferenceSide},
        {"expression count", d.expressions, 0, kMaxExpressions},
        {"sampling", d.sampling, 0, 1},
        {"texture block", readU32(h + header::kTextureBlockOffset), kTextureBlock, kTextureBlock},
    };
    for (const Check& c : checks)
        if (c.value < c.low || c.value > c.high)
            return report(diagnostic, Status::BadDimension, "header: %s %u out of range [%u, %u]", c.name,
                          unsigned(c.value), unsigned(c.low), unsigned(c.high));
    if (d.channels == 2)
        return report(diagnostic, Status::BadDimension, "header: channels must be 1 or 3, not 2");
    if (d.shape_bits != 8 && d.shape_bits != 16 && d.shape_bits != 32)
        return report(diagnostic, Status::BadDimension, "header: shape basis bits %u must be 8, 16 or 32",
                      unsigned(d.shape_bits));
    const Check bits[] = {{"texture basis bits", d.texture_bits, 8, 16}, {"texture mean bits", d.mean_bits, 8, 16}};
    for (const Check& c : bits)
        if (c.value != 8 && c.value != 16)
            return report(diagnostic, Status::BadDimension, "header: %s %u must be 8 or 16", c.name, unsigned(c.value));
    if (d.blend_index_bits != 16 && d.blend_index_bits != 32)
        return report(diagnostic, Status::BadDimension, "header: blend index bits %u must be 16 or 32",
                      unsigned(d.blend_index_bits));
    const std::uint64_t pixels = std::uint64_t(d.width) * d.height;
    if (std::uint64_t(d.copy_count) + d.blend_entries > pixels)
        return report(diagnostic, Status::BadDimension,
                      "header: %u copy runs + %u blend entries exceed the %ux%u reference frame", unsigned(d.copy_count),
                      unsigned(d.blend_entries), unsigned(d.width), unsigned(d.height));
    // Every run holds at least one entry and every entry one triangle, so neither count can
    // exceed the entry count (this also bounds the sections' sizes).
    if (d.blend_runs > d.blend_entries || d.blend_triangles > d.blend_entries)
        return report(diagnostic, Status::BadDimension,
                      "header: %u blend runs or %u blend triangles exceed the %u blend entries", unsigned(d.blend_runs),
                      unsigned(d.blend_triangles), unsigned(d.blend_entries));
    d.texture_length = paddedTextureLength(d.channels, d.samples);
    return Status::Ok;
}

std::uint64_t expectedSectionBytes(std::uint32_t id, const Dimensions& d)
{
    const std::uint64_t m = d.modes, n2 = 2ull * d.points;
    switch (static_cast<SectionId>(id)) {
    case SectionId::ModeSd: return 4 * m;
    case SectionId::ShapeMean: return 4 * n2;
    case SectionId::ShapeScale: return 4 * m;
    case SectionId::ShapeBasis: return (d.shape_bits / 8) * m * n2;
    case SectionId::TextureMean: return (d.mean_bits / 8) * d.texture_length;
    case SectionId::TextureScale: return 4 * m;
    case SectionId::TextureBasis: return (d.texture_bits / 8) * m * d.texture_length;
    case SectionId::Triangles: return 6ull * d.triangles;
    case SectionId::RefShape: return 4 * n2;
    case SectionId::CopyPixels: return kCopyRunBytes * d.copy_count;
    case SectionId::BlendRuns: return kBlendRunBytes * d.blend_runs;
    case SectionId::Expressions: return (kExpressionNameBytes + 4 * m) * d.expressions;
    case SectionId::BlendTriangles: return blendTriangleBytes(d.blend_index_bits) * d.blend_triangles;
    case SectionId::BlendEntries: return blendEntryBytes(d.blend_index_bits) * d.blend_entries;
    case SectionId::Head3d: return 4 * (kHead3dHeaderFloats + d.points + m * d.points);
    case SectionId::CByAngles: return 4 * 3 * m;
    }
    return 0;
}

struct SectionEntry {
    std::uint32_t offset = 0, bytes = 0;
};

Status readSectionTable(const std::uint8_t* file, std::uint64_t file_bytes, std::uint32_t count,
                        const Dimensions& d, SectionEntry (&entries)[kSectionKinds + 1], Diagnostic* diagnostic)
{
    const std::uint64_t table_end = kHeaderBytes + std::uint64_t(count) * kSectionEntryBytes;
    bool seen[kSectionKinds + 1] = {};
    for (std::uint32_t i = 0; i < count; ++i) {
        const std::uint8_t* e = file + kHeaderBytes + i * kSectionEntryBytes;
        const std::uint32_t id = readU32(e), offset = readU32(e + 4), bytes = readU32(e + 8), crc = readU32(e + 12);
        if (id < 1 || id > kSectionKinds)
            return report(diagnostic, Status::BadSectionTable, "section table entry %u: unknown section id %u",
                          unsigned(i), unsigned(id));
        if (seen[id])
            return report(diagnostic, Status::BadSectionTable, "section %s appears twice", sectionName(id));
        seen[id] = true;
        if (offset % kSectionAlign != 0)
            return report(diagnostic, Status::SectionMisaligned, "section %s at offset %u is not 16-byte aligned",
                          sectionName(id), unsigned(offset));
        if (offset < table_end || std::uint64_t(offset) + bytes > file_bytes)
            return report(diagnostic, Status::SectionOutOfBounds,
                          "section %s (offset %u, %u bytes) lies outside the data area [%llu, %llu)", sectionName(id),
                          unsigned(offset), unsigned(bytes), (unsigned long long)table_end,
                          (unsigned long long)file_bytes);
        const std::uint64_t expected = expectedSectionBytes(id, d);
        if (bytes != expected)
            return report(diagnostic, Status::SectionSize, "section %s has %u bytes, the header's dimensions need %llu",
                          sectionName(id), unsigned(bytes), (unsigned long long)expected);
        const std::uint32_t actual = crc32(file + offset, bytes);
        if (actual != crc)
            return report(diagnostic, Status::SectionCrc, "section %s: CRC32 %08x, stored %08x (corrupt data)",
                          sectionName(id), unsigned(actual), unsigned(crc));
        entries[id] = {offset, bytes};
    }
    for (std::uint32_t id = 1; id <= kRequiredSections; ++id)
        if (!seen[id])
            return report(diagnostic, Status::BadSectionTable, "section %s is missing", sectionName(id));
    for (std::uint32_t a = 1; a <= kSectionKinds; ++a)
        for (std::uint32_t b = a + 1; b <= kSectionKinds; ++b) {
            const SectionEntry &x = entries[a], &y = entries[b];
            if (x.bytes && y.bytes && x.offset < y.offset + y.bytes && y.offset < x.offset + x.bytes)
                return report(diagnostic, Status::SectionOutOfBounds, "sections %s and %s overlap", sectionName(a),
                              sectionName(b));
        }
    return Status::Ok;
}

bool allFinite(const float* v, std::size_t count, float low, float high)
{
    for (std::size_t i = 0; i < count; ++i)
        if (!(v[i] >= low && v[i] <= high))  // also false for NaN
            return false;
    return true;
}

template <class T>
T at(const std::uint8_t* p)
{
    T v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

// An index of the blend tables, 16 or 32 bits as the header says.
std::uint32_t blendIndex(const std::uint8_t* p, std::uint32_t bits)
{
    return bits == 16 ? at<std::uint16_t>(p) : at<std::uint32_t>(p);
}

// BLEND_RUNS in raster order with contiguous entries (so every entry is used by exactly one
// pixel and no two runs cover the same pixel), BLEND_TRIANGLES' samples < S, BLEND_ENTRIES'
// triangles < the triangle count and w0 + w1 <= 32768 (w2, the rest, is then >= 0).
Status checkBlendTables(const Model::Sections& s, const Dimensions& d, Diagnostic* diagnostic)
{
    std::uint64_t next_entry = 0, end_position = 0;  // raster position just after the previous run
    for (std::uint32_t i = 0; i < d.blend_runs; ++i) {
        const std::uint8_t* e = s.blend_runs + std::size_t(i) * kBlendRunBytes;
        const std::uint32_t x = at<std::uint16_t>(e), y = at<std::uint16_t>(e + 2), length = at<std::uint16_t>(e + 4);
        const std::uint32_t first = at<std::uint32_t>(e + 8);
        if (length == 0 || x + length > d.width || y >= d.height || at<std::uint16_t>(e + 6))
            return report(diagnostic, Status::BadContent, "BLEND_RUNS: run %u outside the frame, empty or not zero-padded",
                          unsigned(i));
        const std::uint64_t position = std::uint64_t(y) * d.width + x;
        if (position < end_position)
            return report(diagnostic, Status::BadContent,
                          "BLEND_RUNS: run %u at (%u, %u) overlaps or precedes the previous run (runs go in raster order)",
                          unsigned(i), unsigned(x), unsigned(y));
        if (first != next_entry)
            return report(diagnostic, Status::BadContent,
                          "BLEND_RUNS: run %u starts at entry %u, the runs before it end at entry %llu (entries must be contiguous)",
                          unsigned(i), unsigned(first), (unsigned long long)next_entry);
        next_entry += length;
        end_position = position + length;
    }
    if (next_entry != d.blend_entries)
        return report(diagnostic, Status::BadContent, "BLEND_RUNS: the runs cover %llu entries, the header says %u",
                      (unsigned long long)next_entry, unsigned(d.blend_entries));
    const std::uint32_t bits = d.blend_index_bits, index_bytes = bits / 8;
    for (std::uint32_t i = 0; i < 3 * d.blend_triangles; ++i) {
        const std::uint32_t sample = blendIndex(s.blend_triangles + std::size_t(i) * index_bytes, bits);
        if (sample >= d.samples)
            return report(diagnostic, Status::BadContent, "BLEND_TRIANGLES: triangle %u uses sample %u of %u",
                          unsigned(i / 3), unsigned(sample), unsigned(d.samples));
    }
    for (std::uint32_t i = 0; i < d.blend_entries; ++i) {
        const std::uint8_t* e = s.blend_entries + std::size_t(i) * blendEntryBytes(bits);
        const std::uint32_t triangle = blendIndex(e, bits);
        const std::uint32_t w0 = at<std::uint16_t>(e + index_bytes), w1 = at<std::uint16_t>(e + index_bytes + 2);
        if (triangle >= d.blend_triangles)
            return report(diagnostic, Status::BadContent, "BLEND_ENTRIES: entry %u uses triangle %u of %u", unsigned(i),
                          unsigned(triangle), unsigned(d.blend_triangles));
        if (w0 + w1 > kWeightOne)
            return report(diagnostic, Status::BadContent, "BLEND_ENTRIES: entry %u has weights %u + %u above %u",
                          unsigned(i), unsigned(w0), unsigned(w1), unsigned(kWeightOne));
    }
    return Status::Ok;
}

// HEAD_3D: a rotation (orthonormal, not a mirror), depths within the reference frame's range,
// zero reserved floats. Absent is fine.
Status checkHead3d(const float* head, const Dimensions& d, Diagnostic* diagnostic)
{
    if (!head)
        return Status::Ok;
    const float big = kMaxReferenceCoordinate;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            double dot = 0;  // row r . row c of the rotation
            for (int k = 0; k < 3; ++k)
                dot += double(head[3 * r + k]) * double(head[3 * c + k]);
            if (!(std::fabs(dot - (r == c ? 1.0 : 0.0)) < 1e-3))
                return report(diagnostic, Status::BadContent, "HEAD_3D: the rotation is not orthonormal");
        }
    const float* R = head;
    const double det = double(R[0]) * (double(R[4]) * R[8] - double(R[5]) * R[7]) -
                       double(R[1]) * (double(R[3]) * R[8] - double(R[5]) * R[6]) +
                       double(R[2]) * (double(R[3]) * R[7] - double(R[4]) * R[6]);
    if (!(det > 0))
        return report(diagnostic, Status::BadContent, "HEAD_3D: the rotation is a mirror image");
    if (!allFinite(head + 9, 1, -big, big))
        return report(diagnostic, Status::BadContent, "HEAD_3D: the pivot depth is not finite or beyond +-%g", double(big));
    for (std::uint32_t i = 10; i < kHead3dHeaderFloats; ++i)
        if (head[i] != 0.0f)
            return report(diagnostic, Status::BadContent, "HEAD_3D: reserved value %u is not zero", unsigned(i));
    if (!allFinite(head + kHead3dHeaderFloats, std::size_t(d.points) * (1 + d.modes), -big, big))
        return report(diagnostic, Status::BadContent, "HEAD_3D: a depth is not finite or beyond +-%g", double(big));
    return Status::Ok;
}

}  // namespace

float Model::modeSd(int mode) const
{
    return loaded_ && mode >= 0 && mode < modes_ ? s_.mode_sd[mode] : 0.0f;
}

const char* Model::expressionName(int index) const
{
    if (!loaded_ || index < 0 || index >= expressions_)
        return nullptr;
    return reinterpret_cast<const char*>(s_.expressions + std::size_t(index) * (kExpressionNameBytes + 4u * modes_));
}

bool Model::expressionParams(int index, float* c) const
{
    const char* name = expressionName(index);
    if (!name || !c)
        return false;
    std::memcpy(c, name + kExpressionNameBytes, 4u * modes_);
    return true;
}

int Model::findExpression(const char* name) const
{
    for (int i = 0; name && i < expressions_; ++i)
        if (std::strcmp(expressionName(i), name) == 0)
            return i;
    return -1;
}

Status Model::load(const void* data, std::size_t size, Diagnostic* diagnostic)
{
    loaded_ = false;
    if constexpr (std::endian::native != std::endian::little)
        return report(diagnostic, Status::WrongEndianness, "this runtime reads little-endian .aamq files only on little-endian hosts");
    if (!data)
        return report(diagnostic, Status::TooSmall, "no model data (null pointer)");
    if (reinterpret_cast<std::uintptr_t>(data) % kSectionAlign != 0)
        return report(diagnostic, Status::BufferMisaligned, "model buffer at %p is not 16-byte aligned", data);
    const auto* file = static_cast<const std::uint8_t*>(data);
    if (size < kHeaderBytes)
        return report(diagnostic, Status::TooSmall, "%zu bytes, an .aamq header alone is %u", size, unsigned(kHeaderBytes));
    if (std::memcmp(file, kMagic, sizeof kMagic) != 0)
        return report(diagnostic, Status::BadMagic, "not an .aamq model: the first 8 bytes are not the AAMQ magic");
    const std::uint32_t endian = readU32(file + header::kEndianOffset);
    if (endian != kEndianTag)
        return report(diagnostic, Status::WrongEndianness, "endianness tag %08x, expected %08x", unsigned(endian),
                      unsigned(kEndianTag));
    const std::uint32_t version = readU32(file + header::kVersionOffset);
    if (version == 1)
        return report(diagnostic, Status::UnsupportedVersion,
                      "format version 1, this runtime reads version %u: re-export the model with `aam export`",
                      unsigned(kVersion));
    if (version != kVersion)
        return report(diagnostic, Status::UnsupportedVersion, "format version %u, this runtime reads version %u",
                      unsigned(version), unsigned(kVersion));
    if (readU32(file + header::kHeaderBytesOffset) != kHeaderBytes)
        return report(diagnostic, Status::BadHeader, "header size %u, expected %u",
                      unsigned(readU32(file + header::kHeaderBytesOffset)), unsigned(kHeaderBytes));
    const std::uint32_t header_crc = crc32(file, header::kHeaderCrcOffset);
    if (header_crc != readU32(file + header::kHeaderCrcOffset))
        return report(diagnostic, Status::BadHeader, "header CRC32 %08x, stored %08x (corrupt header)",
                      unsigned(header_crc), unsigned(readU32(file + header::kHeaderCrcOffset)));
    for (std::size_t i = header::kReservedBegin; i < header::kHeaderCrcOffset; ++i)
        if (file[i] != 0)
            return report(diagnostic, Status::BadHeader, "reserved header byte %zu is not zero", i);
    const std::uint32_t file_bytes = readU32(file + header::kFileBytesOffset);
    if (file_bytes != size)
        return report(diagnostic, Status::SizeMismatch, "header says %u bytes, buffer has %zu (truncated or extended file)",
                      unsigned(file_bytes), size);
    Dimensions d{};
    if (Status st = readDimensions(file, d, diagnostic); st != Status::Ok)
        return st;
    const std::uint32_t count = readU32(file + header::kSectionCountOffset);
    if (count < kRequiredSections || count > kSectionKinds)
        return report(diagnostic, Status::BadSectionTable,
                      "%u sections, version 2 has %u (or up to %u with HEAD_3D and C_BY_ANGLES)", unsigned(count),
                      unsigned(kRequiredSections), unsigned(kSectionKinds));
    if (kHeaderBytes + std::uint64_t(count) * kSectionEntryBytes > size)
        return report(diagnostic, Status::SizeMismatch, "file ends inside the section table");
    const std::uint32_t table_crc = crc32(file + kHeaderBytes, count * kSectionEntryBytes);
    if (table_crc != readU32(file + header::kTableCrcOffset))
        return report(diagnostic, Status::BadSectionTable, "section table CRC32 %08x, stored %08x", unsigned(table_crc),
                      unsigned(readU32(file + header::kTableCrcOffset)));
    SectionEntry entries[kSectionKinds + 1] = {};
    if (Status st = readSectionTable(file, file_bytes, count, d, entries, diagnostic); st != Status::Ok)
        return st;

    auto section = [&](SectionId id) { return file + entries[std::uint32_t(id)].offset; };
    Sections s{};
    s.mode_sd = reinterpret_cast<const float*>(section(SectionId::ModeSd));
    s.shape_mean = reinterpret_cast<const std::int32_t*>(section(SectionId::ShapeMean));
    s.shape_scale = reinterpret_cast<const float*>(section(SectionId::ShapeScale));
    s.shape_basis = section(SectionId::ShapeBasis);
    s.texture_mean = section(SectionId::TextureMean);
    s.texture_scale = reinterpret_cast<const float*>(section(SectionId::TextureScale));
    s.texture_basis = section(SectionId::TextureBasis);
    s.triangles = reinterpret_cast<const std::uint16_t*>(section(SectionId::Triangles));
    s.ref_shape = reinterpret_cast<const float*>(section(SectionId::RefShape));
    s.copy_pixels = section(SectionId::CopyPixels);
    s.blend_runs = section(SectionId::BlendRuns);
    s.blend_triangles = section(SectionId::BlendTriangles);
    s.blend_entries = section(SectionId::BlendEntries);
    s.expressions = section(SectionId::Expressions);
    s.head3d = entries[std::uint32_t(SectionId::Head3d)].bytes
                   ? reinterpret_cast<const float*>(section(SectionId::Head3d))
                   : nullptr;
    s.c_by_angles = entries[std::uint32_t(SectionId::CByAngles)].bytes
                        ? reinterpret_cast<const float*>(section(SectionId::CByAngles))
                        : nullptr;
    s.copy_count = d.copy_count;
    s.blend_run_count = d.blend_runs;
    s.blend_triangle_count = d.blend_triangles;
    s.blend_entry_count = d.blend_entries;
    s.blend_index_bits = int(d.blend_index_bits);
    s.texture_length = std::uint32_t(d.texture_length);
    s.anchor_x = readF32(file + header::kAnchorX);
    s.anchor_y = readF32(file + header::kAnchorY);
    s.box_width = readF32(file + header::kBoxWidth);
    s.box_height = readF32(file + header::kBoxHeight);

    // Contents.
    const float big = kMaxReferenceCoordinate;
    if (!allFinite(&s.anchor_x, 1, -big, big) || !allFinite(&s.anchor_y, 1, -big, big) ||
        !(s.box_width > 0 && s.box_width <= big) || !(s.box_height > 0 && s.box_height <= big))
        return report(diagnostic, Status::BadContent, "header: mean shape box not finite and positive");
    if (!allFinite(s.mode_sd, d.modes, 1e-30f, 1e30f))
        return report(diagnostic, Status::BadContent, "MODE_SD: a standard deviation is not finite and positive");
    if (!allFinite(s.shape_scale, d.modes, 0.0f, 1e6f) || !allFinite(s.texture_scale, d.modes, 0.0f, 1e6f))
        return report(diagnostic, Status::BadContent, "SHAPE_SCALE/TEXTURE_SCALE: a scale is negative, huge or not finite");
    if (!allFinite(s.ref_shape, 2ull * d.points, -big, big))
        return report(diagnostic, Status::BadContent, "REF_SHAPE: a coordinate is not finite or beyond +-%g", double(big));
    for (std::uint32_t i = 0; i < 3 * d.triangles; ++i)
        if (s.triangles[i] >= d.points)
            return report(diagnostic, Status::BadContent, "TRIANGLES: triangle %u uses point %u of %u", unsigned(i / 3),
                          unsigned(s.triangles[i]), unsigned(d.points));
    if (Status st = checkBlendTables(s, d, diagnostic); st != Status::Ok)
        return st;
    if (Status st = checkHead3d(s.head3d, d, diagnostic); st != Status::Ok)
        return st;
    if (s.c_by_angles && !s.head3d)
        return report(diagnostic, Status::BadContent, "C_BY_ANGLES without HEAD_3D, whose rotation is its reference pose");
    if (s.c_by_angles && !allFinite(s.c_by_angles, 3ull * d.modes, -kMaxCPerRadian, kMaxCPerRadian))
        return report(diagnostic, Status::BadContent, "C_BY_ANGLES: a slope is not finite or beyond +-%g",
                      double(kMaxCPerRadian));
    for (std::uint32_t i = 0; i < d.expressions; ++i) {
        const std::uint8_t* e = s.expressions + std::size_t(i) * (kExpressionNameBytes + 4u * d.modes);
        if (e[kExpressionNameBytes - 1] != 0 || e[0] == 0)
            return report(diagnostic, Status::BadContent, "EXPRESSIONS: name %u is empty or not NUL-terminated", unsigned(i));
        for (std::uint32_t j = 0; j < d.modes; ++j)
            if (!std::isfinite(at<float>(e + kExpressionNameBytes + 4 * j)))
                return report(diagnostic, Status::BadContent, "EXPRESSIONS: \"%s\" has a value that is not finite",
                              reinterpret_cast<const char*>(e));
    }
    std::int64_t shape_mean_max = 0;
    for (std::uint32_t i = 0; i < 2 * d.points; ++i) {
        const std::int64_t v = s.shape_mean[i];
        shape_mean_max = v < 0 ? (-v > shape_mean_max ? -v : shape_mean_max) : (v > shape_mean_max ? v : shape_mean_max);
    }
    if (shape_mean_max > std::int64_t(kMaxReferenceCoordinate) << kShapeMeanFractionBits)
        return report(diagnostic, Status::BadContent, "SHAPE_MEAN: a coordinate is beyond +-%g", double(big));
    s.shape_shift = shapeShift(s.shape_scale, int(d.modes), int(d.shape_bits),
                               double(shape_mean_max) / double(1 << kShapeMeanFractionBits));
    // The texture's fixed point depends on the clamp (Renderer::setClampSd); the file must work
    // at the largest clamp the renderer accepts.
    const int texture_fraction = textureFraction(s.texture_scale, int(d.modes), int(d.texture_bits), kMaxClampSd);
    if (s.shape_shift < 0 || texture_fraction < 0)
        return report(diagnostic, Status::BadContent,
                      "%s: the basis scales are too large for the runtime's fixed-point range",
                      s.shape_shift < 0 ? "SHAPE_SCALE" : "TEXTURE_SCALE");
    for (std::uint32_t i = 0; i < d.copy_count; ++i) {
        const std::uint8_t* e = s.copy_pixels + i * kCopyRunBytes;
        const std::uint32_t x = at<std::uint16_t>(e), y = at<std::uint16_t>(e + 2), length = at<std::uint16_t>(e + 4);
        const std::uint64_t sample = at<std::uint32_t>(e + 8);
        if (length == 0 || x + length > d.width || y >= d.height || sample + length > d.samples || at<std::uint16_t>(e + 6))
            return report(diagnostic, Status::BadContent, "COPY_RUNS: run %u outside the frame or the samples", unsigned(i));
    }

    s_ = s;
    channels_ = int(d.channels);
    points_ = int(d.points);
    triangles_ = int(d.triangles);
    modes_ = int(d.modes);
    samples_ = int(d.samples);
    ref_width_ = int(d.width);
    ref_height_ = int(d.height);
    shape_bits_ = int(d.shape_bits);
    texture_bits_ = int(d.texture_bits);
    mean_bits_ = int(d.mean_bits);
    expressions_ = int(d.expressions);
    subdivided_ = d.sampling == 1;
    file_bytes_ = file_bytes;
    loaded_ = true;
    if (diagnostic)
        diagnostic->message[0] = 0;
    return Status::Ok;
}

}  // namespace aamrt
