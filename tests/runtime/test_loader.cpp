// The loader against valid, corrupt and hostile files: every header field out of range,
// truncation at every section boundary and every byte, flipped bits, hostile offsets and values.
#include "aamrt/crc32.h"
#include "aamrt/format.h"
#include "aamrt/model.h"
#include "aamrt/renderer.h"
#include "synthetic_model.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstring>
#include <string>

using namespace aamrt;
namespace fmt = aamrt::format;

namespace {

std::uint32_t getU32(const std::vector<std::uint8_t>& b, std::size_t at)
{
    std::uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return v;
}

void setU32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) { std::memcpy(b.data() + at, &v, 4); }

void fixHeaderCrc(std::vector<std::uint8_t>& b)
{
    setU32(b, fmt::header::kHeaderCrcOffset, crc32(b.data(), fmt::header::kHeaderCrcOffset));
}

// The file's section count (14, one more with HEAD_3D, another with C_BY_ANGLES).
std::size_t sectionsIn(const std::vector<std::uint8_t>& b) { return getU32(b, fmt::header::kSectionCountOffset); }

void fixTableCrc(std::vector<std::uint8_t>& b)
{
    setU32(b, fmt::header::kTableCrcOffset, crc32(b.data() + fmt::kHeaderBytes, sectionsIn(b) * fmt::kSectionEntryBytes));
    fixHeaderCrc(b);
}

// Entry index of a section in the table.
std::size_t entryOf(const std::vector<std::uint8_t>& b, fmt::SectionId id)
{
    for (std::size_t i = 0; i < sectionsIn(b); ++i)
        if (getU32(b, fmt::kHeaderBytes + i * fmt::kSectionEntryBytes) == std::uint32_t(id))
            return fmt::kHeaderBytes + i * fmt::kSectionEntryBytes;
    FAIL("section missing");
    return 0;
}

void fixSectionCrc(std::vector<std::uint8_t>& b, fmt::SectionId id)
{
    const std::size_t e = entryOf(b, id);
    setU32(b, e + 12, crc32(b.data() + getU32(b, e + 4), getU32(b, e + 8)));
    fixTableCrc(b);
}

Status load(const std::vector<std::uint8_t>& bytes, std::string* message = nullptr)
{
    aamtest::AlignedBytes aligned(bytes);
    Model model;
    Diagnostic d;
    const Status st = model.load(aligned.data.get(), aligned.size, &d);
    if (message)
        *message = d.message;
    CHECK(model.isLoaded() == (st == Status::Ok));
    return st;
}

std::vector<std::uint8_t> validFile(int channels = 3, bool blend = false, bool head = false)
{
    aam::aamq::Content content = aamtest::syntheticContent(channels, blend);
    if (head)
        aamtest::addSyntheticHead(content, 4.0f, 0.3f);
    return aam::aamq::write(content);
}

}  // namespace

TEST_CASE("a valid synthetic model loads with its dimensions", "[runtime][loader]")
{
    for (int channels : {1, 3})
        for (bool blend : {false, true}) {
            const auto bytes = validFile(channels, blend);
            aamtest::AlignedBytes aligned(bytes);
            Model model;
            Diagnostic d;
            REQUIRE(model.load(aligned.data.get(), aligned.size, &d) == Status::Ok);
            CHECK(model.channels() == channels);
            CHECK(model.pointCount() == 5);
            CHECK(model.triangleCount() == 4);
            CHECK(model.modeCount() == 2);
            CHECK(model.subdivided() == blend);
            CHECK(model.modeSd(1) == 1.5f);
            REQUIRE(model.expressionCount() == 2);
            CHECK(std::string(model.expressionName(0)) == "smile");
            CHECK(model.findExpression("bright") == 1);
            CHECK(model.findExpression("frown") == -1);
            float c[2];
            REQUIRE(model.expressionParams(1, c));
            CHECK(c[1] == 3.0f);
            CHECK_FALSE(model.expressionParams(2, c));
        }
}

