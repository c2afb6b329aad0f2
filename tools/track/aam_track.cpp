// aam-track MODEL (--device /dev/videoN | --camera ID | --replay REC | --input FILE.y4m | --input -)
//           [--osc HOST:PORT] [--stream HOST:PORT | --stream-file F.aams] [--params-out F.txt] [--landmarks-out F.txt] [--overlay OUT.y4m]
//           [--plot F.png] [--fps N|0] [--frames N] [-v]
// Tracks the model's face through a camera's frames, a recording or a Y4M video (a file or a pipe
// from ffmpeg) and sends its parameters on. docs/tracking.md.
#include "track_args.h"
#include "track_run.h"

#include <csignal>
#include <cstdio>
#include <exception>

int main(int argc, char** argv)
{
    aam::track::TrackArgs a;
    if (const int status = aam::track::parseTrackArgs(argc, argv, a); status >= 0)
        return status;
    // Past a file size limit (ulimit -f) a write fails with EFBIG, which drops that output only,
    // instead of the signal killing the run with every output's temporary left behind.
    std::signal(SIGXFSZ, SIG_IGN);
    try {
        return aam::track::runTrack(a);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "aam-track: %s\n", e.what());
        return 1;
    }
}
