// Live targets from a file descriptor (stdin), one per line (see target_text.h). Read without
// blocking: poll() with no timeout, then one read() into a fixed line buffer. A line longer
// than the buffer is dropped (counted as LineTooLong) up to its newline.
#pragma once

#include "input_faults.h"
#include "live_target.h"

#include <cstddef>

namespace aam::player {

class LineInput {
public:
    LineInput(int fd, const char* sourceName, LiveTarget& target, FaultCounter& faults);
    // Reads what is available and applies every complete line. Returns the number of targets
    // taken, or a negative errno on a read error. No allocation.
    int poll();
    // Feeds bytes directly (what poll() does with what it read); for tests and other transports.
    int feed(const char* data, size_t size);
    bool atEnd() const { return eof_; }
    uint64_t lines() const { return lines_; }

private:
    int takeLine(const char* begin, const char* end);

    int fd_;
    const char* sourceName_;
    LiveTarget& target_;
    FaultCounter& faults_;
    char buffer_[1024];
    size_t used_ = 0;
    bool discarding_ = false;  // inside an overlong line
    bool eof_ = false;
    uint64_t lines_ = 0;
};

}  // namespace aam::player