TEST_CASE("basic identity checks: magic, version, endianness, alignment, size", "[runtime][loader]")
{
    const auto good = validFile();
    std::string message;
    {
        auto b = good;
        b[1] = 'B';
        CHECK(load(b, &message) == Status::BadMagic);
        CHECK(message.find("magic") != std::string::npos);
    }
    {
        auto b = good;
        setU32(b, fmt::header::kVersionOffset, 3);
        fixHeaderCrc(b);
        CHECK(load(b, &message) == Status::UnsupportedVersion);
        CHECK(message.find("version 3") != std::string::npos);
    }
    {
        // Version 1 (24-byte BLEND_PIXELS) is refused with the way out: export again.
        auto b = good;
        setU32(b, fmt::header::kVersionOffset, 1);
        fixHeaderCrc(b);
        CHECK(load(b, &message) == Status::UnsupportedVersion);
        CHECK(message.find("version 1") != std::string::npos);
        CHECK(message.find("aam export") != std::string::npos);
    }
    {
        auto b = good;
        setU32(b, fmt::header::kEndianOffset, 0x04030201u);
        fixHeaderCrc(b);
        CHECK(load(b) == Status::WrongEndianness);
    }
    {
        auto b = good;
        b.push_back(0);
        CHECK(load(b) == Status::SizeMismatch);
    }
    {
        // A buffer one byte off 16-byte alignment is refused, not read unaligned.
        aamtest::AlignedBytes aligned(std::vector<std::uint8_t>(good.size() + 1));
        std::memcpy(aligned.data.get() + 1, good.data(), good.size());
        Model model;
        CHECK(model.load(aligned.data.get() + 1, good.size()) == Status::BufferMisaligned);
    }
    CHECK(Model().load(nullptr, 100) == Status::TooSmall);
}

TEST_CASE("every header dimension out of range is refused with BadDimension", "[runtime][loader]")
{
    namespace h = fmt::header;
    const auto good = validFile();
    struct Field {
        std::size_t offset;
        std::vector<std::uint32_t> bad;
    };
    const Field fields[] = {
        {h::kChannels, {0, 2, 4, 0xFFFFFFFFu}},
        {h::kPointCount, {0, 2, 4097, 0xFFFFFFFFu}},
        {h::kTriangleCount, {0, 16385, 0xFFFFFFFFu}},
        {h::kModeCount, {0, 1025, 0xFFFFFFFFu}},
        {h::kSampleCount, {0, (1u << 24) + 1, 0xFFFFFFFFu}},
        {h::kRefWidth, {0, 4097, 0xFFFFFFFFu}},
        {h::kRefHeight, {0, 4097, 0xFFFFFFFFu}},
        {h::kCopyPixelCount, {16 * 16 + 1, 0xFFFFFFFFu}},
        {h::kBlendEntryCount, {16 * 16, 0xFFFFFFFFu}},
        {h::kBlendRunCount, {1, 0xFFFFFFFFu}},       // more runs than entries (0 here)
        {h::kBlendTriangleCount, {1, 0xFFFFFFFFu}},  // more triangles than entries
        {h::kBlendIndexBits, {0, 8, 24, 64, 0xFFFFFFFFu}},
        {h::kShapeBasisBits, {0, 7, 9, 24, 64}},
        {h::kTextureBasisBits, {0, 4, 12, 0xFFFFFFFFu}},
        {h::kTextureMeanBits, {1, 32}},
        {h::kExpressionCount, {4097, 0xFFFFFFFFu}},
        {h::kSampling, {2, 0xFFFFFFFFu}},
        {h::kTextureBlockOffset, {0, 128, 512}},
    };
    for (const Field& f : fields)
        for (std::uint32_t value : f.bad) {
            auto b = good;
            setU32(b, f.offset, value);
            fixHeaderCrc(b);
            INFO("header offset " << f.offset << " = " << value);
            CHECK(load(b) == Status::BadDimension);
        }
    // In-range dimensions that disagree with the sections fail on the section sizes instead.
    for (std::size_t offset : {h::kPointCount, h::kModeCount, h::kSampleCount, h::kExpressionCount}) {
        auto b = good;
        setU32(b, offset, getU32(b, offset) + 1);
        fixHeaderCrc(b);
        INFO("header offset " << offset);
        CHECK(load(b) == Status::SectionSize);
    }
    {
        auto b = good;
        setU32(b, h::kSectionCountOffset, 11);
        fixHeaderCrc(b);
        CHECK(load(b) == Status::BadSectionTable);
    }
    {
        auto b = good;
        b[h::kReservedBegin + 3] = 1;
        fixHeaderCrc(b);
        CHECK(load(b) == Status::BadHeader);
    }
    {
        auto b = good;
        setU32(b, h::kHeaderBytesOffset, 512);
        fixHeaderCrc(b);
        CHECK(load(b) == Status::BadHeader);
    }
}

