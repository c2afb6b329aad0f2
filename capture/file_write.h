// Writing files so that a full disk, an unwritable folder or a crash never leaves half a file
// under the final name: write a temporary beside it, fsync, then rename over the final name.
#pragma once

#include "status.h"

#include <cstddef>
#include <string>

namespace aam::capture {

// "DIR/.NAME.tmp-PID": hidden, in the same folder (rename is atomic only within one file system).
std::string temporaryPathFor(const std::string& path);
// write() until done, retrying on EINTR; ENOSPC and friends come back as errors naming `name`.
Status writeAll(int fd, const void* data, std::size_t size, const std::string& name);
// fsync and close `fd` (the open temporary), then rename it to `finalPath`; on any failure the
// temporary is removed and `finalPath` keeps what it had.
Status commitTemporary(int fd, const std::string& tempPath, const std::string& finalPath);
// The whole sequence for one file held in memory.
Status writeFileAtomically(const std::string& path, const void* data, std::size_t size);

}  // namespace aam::capture
