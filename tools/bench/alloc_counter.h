// Counts heap allocations of the whole program: malloc, calloc, realloc, memalign,
// aligned_alloc, posix_memalign and every form of operator new (which go through malloc) are
// replaced by counting versions in alloc_counter.cpp. Link that file into one executable only
// (the replacements are global), never into a sanitizer build (ASan owns malloc).
// Used by the runtime's zero-allocation test and by aam-bench's per-frame allocation counts.
#pragma once

namespace aam::alloc {

// Allocations since the program started.
long count();

}  // namespace aam::alloc