TEST_CASE("truncation at every byte, including every section boundary, is refused", "[runtime][loader]")
{
    for (int variant = 0; variant < 3; ++variant) {  // dense, subdivided, dense with HEAD_3D
        const auto good = validFile(3, variant == 1, variant == 2);
        std::vector<std::size_t> boundaries;
        for (std::size_t i = 0; i < sectionsIn(good); ++i) {
            const std::size_t e = fmt::kHeaderBytes + i * fmt::kSectionEntryBytes;
            boundaries.push_back(getU32(good, e + 4));
            boundaries.push_back(getU32(good, e + 4) + getU32(good, e + 8));
        }
        for (std::size_t cut : boundaries) {
            if (cut >= good.size())
                continue;
            std::vector<std::uint8_t> b(good.begin(), good.begin() + long(cut));
            INFO("cut at section boundary " << cut);
            CHECK(load(b) != Status::Ok);
        }
        for (std::size_t cut = 0; cut < good.size(); ++cut) {
            std::vector<std::uint8_t> b(good.begin(), good.begin() + long(cut));
            INFO("cut at " << cut);
            CHECK(load(b) != Status::Ok);
        }
        // Truncated files whose header was rewritten to the shorter length fail on the sections
        // (a cut after the last section only drops the padding at the end: still a whole file).
        const std::size_t sections_end = *std::max_element(boundaries.begin(), boundaries.end());
        for (std::size_t cut : boundaries) {
            if (cut >= sections_end || cut < fmt::kHeaderBytes + sectionsIn(good) * fmt::kSectionEntryBytes)
                continue;
            std::vector<std::uint8_t> b(good.begin(), good.begin() + long(cut));
            setU32(b, fmt::header::kFileBytesOffset, std::uint32_t(cut));
            fixHeaderCrc(b);
            INFO("cut at " << cut << " with a consistent header");
            CHECK(load(b) == Status::SectionOutOfBounds);
        }
    }
}

TEST_CASE("a flipped bit anywhere in the header, table or a section is caught", "[runtime][loader]")
{
    const auto good = validFile(3, true);
    // Bytes covered by a CRC: header, table, and every section's extent.
    std::vector<bool> covered(good.size(), false);
    for (std::size_t i = 0; i < fmt::kHeaderBytes + sectionsIn(good) * fmt::kSectionEntryBytes; ++i)
        covered[i] = true;
    for (std::size_t i = 0; i < sectionsIn(good); ++i) {
        const std::size_t e = fmt::kHeaderBytes + i * fmt::kSectionEntryBytes;
        for (std::size_t k = getU32(good, e + 4); k < getU32(good, e + 4) + getU32(good, e + 8); ++k)
            covered[k] = true;
    }
    int caught = 0, padding = 0;
    for (std::size_t byte = 0; byte < good.size(); ++byte)
        for (int bit = 0; bit < 8; ++bit) {
            auto b = good;
            b[byte] ^= std::uint8_t(1u << bit);
            const Status st = load(b);
            if (covered[byte]) {
                INFO("byte " << byte << " bit " << bit);
                CHECK(st != Status::Ok);
                ++caught;
            } else {
                CHECK(st == Status::Ok);  // alignment padding between sections carries nothing
                ++padding;
            }
        }
    CHECK(caught > 8 * 2000);
    CHECK(padding < caught / 10);
}

