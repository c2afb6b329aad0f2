// libFuzzer target for the .aamq loader (scripts/ci/30-runtime-fuzz.sh builds it with clang,
// ASan and UBSan). Each input is tried as it is, and again with its header, table and section
// CRCs recomputed, so mutations also reach the checks behind the CRCs. Whatever loads is
// rendered once into a small frame with a pose and parameters taken from the input (and, with
// HEAD_3D, at a head pose; with C_BY_ANGLES, an expression put at a pose).
#include "aamrt/crc32.h"
#include "aamrt/format.h"
#include "aamrt/model.h"
#include "aamrt/renderer.h"

#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

namespace fmt = aamrt::format;

void repairCrcs(std::uint8_t* b, std::size_t size)
{
    if (size < fmt::kHeaderBytes)
        return;
    std::uint32_t count;
    std::memcpy(&count, b + fmt::header::kSectionCountOffset, 4);
    const std::size_t table = fmt::kHeaderBytes + std::size_t(count) * fmt::kSectionEntryBytes;
    if (count <= 64 && table <= size) {
        for (std::uint32_t i = 0; i < count; ++i) {
            std::uint8_t* e = b + fmt::kHeaderBytes + i * fmt::kSectionEntryBytes;
            std::uint32_t offset, bytes;
            std::memcpy(&offset, e + 4, 4);
            std::memcpy(&bytes, e + 8, 4);
            if (std::uint64_t(offset) + bytes <= size) {
                const std::uint32_t crc = aamrt::crc32(b + offset, bytes);
                std::memcpy(e + 12, &crc, 4);
            }
        }
        const std::uint32_t crc = aamrt::crc32(b + fmt::kHeaderBytes, table - fmt::kHeaderBytes);
        std::memcpy(b + fmt::header::kTableCrcOffset, &crc, 4);
    }
    const std::uint32_t size32 = std::uint32_t(size);
    std::memcpy(b + fmt::header::kFileBytesOffset, &size32, 4);
    const std::uint32_t crc = aamrt::crc32(b, fmt::header::kHeaderCrcOffset);
    std::memcpy(b + fmt::header::kHeaderCrcOffset, &crc, 4);
}

void tryModel(const std::uint8_t* data, std::size_t size, const std::uint8_t* raw, std::size_t raw_size)
{
    aamrt::Model model;
    aamrt::Diagnostic d;
    if (model.load(data, size, &d) != aamrt::Status::Ok)
        return;
    const std::size_t bytes = aamrt::arenaBytes(model);
    void* arena = std::aligned_alloc(16, (bytes + 15) / 16 * 16);
    aamrt::Renderer renderer;
    if (arena && renderer.init(model, arena, bytes) == aamrt::Status::Ok) {
        std::vector<float> c(std::size_t(model.modeCount()), 0.0f);
        for (std::size_t j = 0; j < c.size() && 4 * (j + 1) <= raw_size; ++j)
            std::memcpy(&c[j], raw + raw_size - 4 * (j + 1), 4);  // any bits, NaN included
        std::vector<std::uint8_t> pixels(48 * 40 * 4);
        aamrt::Pose pose = aamrt::defaultPose(model, 48, 40);
        if (raw_size >= 8)
            pose.rotation = float(raw[raw_size / 2]) * 0.05f, pose.scale *= 0.5f + float(raw[raw_size / 3]) / 64.0f;
        for (int f = 0; f < 5; ++f) {
            const aamrt::Frame frame{pixels.data(), 48, 40, 48 * 4, aamrt::PixelFormat(f)};
            renderer.render(c.data(), int(c.size()), pose, frame, {1, 2, 3});
        }
        if (model.hasHead3d() && raw_size >= 12) {  // turned by angles taken from the input
            aamrt::HeadPose head;
            std::memcpy(&head.yaw, raw, 4);
            std::memcpy(&head.pitch, raw + 4, 4);
            std::memcpy(&head.roll, raw + 8, 4);
            renderer.render(c.data(), int(c.size()), pose, {pixels.data(), 48, 40, 48 * 3, aamrt::PixelFormat::Rgb888},
                            {}, nullptr, &head);
            const aamrt::HeadPose turned{0.6f, -0.3f, 0.2f};
            renderer.render(c.data(), int(c.size()), pose, {pixels.data(), 48, 40, 48 * 3, aamrt::PixelFormat::Rgb888},
                            {}, nullptr, &turned);
            // The expression put at the input's angles and at a fixed pose (C_BY_ANGLES), then drawn.
            std::vector<float> seen(c.size());
            for (const aamrt::HeadPose& at : {head, turned})
                if (aamrt::cAtHead(model, c.data(), int(c.size()), at, seen.data()) == aamrt::Status::Ok)
                    renderer.render(seen.data(), int(seen.size()), pose,
                                    {pixels.data(), 48, 40, 48 * 3, aamrt::PixelFormat::Rgb888}, {});
        }
        for (int e = 0; e < model.expressionCount(); ++e)
            if (model.expressionParams(e, c.data()))
                renderer.render(c.data(), int(c.size()), pose, {pixels.data(), 48, 40, 48 * 3, aamrt::PixelFormat::Rgb888},
                                {});
    }
    std::free(arena);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    // The loader needs a 16-byte-aligned buffer, like a mapping or an aligned static array.
    auto* copy = static_cast<std::uint8_t*>(std::aligned_alloc(16, (size + 15) / 16 * 16 + 16));
    if (!copy)
        return 0;
    if (size)
        std::memcpy(copy, data, size);
    tryModel(copy, size, data, size);
    repairCrcs(copy, size);
    tryModel(copy, size, data, size);
    std::free(copy);
    return 0;
}
