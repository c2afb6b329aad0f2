// aam-track's run: the source opened, each frame tracked and its results sent to every output
// asked for, a summary at the end. docs/tracking.md.
#pragma once

#include "track_args.h"

namespace aam::track {

// SIGINT and SIGTERM end the run cleanly (outputs closed, the summary printed); a closed output
// pipe is a write error with a message, not a signal.
void installSignalHandlers();

// The exit status; throws aam::Error (or another std::exception) with the problem.
int runTrack(const TrackArgs& a);

}  // namespace aam::track
