// libFuzzer target: the float model loader on arbitrary bytes (parse or aam::Error, nothing else).
// The checksum would stop almost every mutation at the door, so the target recomputes it: the
// fuzzer then reaches the record parser and the validation behind it.
#include "aam_model.h"
#include "aamrt/crc32.h"
#include "error.h"

#include <cstring>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    std::vector<std::uint8_t> bytes(data, data + size);
    if (bytes.size() >= 4) {
        std::uint32_t crc = aamrt::crc32(bytes.data(), bytes.size() - 4);
        std::memcpy(bytes.data() + bytes.size() - 4, &crc, 4);
    }
    try {
        aam::parseModel(bytes, "fuzz.aam");
    } catch (const aam::Error&) {
    }
    return 0;
}
