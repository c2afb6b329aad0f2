// aam-track's run: the source opened, each frame tracked and its results sent to every output
// asked for, a summary at the end. docs/tracking.md.
#pragma once

#include "track_args.h"

namespace aam::track {

// The exit status; throws aam::Error (or another std::exception) with the problem.
int runTrack(const TrackArgs& a);

}  // namespace aam::track
