// File helpers shared by the desktop tools: whole-file reads and atomic writes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace aam {

// At most `max_bytes` of the file (all of it by default). A folder is refused by name.
std::vector<std::uint8_t> readFileBytes(const std::string& path, std::size_t max_bytes = SIZE_MAX);
std::string readFileText(const std::string& path);

// Writes bytes to `path` with the programs' one output writer (output/output_file.h): a regular
// file (or a symlink's target) through a temporary in the same folder, synced and renamed, so a
// crash or a full disk leaves either the old file or the new one, never half of one; a
// character device, a FIFO or "-" (stdout) written straight through, never replaced.
void writeFileAtomic(const std::string& path, const void* data, std::size_t size);
inline void writeFileAtomic(const std::string& path, const std::string& text)
{
    writeFileAtomic(path, text.data(), text.size());
}
inline void writeFileAtomic(const std::string& path, const std::vector<std::uint8_t>& bytes)
{
    writeFileAtomic(path, bytes.data(), bytes.size());
}

// Throws aam::Error naming `path` when writeFileAtomic(path, ...) could not create its
// temporary file there (no such folder, not a folder, read-only), by creating and removing
// one: a long job checks its outputs first instead of failing after writing some of them. A
// device, FIFO or "-" needs no temporary and passes.
void checkWritable(const std::string& path);

}  // namespace aam