TEST_CASE("hostile section tables: out of bounds, misaligned, overlapping, duplicate, unknown", "[runtime][loader]")
{
    const auto good = validFile();
    const std::size_t e = entryOf(good, fmt::SectionId::TextureBasis);
    {
        auto b = good;
        setU32(b, e + 4, 0xFFFFFFF0u);
        fixTableCrc(b);
        CHECK(load(b) == Status::SectionOutOfBounds);
    }
    {
        auto b = good;
        setU32(b, e + 8, 0xFFFFFFFFu);
        fixTableCrc(b);
        CHECK(load(b) == Status::SectionOutOfBounds);
    }
    {
        auto b = good;
        setU32(b, e + 4, getU32(b, e + 4) + 4);
        fixTableCrc(b);
        CHECK(load(b) == Status::SectionMisaligned);
    }
    {
        auto b = good;
        setU32(b, e + 4, 16);  // inside the header
        fixTableCrc(b);
        CHECK(load(b) == Status::SectionOutOfBounds);
    }
    {
        // Two sections of the same size pointing at the same bytes.
        auto b = good;
        const std::size_t sd = entryOf(b, fmt::SectionId::ModeSd), sc = entryOf(b, fmt::SectionId::ShapeScale);
        setU32(b, sc + 4, getU32(b, sd + 4));
        setU32(b, sc + 12, getU32(b, sd + 12));
        fixTableCrc(b);
        CHECK(load(b) == Status::SectionOutOfBounds);
    }
    {
        auto b = good;
        setU32(b, e, std::uint32_t(fmt::SectionId::ModeSd));
        fixTableCrc(b);
        CHECK(load(b) == Status::BadSectionTable);
    }
    {
        auto b = good;
        setU32(b, e, 99);
        fixTableCrc(b);
        std::string message;
        CHECK(load(b, &message) == Status::BadSectionTable);
        CHECK(message.find("99") != std::string::npos);
    }
    {
        auto b = good;
        setU32(b, e + 12, getU32(b, e + 12) ^ 1);
        fixTableCrc(b);
        std::string message;
        CHECK(load(b, &message) == Status::SectionCrc);
        CHECK(message.find("TEXTURE_BASIS") != std::string::npos);
    }
}

TEST_CASE("hostile values inside sections are refused with BadContent", "[runtime][loader]")
{
    struct Case {
        const char* what;
        fmt::SectionId id;
        std::size_t offset;  // inside the section
        std::uint32_t value;
        int width;           // bytes written
    };
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    std::uint32_t nan_bits, inf_bits, neg_bits;
    std::memcpy(&nan_bits, &nan, 4);
    std::memcpy(&inf_bits, &inf, 4);
    const float neg = -1.0f, huge = 1e20f;
    std::memcpy(&neg_bits, &neg, 4);
    std::uint32_t huge_bits;
    std::memcpy(&huge_bits, &huge, 4);
    const Case cases[] = {
        {"NaN sd", fmt::SectionId::ModeSd, 0, nan_bits, 4},
        {"negative sd", fmt::SectionId::ModeSd, 4, neg_bits, 4},
        {"infinite shape scale", fmt::SectionId::ShapeScale, 0, inf_bits, 4},
        {"huge texture scale", fmt::SectionId::TextureScale, 4, huge_bits, 4},
        {"NaN reference point", fmt::SectionId::RefShape, 8, nan_bits, 4},
        {"triangle index beyond the points", fmt::SectionId::Triangles, 2, 5, 2},
        {"copy run starting beyond the frame", fmt::SectionId::CopyPixels, 0, 16, 2},
        {"copy run longer than the row", fmt::SectionId::CopyPixels, 4, 17, 2},
        {"empty copy run", fmt::SectionId::CopyPixels, 4, 0, 2},
        {"copy run padding not zero", fmt::SectionId::CopyPixels, 6, 1, 2},
        {"copy run reading beyond the samples", fmt::SectionId::CopyPixels, 8, 250, 4},
        {"expression name without NUL", fmt::SectionId::Expressions, 31, 'x', 1},
        {"NaN expression value", fmt::SectionId::Expressions, 32, nan_bits, 4},
        {"shape mean far outside", fmt::SectionId::ShapeMean, 0, 0x7FFFFFFFu, 4},
    };
    const auto good = validFile();
    for (const Case& c : cases) {
        auto b = good;
        const std::size_t e = entryOf(b, c.id);
        std::memcpy(b.data() + getU32(b, e + 4) + c.offset, &c.value, std::size_t(c.width));
        fixSectionCrc(b, c.id);
        std::string message;
        INFO(c.what);
        CHECK(load(b, &message) == Status::BadContent);
        CHECK_FALSE(message.empty());
    }
}

