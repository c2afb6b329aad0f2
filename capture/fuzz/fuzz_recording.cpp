// Fuzz target: any bytes as a recording. The reader must return frames or a clean error, and
// every frame it accepts must convert without touching memory outside its payload.
#include "convert.h"
#include "recording.h"

#include <cstdio>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using namespace aam::capture;
    if (size == 0)
        return 0;
    std::FILE* file = fmemopen(const_cast<std::uint8_t*>(data), size, "rb");
    if (!file)
        return 0;
    RecordingReader reader;
    if (!reader.open(file, "fuzz-input").isOk())
        return 0;
    Frame frame;
    cv::Mat image;
    // Bounded: a recording of tiny frames could hold many; a handful exercises every path.
    for (int i = 0; i < 16 && reader.next(frame).isOk(); ++i)
        if (!isCompressed(reader.format().fourcc))
            convertFrame(reader.format(), frame, i % 2 ? ImageKind::Grey : ImageKind::Natural, image);
    return 0;
}
