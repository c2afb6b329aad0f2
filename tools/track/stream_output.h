// The avatar stream (docs/avatar-stream.md) that aam-track sends, to a UDP receiver or a file,
// named by the model's fingerprint so that it drives this person's face only. Opened at the
// first frame: the header carries the frame's size, which the pose is in. A lost frame keeps its
// slot (held, flagged); a doubtful fit (fit_doubt.h) is held too; the light sent is smoothed.
#pragma once

#include "face_tracker.h"
#include "fit_doubt.h"
#include "track_args.h"

#include "aam_model.h"
#include "avatar_stream_io.h"

#include <vector>

namespace aam::track {

// The packet version sent: --stream-version, else the newest (5) for every model; older players
// need --stream-version (4 for players older than version 5, 3 for those older than version 4, 2
// for those older than the angles).
int streamPacketVersion(const TrackArgs& a);

class StreamOutput {
public:
    StreamOutput(const TrackArgs& a, const AamModel& model, double fps, double lost_residual);
    // Whether the head's angles are sent (a model with a 3D shape, packet version 3).
    bool sendsHeadAngles() const { return sends_head_; }
    // Sends the frame's c, pose, light and head angles, or a held frame when it was lost or is doubtful.
    // Throws aam::Error when the stream cannot be written.
    void send(const TrackedFrame& t, int width, int height);
    void finish();
    const aamrt::host::AvatarStreamSink& sink() const { return sink_; }
    const FitDoubt& doubt() const { return doubt_; }

private:
    aamrt::Light smoothLight(const ChannelLight& measured);
    void open(int width, int height);

    const TrackArgs& args_;
    ChannelLight light_;
    bool have_light_ = false;
    FitDoubt doubt_;
    double fps_;
    int packet_version_;
    bool sends_head_;
    std::vector<float> sd_, c_;
    aamrt::host::AvatarStreamSink sink_;
    bool opened_ = false;
};

}  // namespace aam::track