TEST_CASE("hostile blend tables are refused with BadContent and a message naming the section", "[runtime][loader]")
{
    // The synthetic subdivided model: 16 runs (one a row, 16 pixels each, entries 16y..16y+15),
    // 256 triangles (one a pixel) over 256 samples, weights 8192, 24576, 0.
    struct Case {
        const char* what;
        fmt::SectionId id;
        std::size_t offset;  // inside the section; for the index fields, in units of the index size
        bool index;          // an index field (2 or 4 bytes as the file's index bits) or a u16
        std::uint32_t value;
        const char* section;
    };
    const Case cases[] = {
        {"entry's triangle beyond the triangle table", fmt::SectionId::BlendEntries, 0, true, 256, "BLEND_ENTRIES"},
        {"last entry's triangle far beyond", fmt::SectionId::BlendEntries, 255, true, 0xFFFF, "BLEND_ENTRIES"},
        {"triangle's sample index = S", fmt::SectionId::BlendTriangles, 0, true, 256, "BLEND_TRIANGLES"},
        {"last triangle's last sample far beyond", fmt::SectionId::BlendTriangles, 3 * 255 + 2, true, 0xFFFF,
         "BLEND_TRIANGLES"},
        {"w0 + w1 = 32768 + 1", fmt::SectionId::BlendEntries, 0, false, 32768 - 24576 + 1, "BLEND_ENTRIES"},
        {"w0 = w1 = 65535", fmt::SectionId::BlendEntries, 0, false, 65535, "BLEND_ENTRIES"},
        {"run starting beyond the row", fmt::SectionId::BlendRuns, 0, false, 16, "BLEND_RUNS"},
        {"run ending beyond the row", fmt::SectionId::BlendRuns, 0, false, 1, "BLEND_RUNS"},
        {"run below the frame", fmt::SectionId::BlendRuns, 12 * 15 + 2, false, 16, "BLEND_RUNS"},
        {"run longer than the row", fmt::SectionId::BlendRuns, 4, false, 17, "BLEND_RUNS"},
        {"empty run", fmt::SectionId::BlendRuns, 4, false, 0, "BLEND_RUNS"},
        {"run padding not zero", fmt::SectionId::BlendRuns, 6, false, 1, "BLEND_RUNS"},
        {"run overlapping the previous one (same row)", fmt::SectionId::BlendRuns, 12 + 2, false, 0, "BLEND_RUNS"},
        {"run before the previous one (raster order)", fmt::SectionId::BlendRuns, 12 * 2 + 2, false, 0, "BLEND_RUNS"},
        {"run whose entries do not follow the previous run's", fmt::SectionId::BlendRuns, 12 + 8, false, 17, "BLEND_RUNS"},
        {"run reusing the previous run's entries", fmt::SectionId::BlendRuns, 12 + 8, false, 0, "BLEND_RUNS"},
        {"runs covering fewer entries than there are", fmt::SectionId::BlendRuns, 12 * 15 + 4, false, 15, "BLEND_RUNS"},
    };
    for (int bits : {16, 32}) {
        auto content = aamtest::syntheticContent(1, true);
        content.blend_index_bits = bits;
        const auto good = aam::aamq::write(content);
        REQUIRE(getU32(good, fmt::header::kBlendIndexBits) == std::uint32_t(bits));
        REQUIRE(load(good) == Status::Ok);
        for (const Case& c : cases) {
            auto b = good;
            const std::size_t e = entryOf(b, c.id), base = getU32(b, e + 4);
            const std::size_t index_bytes = std::size_t(bits / 8);
            std::size_t at = base + c.offset, width = 2;
            if (c.id == fmt::SectionId::BlendEntries)  // entry k: {index, w0, w1}; c.offset = k (index) or 0 (w0)
                at = base + (c.index ? c.offset * (index_bytes + 4) : index_bytes);
            else if (c.index)
                at = base + c.offset * index_bytes;
            if (c.index)
                width = index_bytes;
            if (c.value == 65535 && !c.index)  // both weights
                std::memcpy(b.data() + at + 2, &c.value, 2);
            std::memcpy(b.data() + at, &c.value, width);
            fixSectionCrc(b, c.id);
            std::string message;
            INFO(c.what << ", " << bits << "-bit indices");
            CHECK(load(b, &message) == Status::BadContent);
            CHECK(message.find(c.section) != std::string::npos);
        }
        {
            // Index bits that disagree with the sections' sizes.
            auto b = good;
            setU32(b, fmt::header::kBlendIndexBits, bits == 16 ? 32 : 16);
            fixHeaderCrc(b);
            INFO(bits << "-bit file claiming the other index size");
            CHECK(load(b) == Status::SectionSize);
        }
    }
}

