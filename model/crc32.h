// CRC-32 (IEEE 802.3, the zlib/PNG polynomial), for model files.
#pragma once

#include <cstddef>
#include <cstdint>

namespace aam {

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0);

}  // namespace aam
