#include "stdin_input.h"

#include "target_text.h"

#include <cerrno>
#include <cstring>
#include <poll.h>
#include <unistd.h>

namespace aam::player {

LineInput::LineInput(int fd, const char* sourceName, LiveTarget& target, FaultCounter& faults)
    : fd_(fd), sourceName_(sourceName), target_(target), faults_(faults)
{
}

int LineInput::takeLine(const char* begin, const char* end)
{
    ++lines_;
    float c[kMaxParams];
    TextParse parsed = parseTargetText(begin, end, target_.space(), c);
    if (parsed.result == TextResult::Fault) {
        faults_.record(parsed.fault, sourceName_, parsed.detail);
        return 0;
    }
    if (parsed.result == TextResult::Empty)
        return 0;
    target_.set(c);
    return 1;
}

int LineInput::feed(const char* data, size_t size)
{
    int taken = 0;
    for (size_t i = 0; i < size; ++i) {
        char ch = data[i];
        if (ch == '\n') {
            if (!discarding_)
                taken += takeLine(buffer_, buffer_ + used_);
            discarding_ = false;
            used_ = 0;
        } else if (discarding_) {
            continue;
        } else if (used_ == sizeof buffer_) {
            ++lines_;
            faults_.record(Fault::LineTooLong, sourceName_, "longer than 1024 bytes");
            discarding_ = true;
            used_ = 0;
        } else {
            buffer_[used_++] = ch;
        }
    }
    return taken;
}

int LineInput::poll()
{
    if (eof_ || fd_ < 0)
        return 0;
    pollfd p{fd_, POLLIN, 0};
    int ready;
    do {
        ready = ::poll(&p, 1, 0);
    } while (ready < 0 && errno == EINTR);
    if (ready < 0)
        return -errno;
    if (ready == 0 || !(p.revents & (POLLIN | POLLHUP | POLLERR)))
        return 0;
    char chunk[4096];
    ssize_t got;
    do {
        got = ::read(fd_, chunk, sizeof chunk);
    } while (got < 0 && errno == EINTR);
    if (got < 0)
        return errno == EAGAIN ? 0 : -errno;
    if (got == 0) {
        // End of input: a last line without newline still counts.
        eof_ = true;
        int taken = (used_ > 0 && !discarding_) ? takeLine(buffer_, buffer_ + used_) : 0;
        used_ = 0;
        return taken;
    }
    return feed(chunk, size_t(got));
}

}  // namespace aam::player
