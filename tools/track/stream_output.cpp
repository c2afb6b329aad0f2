#include "stream_output.h"

#include "error.h"
#include "fit_model.h"

#include <cmath>

namespace aam::track {

namespace {

constexpr float kHeadStreamQ = 0.2f;  // the default quantiser of a stream that sends the angles

}  // namespace

int streamPacketVersion(const TrackArgs& a)
{
    // Every model's stream is the newest unless asked: each version has been cheaper than the last.
    return a.stream_version > 0 ? a.stream_version : aamrt::stream::kVersion;
}

StreamOutput::StreamOutput(const TrackArgs& a, const AamModel& model, double fps, double lost_residual)
    : args_(a), doubt_(a.doubt, fit::boundingBox(model.frame.mean_shape).width, lost_residual), fps_(fps),
      packet_version_(streamPacketVersion(a)), sends_head_(!model.shape3d.empty() && packet_version_ >= 3)
{
    const Vec sd = model.appearanceSd();
    for (Eigen::Index i = 0; i < sd.size(); ++i)
        sd_.push_back(float(sd[i]));
    c_.resize(sd_.size());
}

void StreamOutput::send(const TrackedFrame& t, int width, int height)
{
    if (!opened_)
        open(width, height);
    if (!t.fit.converged) {
        // The slot is kept, flagged: the receiver shows the face before it again, and a
        // recorded call stays as long as its source.
        if (!sink_.sendHeld())
            fail(sink_.error());
        have_light_ = false;  // the face comes back in a light of its own
        doubt_.forget();
        return;
    }
    if (doubt_.doubtful(t)) {
        if (!sink_.sendHeld())
            fail(sink_.error());
        return;
    }
    for (std::size_t i = 0; i < c_.size(); ++i)
        c_[i] = float(t.params.c[Eigen::Index(i)]);
    aamrt::Pose pose;
    pose.scale = float(t.pose.scale), pose.rotation = float(t.pose.rotation);
    pose.tx = float(t.pose.tx), pose.ty = float(t.pose.ty);
    const aamrt::Light light = smoothLight(t.light);
    aamrt::HeadAngles head;
    if (t.head)
        head.yaw = float(t.head->yaw), head.pitch = float(t.head->pitch), head.roll = float(t.head->roll);
    if (!sink_.send(c_.data(), int(c_.size()), pose, args_.stream_light ? &light : nullptr,
                    sends_head_ && t.head ? &head : nullptr))
        fail(sink_.error());
}

void StreamOutput::finish()
{
    if (opened_ && !sink_.close())
        fail(sink_.error());
}

// The light as measured jitters from frame to frame with the expression and the fit (a
// mouth opening darkens the texture as a dimmer light would); light itself changes slowly.
// An exponential average over light_smoothing seconds keeps what is light.
aamrt::Light StreamOutput::smoothLight(const ChannelLight& measured)
{
    const double tau = args_.light_smoothing * (fps_ > 0 ? fps_ : 25.0);
    const double k = have_light_ && tau > 0 ? 1.0 - std::exp(-1.0 / tau) : 1.0;
    for (int ch = 0; ch < 3; ++ch) {
        light_.gain[ch] += k * (measured.gain[ch] - light_.gain[ch]);
        light_.offset[ch] += k * (measured.offset[ch] - light_.offset[ch]);
    }
    have_light_ = true;
    aamrt::Light out;
    for (int ch = 0; ch < 3; ++ch)
        out.gain[ch] = float(light_.gain[ch]), out.offset[ch] = float(light_.offset[ch]);
    return out;
}

void StreamOutput::open(int width, int height)
{
    aamrt::StreamSettings s;
    s.model_id = aamrt::modelFingerprint(sd_.data(), int(sd_.size()));
    s.mode_count = int(sd_.size());
    s.frame_rate = float(fps_);
    s.frame_width = width, s.frame_height = height;
    // The head's angles cost 4-7 bits a frame; a coarser c pays for them, so that the call stays
    // within 2 kbit/s at 25 fps (cap12_edit: 34.66 dB against 34.70 at q 0.08; docs/avatar-stream.md).
    s.q = sends_head_ && !args_.stream_q_given ? kHeadStreamQ : args_.stream_settings.q;
    s.key_interval = args_.stream_settings.key_interval;
    s.frames_per_packet = args_.stream_settings.frames_per_packet;
    s.packet_version = packet_version_;
    s.translation_step = args_.stream_settings.translation_step;
    s.rotation_step = args_.stream_settings.rotation_step;
    s.log_scale_step = args_.stream_settings.log_scale_step;
    s.expression_apart = args_.frontal_c;  // the player puts the turn back (docs/avatar-stream.md, "Flags")
    const bool ok = args_.stream.empty() ? sink_.openFile(args_.stream_file.c_str(), s, sd_.data())
                                         : sink_.openUdp(args_.stream.c_str(), s, sd_.data());
    if (!ok)
        fail(sink_.error());
    opened_ = true;
}

}  // namespace aam::track
