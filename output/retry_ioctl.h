// An ioctl that a signal interrupted is retried, not reported (the kernel's V4L2 capture example's
// xioctl): shared by the V4L2 capture and the player's framebuffer, both of which run while
// SIGINT and SIGTERM ask them to stop cleanly.
#pragma once

#include <cerrno>
#include <sys/ioctl.h>

namespace aam::output {

// 0, or the negative errno of a failure other than EINTR.
inline int retryIoctl(int fd, unsigned long request, void* arg)
{
    int r;
    do {
        r = ::ioctl(fd, request, arg);
    } while (r == -1 && errno == EINTR);
    return r == -1 ? -errno : 0;
}

}  // namespace aam::output
