// libFuzzer target for capture recordings (.aamrec) that reaches past their checksums: every
// frame's payload CRC-32 is recomputed before the reader sees the input, so mutated payloads
// reach the payload checks and the pixel converters, not only the CRC comparison (the plain
// target, capture/fuzz/fuzz_recording.cpp, sees mutated payloads refused at the CRC). Built
// and run by scripts/ci/33-recording-fuzz.sh. Reads like capture/fuzz/fuzz_recording.cpp.
#include "convert.h"
#include "recording.h"

#include <cstdio>
#include <cstring>
#include <vector>
#include <zlib.h>

namespace {

namespace rec = aam::capture::recording;

std::uint32_t getU32(const std::uint8_t* p)
{
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

void putU32(std::uint8_t* p, std::uint32_t v)
{
    for (int i = 0; i < 4; ++i)
        p[i] = std::uint8_t(v >> (8 * i));
}

// Walks the frame records as the reader does and writes each whole payload's CRC into its
// header; stops at the first record that does not fit.
void repairFrameCrcs(std::vector<std::uint8_t>& bytes)
{
    std::size_t at = rec::kHeaderBytes;
    while (at + rec::kFrameHeaderBytes <= bytes.size()) {
        std::uint8_t* header = bytes.data() + at;
        const std::size_t size = getU32(header + 16);
        if (size > bytes.size() - at - rec::kFrameHeaderBytes)
            return;
        const std::uint8_t* payload = header + rec::kFrameHeaderBytes;
        putU32(header + 20, std::uint32_t(crc32(crc32(0L, Z_NULL, 0), payload, uInt(size))));
        at += rec::kFrameHeaderBytes + size;
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using namespace aam::capture;
    if (size == 0)
        return 0;
    std::vector<std::uint8_t> bytes(data, data + size);
    repairFrameCrcs(bytes);
    std::FILE* file = fmemopen(bytes.data(), bytes.size(), "rb");
    if (!file)
        return 0;
    RecordingReader reader;
    if (!reader.open(file, "fuzz-input").isOk())
        return 0;
    Frame frame;
    cv::Mat image;
    // Bounded: a recording of tiny frames could hold many; a handful exercises every path.
    for (int i = 0; i < 16 && reader.next(frame).isOk(); ++i)
        if (!isCompressed(reader.format().fourcc))
            convertFrame(reader.format(), frame, i % 2 ? ImageKind::Grey : ImageKind::Natural, image);
    return 0;
}
