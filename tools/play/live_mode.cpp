#include "play_modes.h"

#include "avatar_stream_io.h"
#include "params_line.h"
#include "player.h"
#include "test_pattern.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>

namespace aam::player {

namespace {

using Buffer = aamrt::host::AlignedBuffer;
using aamrt::host::allocateAligned;

constexpr float kMaxHeadDegrees = 90.0f;  // a turn, nod or tilt past this shows no face

// What the player library needs of the model: the dimension of c, its clamp limits and the
// named expressions the trainer stored.
class ModelParameters final : public ParameterSpace {
public:
    ModelParameters(const aamrt::Model& model, float clamp_sd)
        : model_(model), clamp_sd_(clamp_sd), hint_(expressionHintFor(model))
    {
    }
    // c, then (a model with a 3D shape) the head's yaw, pitch and roll in degrees.
    int dimension() const override { return model_.modeCount() + headValues(); }
    int headValues() const override { return model_.hasHead3d() ? 3 : 0; }
    float limit(int i) const override { return i < model_.modeCount() ? clamp_sd_ * model_.modeSd(i) : kMaxHeadDegrees; }
    float sd(int i) const override { return i < model_.modeCount() ? model_.modeSd(i) : 1.0f; }
    bool expression(const char* name, float* c) const override
    {
        const int e = model_.findExpression(name);
        if (e < 0)
            return false;
        model_.expressionParams(e, c);
        return true;
    }
    const char* unknownExpressionHint() const override { return hint_.c_str(); }

private:
    const aamrt::Model& model_;
    float clamp_sd_;
    std::string hint_;
};

}  // namespace

// Live mode: the player library drives c, paces frames and shows them on the display.
int runLive(const PlayArgs& o, PlayerOptions play, Runtime* rt)
{
    Diagnostic pd;
    std::unique_ptr<ParameterSpace> space;
    if (rt)
        space = std::make_unique<ModelParameters>(rt->model, o.clamp_sd);
    else
        space = std::make_unique<ExpressionTable>(std::vector<float>(8, 3.0f));
    // Writing only files needs no pacing unless asked: frame times come from the frame index.
    if (!play.paceGiven)
        play.pace = play.display != DisplayKind::None || play.stdinInput || play.oscInput ||
                    play.streamInput;
    Player player;
    if (player.open(play, *space, pd) < 0) {
        std::fprintf(stderr, "aam-play: %s\n", pd.text);
        return 1;
    }
    int width = o.width, height = o.height;
    aamrt::PixelFormat format = o.format;
    if (Display* display = player.display()) {
        width = display->frameWidth();
        height = display->frameHeight();
        if (!o.format_given)
            format = display->preferredFormat();
        if (o.size_given && (o.width != width || o.height != height))
            std::fprintf(stderr, "aam-play: note: --size %dx%d ignored; the display takes %dx%d\n", o.width, o.height,
                         width, height);
    }
    const int stride = width * aamrt::bytesPerPixel(format);
    Buffer pixels = allocateAligned(std::size_t(stride) * height);
    const aamrt::Frame frame{pixels.get(), width, height, stride, format};  // the displays' Frame too
    FrameWriter writer;
    if (o.output && !openWriter(o, width, height, format, int(std::lround(play.fps)), writer))
        return 1;
    const aamrt::Pose pose = rt ? aamrt::defaultPose(rt->model, width, height, float(play.margin)) : aamrt::Pose{};
    // The avatar stream: its frames, once one has arrived, take precedence over every other
    // input; the last one is held while none comes.
    std::unique_ptr<aamrt::host::AvatarStreamSource> stream;
    const std::string stream_allow_text = std::string("--stream-allow ") + play.streamAllow.text() +
                                          ": add its address or network to hear it";
    if (play.streamInput && rt) {
        stream = std::make_unique<aamrt::host::AvatarStreamSource>();
        char error[256];
        if (stream->open(rt->model, play.streamBind.c_str(), play.streamPort, error, sizeof error) < 0) {
            std::fprintf(stderr, "aam-play: %s\n", error);
            return 1;
        }
        if (!play.streamAllow.allowsAny())
            stream->setSenderCheck(&SenderAllow::check, &play.streamAllow, stream_allow_text.c_str());
        if (play.verbose)
            std::fprintf(stderr, "aam-play: avatar stream on %s:%d (model %08x), senders allowed: %s\n",
                         play.streamBind.c_str(), stream->port(), unsigned(stream->decoder().modelId()),
                         play.streamAllow.text());
    }

    // The timing log: written from a fixed line buffer through the output writer (no allocation).
    aam::output::OutputFile timing;
    if (o.timing_out && !timing.open(o.timing_out)) {
        std::fprintf(stderr, "aam-play: %s\n", timing.error());
        return 1;
    }
    unsigned long long stream_frames_taken = 0;
    bool refusal_told = false;  // that the stream cannot be drawn with this model, said once

    const float* c = nullptr;
    int r = 0, status = 0;
    while ((r = player.beginFrame(&c, pd)) == 1) {
        aamrt::Pose frame_pose = pose;
        const aamrt::Light* light = nullptr;
        aamrt::HeadPose head, seen;
        bool from_stream = false, stream_turned = false;
        float seen_c[aamrt::stream::kMaxModes];
        const bool turned = rt && space->headValues() == 3;  // the head at the script's or OSC's pose
        if (turned)
            head = headPoseOf(c + space->modeCount());
        if (stream) {
            if (int got = stream->poll(stderr); got < 0) {
                std::fprintf(stderr, "aam-play: reading the avatar stream: %s\n", std::strerror(-got));
                status = 1;
                break;
            }
            aamrt::Pose sent;
            const float* received = nullptr;
            const bool taken = stream->takeFrame(&received, &sent);
            stream_frames_taken += taken ? 1 : 0;
            const char* refusal = stream->hasFrame() ? expressionRefusal(play, stream->decoder().settings(), *rt) : nullptr;
            if (refusal && !refusal_told) {
                // Not drawn: the face would look straight on whatever way the sender turned.
                std::fprintf(stderr, "aam-play: avatar stream not drawn: %s\n", refusal);
                refusal_told = true;
            }
            if ((taken || stream->hasFrame()) && !refusal) {
                // As the sender saw it, unless --stream-head asks for another yaw and pitch.
                from_stream = true;
                c = streamParams(play, stream->decoder().settings(), *rt, stream->heldParams(),
                                 stream->heldHeadAngles(), seen_c);
                frame_pose = streamPose(stream->heldPose(), stream->decoder().settings(), *rt, play, width, height);
                light = play.streamLight ? &stream->heldLight() : nullptr;
                // `live`: the head the other inputs ask for (the player's head values), else
                // the option's.
                const aamrt::HeadPose asked = head;
                stream_turned = streamHeadPose(play, *rt, stream->heldHeadAngles(), stream->heldPose(), head, seen,
                                               play.streamHeadLive && turned ? &asked : nullptr);
            }
        }
        if (rt) {
            const int m = space->modeCount();
            const aamrt::Status st =
                from_stream && stream_turned ? rt->renderer.render(c, m, frame_pose, frame, o.background, light, head, seen)
                                             : rt->renderer.render(c, m, frame_pose, frame, o.background, light,
                                                                   turned && !from_stream ? &head : nullptr);
            if (st != aamrt::Status::Ok) {
                std::fprintf(stderr, "aam-play: frame %lld: render failed: %s\n", (long long)player.frameIndex(),
                             aamrt::statusText(st));
                status = 1;
                break;
            }
        } else {
            renderTestPattern(*space, c, frame);
        }
        // The file output before endFrame: the frame time -v reports is what the whole frame
        // costs (a slow disk or pipe drops slots, and the figures must show why).
        if (o.output && !writer.write(frame)) {
            std::fprintf(stderr, "aam-play: %s\n", writer.error());
            status = 1;
            break;
        }
        if (timing.isOpen()) {
            timespec now{};
            clock_gettime(CLOCK_MONOTONIC, &now);
            char line[96];
            const int n = std::snprintf(line, sizeof line, "%lld %llu %lld\n", (long long)player.frameIndex(),
                                        stream_frames_taken, (long long)now.tv_sec * 1000000000LL + now.tv_nsec);
            if (!timing.write(line, std::size_t(n))) {
                std::fprintf(stderr, "aam-play: %s\n", timing.error());
                status = 1;
                break;
            }
        }
        if (player.endFrame(frame, pd) < 0) {
            std::fprintf(stderr, "aam-play: %s\n", pd.text);
            status = 1;
            break;
        }
    }
    if (r < 0) {
        std::fprintf(stderr, "aam-play: %s\n", pd.text);
        status = 1;
    }
    if (player.finish(pd) < 0 && status == 0) {
        std::fprintf(stderr, "aam-play: %s\n", pd.text);
        status = 1;
    }
    if (o.output) {
        if (status != 0) {
            writer.abandon();
        } else if (!writer.finish()) {
            std::fprintf(stderr, "aam-play: %s\n", writer.error());
            status = 1;
        }
    }
    if (timing.isOpen()) {
        if (status != 0)
            timing.abandon();
        else if (!timing.commit()) {
            std::fprintf(stderr, "aam-play: %s\n", timing.error());
            status = 1;
        }
    }
    if (status == 0 && !o.quiet)
        std::fprintf(stderr, "aam-play: %llu frames %dx%d %s%s%s\n", (unsigned long long)player.framesShown(), width,
                     height, aamrt::formatName(format), o.output ? " to " : "", o.output ? o.output : "");
    if (stream && !o.quiet) {
        const aamrt::StreamDecoder& d = stream->decoder();
        std::fprintf(stderr,
                     "aam-play: avatar stream: %llu frames received, %llu lost, %llu packets refused, %llu frames "
                     "dropped (queue full)\n",
                     (unsigned long long)stream->framesReceived(), (unsigned long long)d.framesLost(),
                     (unsigned long long)d.refused(), (unsigned long long)stream->framesDropped());
        // Said only when there are some, so that the line above stays as scripts read it.
        if (d.framesHeld() > 0 || d.restarts() > 0)
            std::fprintf(stderr,
                         "aam-play: avatar stream: %llu frames held by the sender (its face lost or doubted), %llu "
                         "restarts of the sender\n",
                         (unsigned long long)d.framesHeld(), (unsigned long long)d.restarts());
        if (stream->sendersRefused() > 0)
            std::fprintf(stderr, "aam-play: avatar stream: %llu packets from senders not allowed ignored (--stream-allow %s)\n",
                         (unsigned long long)stream->sendersRefused(), play.streamAllow.text());
    }
    return status;
}

}  // namespace aam::player
