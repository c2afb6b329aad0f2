// Parameter sequences for the avatar stream's tests and benchmark: text files of one frame a
// line, c_1 .. c_m and optionally the pose (scale rotation tx ty, sender pixels); '#' starts a
// comment. tools/stream/make_sequence.py writes them from real photos (aam project), the tracker
// (--params-out) from video. Tool code: allocates freely.
#pragma once

#include "aamrt/renderer.h"

#include <string>
#include <vector>

namespace aam::stream {

struct ParamFrame {
    std::vector<float> c;
    aamrt::Pose pose;
    bool has_pose = false;
};

// Reads `path`: each line has `modes` values, or `modes` + 4 with the pose. False with `error`
// naming the file and line otherwise.
bool readParamSequence(const std::string& path, int modes, std::vector<ParamFrame>& frames, std::string& error);

// Moves from each frame to the next over `steps` frames (smoothstep in time, c and pose
// component by component, the rotation the short way round): a face going from one photo's
// expression and position to the next at video rate. steps 1 returns the frames unchanged.
std::vector<ParamFrame> interpolateSequence(const std::vector<ParamFrame>& keys, int steps);

}  // namespace aam::stream
