// aam-track's command line: what to track (one source), where the results go, how the fit and
// the stream are set.
#pragma once

#include "fit_doubt.h"

#include "aamrt/avatar_stream.h"

#include <string>

namespace aam::track {

struct TrackArgs {
    std::string model, device, camera, replay, input;
    std::string osc, params_out, sequence_out, timing_out, overlay, landmarks_out, plot, stream, stream_file;
    aamrt::StreamSettings stream_settings;  // the format's defaults unless given, but the pose steps (track_args.cpp)
    bool stream_q_given = false;            // --stream-q given: else a stream with the angles is coarser
    int stream_version = 0;                 // packet version; 0: 3 for a model with a 3D shape, else 2
    bool stream_light = true;               // send the light the face is seen in
    double light_smoothing = 0;             // seconds: time constant of the light sent
    bool frontal_c = false;                 // c of the expression seen straight on (a 3D model)
    DoubtLimits doubt;          // fits held, not sent, although converged
    std::string solver = "project-out", channels = "luminance";
    double fps = -1;         // -1: not given; > 0: the stream's rate, files paced at it, asked of a camera; 0: no pacing
    long max_frames = 0;     // 0: every frame
    double lost_residual = 0;
    double shape3d_weight = -1;  // < 0: the model's own (Shape3dModel::fit_weight)
    int verbose = 0;
};


// Fills `a` from the command line. Returns -1 when the run should go on, else the exit status
// (0 after --help, non-zero after saying what is wrong).
int parseTrackArgs(int argc, char** argv, TrackArgs& a);

}  // namespace aam::track
