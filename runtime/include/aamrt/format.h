// The .aamq file layout (docs/aamq-format.md is the specification; this header is its code form).
// Everything is little-endian. A file is a 256-byte header, a section table, then sections, each
// starting at a multiple of 16 bytes so that a read-only mapping or a static array can be used in
// place. Shared by the runtime's loader and the desktop exporter.
#pragma once

#include <cstddef>
#include <cstdint>

namespace aamrt::format {

// "\x89AAMQ\r\n\x1a": a non-ASCII first byte and the CR LF / EOF bytes catch text-mode mangling.
inline constexpr std::uint8_t kMagic[8] = {0x89, 'A', 'A', 'M', 'Q', '\r', '\n', 0x1a};
// Version 2 (the blend tables as runs, a triangle table and 6- or 8-byte entries, instead of
// version 1's 24-byte BLEND_PIXELS) is the only one read: a version 1 file must be re-exported.
inline constexpr std::uint32_t kVersion = 2;
inline constexpr std::uint32_t kEndianTag = 0x01020304u;  // stored as bytes 04 03 02 01
inline constexpr std::uint32_t kHeaderBytes = 256;
inline constexpr std::uint32_t kSectionEntryBytes = 16;
inline constexpr std::uint32_t kSectionAlign = 16;
// Texture vectors are processed in blocks of this many values (padded with zeros at the end),
// so the per-frame loop has one fixed trip count the compiler can vectorise.
inline constexpr std::uint32_t kTextureBlock = 256;
inline constexpr std::uint32_t kExpressionNameBytes = 32;  // NUL-terminated, NUL-padded
inline constexpr std::uint32_t kWeightOne = 32768;         // blend weights are Q15
inline constexpr int kShapeMeanFractionBits = 16;          // shape mean in 1/65536 pixel

// Byte offsets of the header fields (all u32 unless noted).
namespace header {
inline constexpr std::size_t kMagicOffset = 0;  // u8[8]
inline constexpr std::size_t kVersionOffset = 8;
inline constexpr std::size_t kEndianOffset = 12;
inline constexpr std::size_t kHeaderBytesOffset = 16;
inline constexpr std::size_t kFileBytesOffset = 20;
inline constexpr std::size_t kSectionCountOffset = 24;
inline constexpr std::size_t kTableCrcOffset = 28;  // CRC32 of the section table
inline constexpr std::size_t kChannels = 32;
inline constexpr std::size_t kPointCount = 36;
inline constexpr std::size_t kTriangleCount = 40;
inline constexpr std::size_t kModeCount = 44;
inline constexpr std::size_t kSampleCount = 48;
inline constexpr std::size_t kRefWidth = 52;
inline constexpr std::size_t kRefHeight = 56;
inline constexpr std::size_t kCopyPixelCount = 60;  // number of copy runs
inline constexpr std::size_t kBlendEntryCount = 64;  // reference pixels with three sources
inline constexpr std::size_t kShapeBasisBits = 68;
inline constexpr std::size_t kTextureBasisBits = 72;
inline constexpr std::size_t kTextureMeanBits = 76;
inline constexpr std::size_t kExpressionCount = 80;
inline constexpr std::size_t kSampling = 84;      // 0 dense, 1 subdivided (informational)
inline constexpr std::size_t kTextureBlockOffset = 88;  // must be kTextureBlock
inline constexpr std::size_t kAnchorX = 92;       // f32: centre of the mean shape's bounding box
inline constexpr std::size_t kAnchorY = 96;       // f32
inline constexpr std::size_t kBoxWidth = 100;     // f32: size of the mean shape's bounding box
inline constexpr std::size_t kBoxHeight = 104;    // f32
inline constexpr std::size_t kBlendRunCount = 108;
inline constexpr std::size_t kBlendTriangleCount = 112;
inline constexpr std::size_t kBlendIndexBits = 116;  // 16 or 32: BLEND_TRIANGLES and BLEND_ENTRIES indices
inline constexpr std::size_t kReservedBegin = 120;  // zero up to the CRC
inline constexpr std::size_t kHeaderCrcOffset = 252;  // CRC32 of bytes [0, 252)
}  // namespace header

enum class SectionId : std::uint32_t {
    ModeSd = 1,         // f32[m]            standard deviation of each appearance mode
    ShapeMean = 2,      // i32[2n]           mean shape, 1/65536 reference pixel, x1 y1 x2 y2 ...
    ShapeScale = 3,     // f32[m]            reference pixels per basis code at +1 sd
    ShapeBasis = 4,     // i8|i16|i32[m][2n] shape change per mode at +1 sd, in codes
    TextureMean = 5,    // u8 | u16 Q8 [L]   de-normalised mean texture (grey levels), L padded
    TextureScale = 6,   // f32[m]            grey levels per basis code at +1 sd
    TextureBasis = 7,   // i8|i16[L/256][m][256]  blocked texture change per mode at +1 sd
    Triangles = 8,      // u16[T][3]         mesh over the landmarks
    RefShape = 9,       // f32[2n]           mean shape in the reference frame (warp source)
    CopyPixels = 10,    // COPY_RUNS {u16 x, u16 y, u16 length, u16 0, u32 first sample}[copy run count]
    BlendRuns = 11,     // {u16 x, u16 y, u16 length, u16 0, u32 first entry}[blend run count]
    Expressions = 12,   // {char name[32], f32 c[m]}[expression count]
    BlendTriangles = 13,  // uN[blend triangle count][3]   sample indices of the source triangles
    BlendEntries = 14,    // {uN triangle, u16 w0, u16 w1}[blend entry count], w2 = 32768 - w0 - w1
    // Optional: the face's depth, for rendering the head at a 3D pose (docs/aamq-format.md,
    // "HEAD_3D"): f32 header[16] (rotation[9] face -> reference camera, row-major; pivot depth;
    // 6 zeros), f32 depth_mean[n], f32 depth_basis[m][n] (depth change per mode at +1 sd).
    Head3d = 15,
    // Optional: c's change with the head's angles (docs/aamq-format.md, "C_BY_ANGLES"): f32
    // per_radian[m][3], mode j's change per radian of yaw, pitch and roll, in c's units, from
    // the reference pose (referenceHeadPose). The expression apart from the pose, put back.
    CByAngles = 16,
};
inline constexpr std::uint32_t kRequiredSections = 14;  // ids 1..14, in every file
inline constexpr std::uint32_t kSectionKinds = 16;      // ids 1..16; 15 and 16 may be absent
inline constexpr float kMaxCPerRadian = 1e6f;
inline constexpr std::uint32_t kHead3dHeaderFloats = 16;

inline constexpr std::size_t kCopyRunBytes = 12;
inline constexpr std::size_t kBlendRunBytes = 12;
// N = blend index bits (16 or 32).
constexpr std::size_t blendTriangleBytes(std::uint32_t index_bits) { return 3 * (index_bits / 8); }
constexpr std::size_t blendEntryBytes(std::uint32_t index_bits) { return index_bits / 8 + 4; }

const char* sectionName(std::uint32_t id);

// Padded texture length: channels * samples rounded up to a whole number of blocks.
constexpr std::uint64_t paddedTextureLength(std::uint64_t channels, std::uint64_t samples)
{
    return (channels * samples + kTextureBlock - 1) / kTextureBlock * kTextureBlock;
}

}  // namespace aamrt::format