TEST_CASE("the writer picks 16-bit blend indices when they fit, 32-bit ones otherwise", "[runtime][loader]")
{
    CHECK(getU32(validFile(1, true), fmt::header::kBlendIndexBits) == 16);
    // 257 x 257 = 66049 samples: sample indices no longer fit u16.
    const auto big = aam::aamq::write(aamtest::syntheticContent(1, true, 257));
    CHECK(getU32(big, fmt::header::kBlendIndexBits) == 32);
    CHECK(getU32(big, fmt::header::kBlendTriangleCount) == 257u * 257u);
    CHECK(load(big) == Status::Ok);
    auto content = aamtest::syntheticContent(1, true, 257);
    content.blend_index_bits = 16;
    CHECK_THROWS_WITH(aam::aamq::write(content), Catch::Contains("blend index bits"));
}

TEST_CASE("blend tables: runs per row, one triangle per distinct sample triple", "[runtime][loader]")
{
    // Every pixel of the synthetic subdivided model blends its own sample and its right neighbour:
    // 256 distinct triples; a model whose pixels share triples stores each triple once.
    const auto b = validFile(1, true);
    CHECK(getU32(b, fmt::header::kBlendEntryCount) == 256);
    CHECK(getU32(b, fmt::header::kBlendRunCount) == 16);
    CHECK(getU32(b, fmt::header::kBlendTriangleCount) == 256);
    auto content = aamtest::syntheticContent(1, true);
    for (auto& p : content.blend_pixels)
        p.sample = {std::uint32_t(p.y) * 16, std::uint32_t(p.y) * 16 + 1, 0};  // one triple a row
    content.blend_pixels.erase(content.blend_pixels.begin() + 5);  // row 0 becomes two runs
    const auto shared = aam::aamq::write(content);
    CHECK(getU32(shared, fmt::header::kBlendEntryCount) == 255);
    CHECK(getU32(shared, fmt::header::kBlendRunCount) == 17);
    CHECK(getU32(shared, fmt::header::kBlendTriangleCount) == 16);
    CHECK(load(shared) == Status::Ok);
    // The same pixel twice, or weights not summing to one, cannot be written.
    content.blend_pixels.push_back(content.blend_pixels.back());
    CHECK_THROWS_WITH(aam::aamq::write(content), Catch::Contains("same place"));
    content.blend_pixels.pop_back();
    content.blend_pixels.back().weight[2] = 1;
    CHECK_THROWS_WITH(aam::aamq::write(content), Catch::Contains("sum to 32768"));
}

