// Reading an .aamq model file for the device programs (aam-play, aam-stream-send,
// aam-stream-bench): the whole file into a 16-byte-aligned buffer, as the runtime's loader needs,
// after checking from its first bytes that it is one model of the length its header records
// (a 3 GB file that is no model is refused at once).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>

namespace aam::stream {

struct FreeBuffer {
    void operator()(void* p) const { std::free(p); }
};
using AlignedBuffer = std::unique_ptr<std::uint8_t, FreeBuffer>;

// `bytes` rounded up to 16, and 16 more (the runtime reads whole 16-byte blocks); null when out of memory.
AlignedBuffer allocateAligned(std::size_t bytes);

// False after printing "PROGRAM: PATH: problem" on stderr.
bool readAamqFile(const char* program, const char* path, AlignedBuffer& data, std::size_t& size);

}  // namespace aam::stream
