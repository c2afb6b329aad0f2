// Reading an .aamq model file for the host programs (aam-play, aam-stream-send, aam-stream-bench,
// aam-bench, `aam inspect`, the exporter's checks): the whole file into a 16-byte-aligned buffer,
// as the runtime's loader needs, after checking from its first bytes that it is one model of the
// length its header records (a 3 GB file that is no model is refused at once); then the model
// loaded from it and, for rendering, the renderer set up in an arena sized for that model.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>

#include "aamrt/model.h"
#include "aamrt/renderer.h"

namespace aamrt::host {

struct FreeBuffer {
    void operator()(void* p) const { std::free(p); }
};
using AlignedBuffer = std::unique_ptr<std::uint8_t, FreeBuffer>;

// `bytes` rounded up to 16, and 16 more (the runtime reads whole 16-byte blocks); null when out of memory.
AlignedBuffer allocateAligned(std::size_t bytes);

// A loaded .aamq: the file's bytes (the model points into them), the model, and the renderer
// with its arena (sized at load; empty when only decoding). Neither copied nor moved: the model
// and the renderer hold pointers into the buffers.
struct HostedModel {
    AlignedBuffer bytes;
    std::size_t byte_count = 0;
    aamrt::Model model;
    AlignedBuffer arena;
    std::size_t arena_bytes = 0;
    aamrt::Renderer renderer;  // set its SIMD level before loading, if not the widest

    HostedModel() = default;
    HostedModel(const HostedModel&) = delete;
    HostedModel& operator=(const HostedModel&) = delete;
};
enum class HostedUse { Decode, Render };

// PATH read whole into aligned memory, after its first bytes showed it is one .aamq of the
// length its header records, and loaded, the renderer set up for Render. False after
// printing "PROGRAM: PATH: problem" on stderr.
bool loadAamqFile(const char* program, const char* path, HostedUse use, HostedModel& out);

// The same from bytes in memory (copied into aligned memory). False after writing the problem
// into `error`.
bool loadAamqBytes(const std::uint8_t* data, std::size_t size, HostedUse use, HostedModel& out, char* error,
                   std::size_t errorSize);

}  // namespace aamrt::host
