// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320; the zlib/PNG one), table-free.
#pragma once

#include <cstddef>
#include <cstdint>

namespace aamrt {

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0);

}  // namespace aamrt
