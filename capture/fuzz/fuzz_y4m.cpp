// Fuzz target: any bytes as a Y4M stream (through a memfd: the reader takes a file descriptor,
// as it does for a pipe). It must return frames or a clean error, and every frame it accepts
// must convert without touching memory outside its payload.
#include "convert.h"
#include "y4m_source.h"

#include <sys/mman.h>
#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using namespace aam::capture;
    const int fd = memfd_create("fuzz-y4m", MFD_CLOEXEC);
    if (fd < 0)
        return 0;
    if (size > 0 && ::write(fd, data, size) != ssize_t(size)) {
        ::close(fd);
        return 0;
    }
    ::lseek(fd, 0, SEEK_SET);
    std::unique_ptr<FrameSource> source;
    if (!openY4mFd(fd, "fuzz-input", source).isOk())
        return 0;  // the reader closed the descriptor
    Frame frame;
    cv::Mat image;
    for (int i = 0; i < 16 && source->next(frame).isOk(); ++i)
        convertFrame(source->format(), frame, i % 2 ? ImageKind::Grey : ImageKind::Natural, image);
    return 0;
}
