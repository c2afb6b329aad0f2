// Writing files so that a full disk, an unwritable folder or a crash never leaves half a file
// under the final name: the shared output writer (output/output_file.h) writes a regular file
// to a hidden temporary beside it (".NAME.tmp-PID-N"), fsyncs and renames it over the final
// name; a symlink's target is replaced the same way, a FIFO or character device is written
// straight through.
#pragma once

#include "capture_status.h"

#include <cstddef>
#include <string>

namespace aam::capture {

// The whole sequence for one file held in memory; on failure `path` keeps what it had.
Status writeFileAtomically(const std::string& path, const void* data, std::size_t size);

}  // namespace aam::capture