TEST_CASE("HEAD_3D is optional: a file with it loads, a hostile one is refused naming the problem", "[runtime][loader][head]")
{
    const auto flat = validFile(3);
    const auto good = validFile(3, false, true);
    CHECK(sectionsIn(flat) == fmt::kRequiredSections);
    CHECK(sectionsIn(good) == fmt::kRequiredSections + 1);
    {
        aamtest::AlignedBytes aligned(good);
        Model model;
        REQUIRE(model.load(aligned.data.get(), aligned.size) == Status::Ok);
        CHECK(model.hasHead3d());
        aamtest::AlignedBytes flat_aligned(flat);
        REQUIRE(model.load(flat_aligned.data.get(), flat_aligned.size) == Status::Ok);
        CHECK_FALSE(model.hasHead3d());
    }
    const std::size_t e = entryOf(good, fmt::SectionId::Head3d);
    const std::size_t at = getU32(good, e + 4);
    auto setFloat = [&](std::vector<std::uint8_t>& b, std::size_t index, float v) {
        std::memcpy(b.data() + at + 4 * index, &v, 4);
        fixSectionCrc(b, fmt::SectionId::Head3d);
    };
    struct Hostile {
        const char* what;
        std::size_t index;
        float value;
        const char* message;
    };
    const Hostile cases[] = {
        {"a rotation that is no rotation", 0, 2.0f, "HEAD_3D: the rotation is not orthonormal"},
        {"a mirror", 4, -1.0f, "HEAD_3D: the rotation is a mirror image"},
        {"a pivot not a number", 9, std::nanf(""), "HEAD_3D: the pivot depth"},
        {"a reserved value set", 12, 1.0f, "HEAD_3D: reserved value 12 is not zero"},
        {"a depth not a number", fmt::kHead3dHeaderFloats + 2, std::nanf(""), "HEAD_3D: a depth is not finite"},
        {"a mode's depth far off", fmt::kHead3dHeaderFloats + 5 + 7, 1e9f, "HEAD_3D: a depth is not finite"},
    };
    for (const Hostile& h : cases) {
        INFO(h.what);
        auto b = good;
        setFloat(b, h.index, h.value);
        std::string message;
        CHECK(load(b, &message) == Status::BadContent);
        CHECK(message.find(h.message) != std::string::npos);
    }
    {
        // A mirror that is still orthonormal: the x axis flipped.
        auto b = good;
        for (std::size_t k : {0, 1, 2}) {
            float v;
            std::memcpy(&v, b.data() + at + 4 * k, 4);
            v = -v;
            std::memcpy(b.data() + at + 4 * k, &v, 4);
        }
        fixSectionCrc(b, fmt::SectionId::Head3d);
        std::string message;
        CHECK(load(b, &message) == Status::BadContent);
        CHECK(message.find("mirror") != std::string::npos);
    }
    {
        // One float short: the section's size no longer matches the dimensions.
        auto b = good;
        setU32(b, e + 8, getU32(b, e + 8) - 4);
        fixSectionCrc(b, fmt::SectionId::Head3d);
        std::string message;
        CHECK(load(b, &message) == Status::SectionSize);
        CHECK(message.find("HEAD_3D") != std::string::npos);
    }
    {
        // More sections than there are kinds.
        auto b = good;
        setU32(b, fmt::header::kSectionCountOffset, fmt::kSectionKinds + 1);
        fixHeaderCrc(b);
        std::string message;
        CHECK(load(b, &message) == Status::BadSectionTable);
        CHECK(message.find("or up to 16 with HEAD_3D and C_BY_ANGLES") != std::string::npos);
    }
}

