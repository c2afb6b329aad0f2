// Test helper: the frames of an avatar stream file as the player's reader decodes them, one line
// a frame: "INDEX HELD HAS_ANGLES YAW PITCH ROLL" (degrees), for the shell tests to compare the
// head's angles received with the ones aam-track wrote into --landmarks-out.
//   stream_angles_dump MODEL.aamq STREAM.aams
#include "aamq_file.h"
#include "avatar_stream_io.h"

#include <cstdio>

int main(int argc, char** argv)
{
    if (argc != 3) {
        std::fprintf(stderr, "usage: stream_angles_dump MODEL.aamq STREAM.aams\n");
        return 2;
    }
    aamrt::host::HostedModel model;
    if (!aamrt::host::loadAamqFile("stream_angles_dump", argv[1], aamrt::host::HostedUse::Decode, model))
        return 1;
    aamrt::host::StreamFileReader reader;
    if (!reader.open(argv[2], model.model)) {
        std::fprintf(stderr, "stream_angles_dump: %s\n", reader.error());
        return 1;
    }
    aamrt::StreamFrame frame;
    for (int i = 0; reader.next(&frame); ++i)
        std::printf("%d %d %d %.3f %.3f %.3f\n", i, frame.held ? 1 : 0, frame.has_head_angles ? 1 : 0,
                    double(frame.head.yaw), double(frame.head.pitch), double(frame.head.roll));
    std::printf("# packet version %d, file version %d, q %.3f\n", reader.decoder().packetVersion(),
                reader.decoder().fileVersion(), double(reader.settings().q));
    return 0;
}
