#include "play_modes.h"

#include "avatar_stream_io.h"
#include "params_line.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sys/stat.h>

namespace aam::player {

namespace {

using Buffer = aamrt::host::AlignedBuffer;
using aamrt::host::allocateAligned;

bool isFolderTarget(const char* path)
{
    const std::size_t n = std::strlen(path);
    struct stat st {};
    return (n > 0 && path[n - 1] == '/') || (stat(path, &st) == 0 && S_ISDIR(st.st_mode));
}

// Which kind of output `o.output` names: a folder (existing, or ending in /), one image (an
// image extension), else a stream. Fills `message` when the options contradict it.
bool chooseSink(const PlayArgs& o, Sink& sink, ImageType& image, char* message, std::size_t size)
{
    image = o.image;
    if (isFolderTarget(o.output)) {
        sink = Sink::Folder;
        if (o.raw)
            std::snprintf(message, size, "--raw writes a stream; %s is a folder", o.output);
        return !o.raw;
    }
    if (imageTypeOfPath(o.output, &image)) {
        sink = Sink::Image;
        if (o.raw)
            std::snprintf(message, size, "%s: --raw writes a stream, not an image", o.output);
        else if (o.image_given && image != o.image)
            std::snprintf(message, size, "%s: the extension and --image name different image types", o.output);
        return !o.raw && !(o.image_given && image != o.image);
    }
    sink = o.raw ? Sink::Raw : Sink::Y4m;
    return true;
}

// Opens the file output for `o.output` (if any) for frames of the given size and format.

}  // namespace

bool openWriter(const PlayArgs& o, int width, int height, aamrt::PixelFormat format, int fps,
                FrameWriter& writer)
{
    Sink sink;
    ImageType image;
    char message[4400];
    if (!chooseSink(o, sink, image, message, sizeof message)) {
        std::fprintf(stderr, "aam-play: %s\n", message);
        return false;
    }
    const bool monochrome = format == aamrt::PixelFormat::Gray8;
    const bool images = sink == Sink::Folder || sink == Sink::Image;
    if (images && image == ImageType::Ppm && monochrome)
        std::fprintf(stderr, "aam-play: note: gray8 frames written as PPM (grey in RGB)\n");
    if (!writer.open(sink, o.output, image, width, height, format, fps, monochrome)) {
        std::fprintf(stderr, "aam-play: %s\n", writer.error());
        return false;
    }
    return true;
}

// Where a face from an avatar stream goes on a width x height frame (docs/player.md): by
// default a display smaller than the sender's frame shows the face filling it, since the
// sender's whole frame scaled down would leave the face a few dozen pixels.
aamrt::Pose streamPose(const aamrt::Pose& sent, const aamrt::StreamSettings& stream, const Runtime& rt,
                       const PlayerOptions& play, int width, int height)
{

    const bool smallDisplay = width < stream.frame_width || height < stream.frame_height;
    if (play.streamPose == StreamPose::Fill || (play.streamPose == StreamPose::Auto && smallDisplay))
        return aamrt::defaultPose(rt.model, width, height, float(play.margin));
    return aamrt::host::mapPoseToDisplay(sent, stream.frame_width, stream.frame_height, width, height);
}

// Batch mode: one frame per line of the parameter file.
int runBatch(const PlayArgs& o, int fps, Runtime& rt)
{
    const int stride = o.width * aamrt::bytesPerPixel(o.format);
    Buffer pixels = allocateAligned(std::size_t(stride) * o.height);
    std::unique_ptr<float[]> c(new float[std::size_t(rt.model.modeCount())]);
    const aamrt::Frame frame{pixels.get(), o.width, o.height, stride, o.format};
    const aamrt::Pose pose = aamrt::defaultPose(rt.model, o.width, o.height);

    std::FILE* params = std::strcmp(o.params, "-") == 0 ? stdin : std::fopen(o.params, "r");
    if (!params) {
        std::fprintf(stderr, "aam-play: %s: cannot open: %s\n", o.params, std::strerror(errno));
        return 1;
    }
    FrameWriter writer;
    if (!openWriter(o, o.width, o.height, o.format, fps, writer)) {
        if (params != stdin)
            std::fclose(params);
        return 1;
    }

    static char line[1 << 16];
    char message[1024];  // room for the model's expression names
    long line_number = 0, frames = 0;
    int status = 0;
    bool warned_non_finite = false;
    while (std::fgets(line, sizeof line, params)) {
        ++line_number;
        if (const char* problem = lineProblem(line, sizeof line, params)) {
            std::fprintf(stderr, "aam-play: %s:%ld: %s\n", o.params, line_number, problem);
            status = 1;
            break;
        }
        int count = 0;
        bool non_finite = false;
        float head_degrees[3];
        const LineKind kind =
            parseLine(line, rt.model, c.get(), count, non_finite, message, sizeof message, head_degrees);
        if (non_finite && !warned_non_finite) {
            std::fprintf(stderr, "aam-play: %s:%ld: warning: a NaN or infinite value (or one beyond float range); "
                         "such a frame is the mean face (said once)\n", o.params, line_number);
            warned_non_finite = true;
        }
        if (kind == LineKind::Skip)
            continue;
        if (kind == LineKind::Error) {
            std::fprintf(stderr, "aam-play: %s:%ld: %s\n", o.params, line_number, message);
            status = 1;
            break;
        }
        // A model with a 3D shape is drawn at the line's head pose, straight at the camera without one.
        const aamrt::HeadPose head = headPoseOf(head_degrees);
        if (aamrt::Status st = rt.renderer.render(c.get(), count, pose, frame, o.background, nullptr,
                                                  rt.model.hasHead3d() ? &head : nullptr);
            st != aamrt::Status::Ok) {
            std::fprintf(stderr, "aam-play: %s:%ld: render failed: %s\n", o.params, line_number, aamrt::statusText(st));
            status = 1;
            break;
        }
        if (!writer.write(frame)) {
            std::fprintf(stderr, "aam-play: %s\n", writer.error());
            status = 1;
            break;
        }
        ++frames;
    }
    if (status == 0 && std::ferror(params)) {
        std::fprintf(stderr, "aam-play: %s: read error\n", o.params);
        status = 1;
    }
    if (params != stdin)
        std::fclose(params);
    if (status == 0 && frames == 0) {
        std::fprintf(stderr, "aam-play: %s: no parameter lines\n", o.params);
        status = 1;
    }
    if (status != 0) {
        writer.abandon();  // a stream file stays as it was; finished images in a folder are kept
        return status;
    }
    if (!writer.finish()) {
        std::fprintf(stderr, "aam-play: %s\n", writer.error());
        return 1;
    }
    if (!o.quiet)
        std::fprintf(stderr, "aam-play: %ld frame%s %dx%d %s to %s\n", frames, frames == 1 ? "" : "s", o.width, o.height,
                     aamrt::formatName(o.format), o.output);
    return 0;
}


namespace {

constexpr float kRadians = 3.14159265358979f / 180.0f;  // a degree

}  // namespace

aamrt::HeadPose headPoseOf(const float* degrees)
{
    aamrt::HeadPose head;
    head.yaw = degrees[0] * kRadians;
    head.pitch = degrees[1] * kRadians;
    head.roll = degrees[2] * kRadians;
    return head;
}

bool streamSendsExpression(const PlayerOptions& play, const aamrt::StreamSettings& stream)
{
    return play.streamC == StreamC::Expression || (play.streamC == StreamC::Auto && stream.expression_apart);
}

const char* expressionRefusal(const PlayerOptions& play, const aamrt::StreamSettings& stream, const Runtime& rt)
{
    if (!streamSendsExpression(play, stream) || rt.model.hasCByAngles())
        return nullptr;
    // Drawn as sent, the face would look straight on whatever way the sender turned.
    return "the stream sends the expression apart from the head's pose (aam-track --frontal-c), and this model has "
           "no C_BY_ANGLES section to put the turn back (export it again without --no-expression-apart; "
           "--stream-c seen draws c as sent)";
}

const float* streamParams(const PlayerOptions& play, const aamrt::StreamSettings& stream, const Runtime& rt,
                          const float* sent_c, const aamrt::HeadAngles* sent, float (&seen_c)[aamrt::stream::kMaxModes])
{
    // Without C_BY_ANGLES cAtHead says so, and the sent c is drawn (callers refuse such a stream first).
    if (!streamSendsExpression(play, stream) || !sent || rt.model.modeCount() > aamrt::stream::kMaxModes)
        return sent_c;
    const aamrt::HeadPose at{sent->yaw * kRadians, sent->pitch * kRadians, sent->roll * kRadians};
    return aamrt::cAtHead(rt.model, sent_c, rt.model.modeCount(), at, seen_c) == aamrt::Status::Ok ? seen_c : sent_c;
}

bool streamHeadPose(const PlayerOptions& play, const Runtime& rt, const aamrt::HeadAngles* sent,
                    const aamrt::Pose& sent_pose, aamrt::HeadPose& head, aamrt::HeadPose& seen,
                    const aamrt::HeadPose* asked)
{
    if (!play.streamHead || !sent || !rt.model.hasHead3d())
        return false;
    seen.yaw = sent->yaw * kRadians;
    seen.pitch = sent->pitch * kRadians;
    // c's shape stands in the reference frame: the tilt on screen the sent angles hold, less the
    // 2D pose's rotation, which places it. The roll is kept, the yaw and pitch are the asked ones.
    seen.roll = sent->roll * kRadians - sent_pose.rotation;
    head.yaw = asked ? asked->yaw : play.streamHeadYaw * kRadians;
    head.pitch = asked ? asked->pitch : play.streamHeadPitch * kRadians;
    head.roll = seen.roll;
    return std::fabs(seen.roll) <= aamrt::kMaxHeadAngle;
}

// Batch mode on an avatar stream file: the file is read and checked whole, then every frame is
// decoded again and rendered at the stream's frame rate.
int runStreamFile(const PlayArgs& o, const PlayerOptions& play, Runtime& rt)
{
    if (play.streamHeadLive) {
        std::fprintf(stderr, "aam-play: --stream-head live takes the head from live inputs (--input osc, stdin); "
                             "a stream file is played with --stream-head YAW,PITCH\n");
        return 2;
    }
    aamrt::host::StreamFileReader reader;
    if (!reader.open(o.stream_file, rt.model)) {
        std::fprintf(stderr, "aam-play: %s\n", reader.error());
        return 1;
    }
    if (reader.warning()[0])
        std::fprintf(stderr, "aam-play: %s\n", reader.warning());
    if (const char* why = expressionRefusal(play, reader.settings(), rt)) {
        std::fprintf(stderr, "aam-play: %s: %s\n", o.stream_file, why);
        return 1;
    }
    const int stride = o.width * aamrt::bytesPerPixel(o.format);
    Buffer pixels = allocateAligned(std::size_t(stride) * o.height);
    const aamrt::Frame frame{pixels.get(), o.width, o.height, stride, o.format};
    const int fps = std::max(1, int(std::lround(reader.settings().frame_rate)));
    FrameWriter writer;
    if (!openWriter(o, o.width, o.height, o.format, fps, writer))
        return 1;
    aamrt::StreamFrame sent;
    bool seen_face = false;
    for (int i = 0; reader.next(&sent); ++i) {
        // Frames held before the sender first saw the face carry no place: the mean face
        // where a live player shows it before the first frame.
        seen_face = seen_face || !sent.held;
        const aamrt::Pose pose = seen_face ? streamPose(sent.pose, reader.settings(), rt, play, o.width, o.height)
                                           : aamrt::defaultPose(rt.model, o.width, o.height, float(play.margin));
        const aamrt::Light* light = play.streamLight ? &sent.light : nullptr;
        aamrt::HeadPose head, seen;
        const aamrt::HeadAngles* angles = sent.has_head_angles ? &sent.head : nullptr;
        float seen_c[aamrt::stream::kMaxModes];
        const float* c = streamParams(play, reader.settings(), rt, sent.c, angles, seen_c);
        const aamrt::Status st =
            streamHeadPose(play, rt, angles, sent.pose, head, seen)
                ? rt.renderer.render(c, rt.model.modeCount(), pose, frame, o.background, light, head, seen)
                : rt.renderer.render(c, rt.model.modeCount(), pose, frame, o.background, light);
        if (st != aamrt::Status::Ok) {
            std::fprintf(stderr, "aam-play: %s: frame %d: render failed: %s\n", o.stream_file, i + 1,
                         aamrt::statusText(st));
            writer.abandon();
            return 1;
        }
        if (!writer.write(frame)) {
            std::fprintf(stderr, "aam-play: %s\n", writer.error());
            writer.abandon();
            return 1;
        }
    }
    if (!writer.finish()) {
        std::fprintf(stderr, "aam-play: %s\n", writer.error());
        return 1;
    }
    if (!o.quiet)
        std::fprintf(stderr, "aam-play: %d frame%s %dx%d %s to %s (avatar stream, %d fps)\n", reader.frameCount(),
                     reader.frameCount() == 1 ? "" : "s", o.width, o.height, aamrt::formatName(o.format), o.output, fps);
    return 0;
}

}  // namespace aam::player