// C_BY_ANGLES: c's change with the head's angles (docs/pose3d.md, "The expression apart from the
// pose"), which cAtHead adds to an expression sent apart from the pose.
TEST_CASE("C_BY_ANGLES is optional: an expression put at a head pose, a hostile section refused", "[runtime][loader][head]")
{
    aam::aamq::Content content = aamtest::syntheticContent(3);
    aamtest::addSyntheticHead(content, 4.0f, 0.3f);
    // Per radian of yaw, pitch, roll: mode 0, then mode 1.
    content.c_by_angles = {2.0f, 0.5f, 0.0f, -1.0f, 0.0f, 0.25f};
    const auto good = aam::aamq::write(content);
    CHECK(sectionsIn(good) == fmt::kSectionKinds);
    aamtest::AlignedBytes aligned(good);
    Model model;
    REQUIRE(model.load(aligned.data.get(), aligned.size) == Status::Ok);
    REQUIRE(model.hasCByAngles());
    const HeadPose ref = referenceHeadPose(model);
    CHECK(ref.yaw == Approx(0.3f));
    const float e[2] = {0.5f, -1.0f};
    float c[2] = {};
    REQUIRE(cAtHead(model, e, 2, {ref.yaw + 0.1f, ref.pitch - 0.2f, ref.roll + 0.4f}, c) == Status::Ok);
    CHECK(c[0] == Approx(0.5f + 2.0f * 0.1f + 0.5f * -0.2f));
    CHECK(c[1] == Approx(-1.0f - 1.0f * 0.1f + 0.25f * 0.4f));
    REQUIRE(cAtHead(model, e, 2, ref, c) == Status::Ok);  // at the reference pose: the expression itself
    CHECK(c[0] == Approx(e[0]));
    CHECK(c[1] == Approx(e[1]));
    CHECK(cAtHead(model, e, 1, ref, c) == Status::BadParams);
    CHECK(cAtHead(model, nullptr, 2, ref, c) == Status::BadParams);
    CHECK(cAtHead(model, e, 2, {std::nanf(""), 0, 0}, c) == Status::BadPose);
    CHECK(cAtHead(model, e, 2, {0, 0, 7.0f}, c) == Status::BadPose);
    {
        // HEAD_3D alone (a file exported --no-expression-apart, or before it): nothing to add.
        aamtest::AlignedBytes head_only(validFile(3, false, true));
        Model m;
        REQUIRE(m.load(head_only.data.get(), head_only.size) == Status::Ok);
        CHECK_FALSE(m.hasCByAngles());
        CHECK(cAtHead(m, e, 2, ref, c) == Status::NoCByAngles);
        CHECK(cAtHead(Model{}, e, 2, ref, c) == Status::NotLoaded);
    }
    const std::size_t entry = entryOf(good, fmt::SectionId::CByAngles);
    const std::size_t at = getU32(good, entry + 4);
    for (float hostile : {std::nanf(""), 2e6f, -std::numeric_limits<float>::infinity()}) {
        auto b = good;
        std::memcpy(b.data() + at + 4 * 4, &hostile, 4);
        fixSectionCrc(b, fmt::SectionId::CByAngles);
        std::string message;
        INFO("slope " << hostile);
        CHECK(load(b, &message) == Status::BadContent);
        CHECK(message.find("C_BY_ANGLES: a slope is not finite or beyond") != std::string::npos);
    }
    {
        auto b = good;  // one slope short
        setU32(b, entry + 8, getU32(b, entry + 8) - 4);
        fixSectionCrc(b, fmt::SectionId::CByAngles);
        std::string message;
        CHECK(load(b, &message) == Status::SectionSize);
        CHECK(message.find("C_BY_ANGLES") != std::string::npos);
    }
    // The writer keeps the section to files with HEAD_3D, whose rotation is its reference pose.
    aam::aamq::Content no_head = aamtest::syntheticContent(3);
    no_head.c_by_angles = content.c_by_angles;
    CHECK_THROWS_WITH(aam::aamq::write(no_head), Catch::Contains("c_by_angles"));
}
