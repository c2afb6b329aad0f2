// aam-play: the device program. Two ways to run:
//   batch:  --model M.aamq --params-file F -o OUT   one frame per line of F, as fast as it goes,
//           into a Y4M stream, raw framebuffer frames, or a folder of images;
//   live:   --model M.aamq with --script or --input stdin,osc, and/or --display fbdev:/dev/fbN|drm:...:
//           the player library (tools/player/) paces frames, takes c from the keyframe script
//           or live input, shows them on the display and, with -o, also writes them out.
// Links only the runtime, the player library and stb_image_write, so it cross-builds for the
// board. The frame loops allocate nothing: fixed line buffer, buffers sized before the first frame.
#include "aam_play_output.h"
#include "aamq_file.h"
#include "avatar_stream_io.h"
#include "aamrt/format.h"
#include "aamrt/model.h"
#include "aamrt/renderer.h"
#include "player.h"
#include "test_pattern.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>
#include <sys/stat.h>

namespace {

const char* const kUsage =
    "usage: aam-play --model M.aamq --params-file F -o OUT [options]      (batch)\n"
    "       aam-play --model M.aamq --stream-file F.aams -o OUT [options]    (batch, an avatar stream file)\n"
    "       aam-play --model M.aamq [--script S] [--input stdin,osc,stream:PORT] [--display fbdev:/dev/fb0|drm:/dev/dri/card0]\n"
    "                [-o OUT] [--fps N] [--timeout S | --frames N] [player options]   (live)\n"
    "Batch: renders one frame per line of F (appearance parameters c separated by spaces or\n"
    "commas; a line holding a name renders that expression of the model; empty lines and #\n"
    "comments are skipped; F may be - for stdin). --stream-file renders every frame of an avatar\n"
    "stream file (docs/avatar-stream.md; - for stdin) at the stream's frame rate.\n"
    "Live: the keyframe script or live input drives c at --fps; frames go to the display and,\n"
    "with -o, to OUT as in batch mode (the display's size and format when there is one).\n"
    "A script played only into -o (no display, no live input) plays once to its last keyframe and\n"
    "ends, unpaced (--loop repeats it, --frames/--timeout set the length); on a display it loops if\n"
    "it says 'loop'. Script values may be in standard deviations: '1.5sd', or a 'units sd' line.\n"
    "Every long option takes its value as the next argument or after '=' (--size=64x48).\n"
    "  -o OUT               x.y4m or - (stdout): a Y4M stream (pipe into mpv - or ffmpeg -i -)\n"
    "                       x.png, x.ppm or x.pgm: one image (an error if there is more than one frame)\n"
    "                       with --raw: raw frames in --format, back to back, as a framebuffer takes them\n"
    "                       an existing folder or a path ending in /: one image a frame, 000001.png, ...\n"
    "  --size WxH           frame size (default 240x240)\n"
    "  --format F           gray8|rgb888|rgb565|rgb565be|xrgb8888 (default rgb888)\n"
    "  --raw                raw frames instead of Y4M\n"
    "  --image png|ppm|pgm  image type in folder output (default png)\n"
    "  --clamp-sd X         clamp c to +-X standard deviations, 0 < X <= 6 (default 3)\n"
    "  --timing-out F       live: one line a frame written: its index, the avatar stream frames taken\n"
    "                       so far and CLOCK_MONOTONIC ns once written (latency: docs/avatar-stream.md)\n"
    "  -q, --quiet          no summary on stderr\n"
    "Player options (also read from --config FILE as key = value lines; the command line wins):\n";

struct Options {
    const char *model = nullptr, *params = nullptr, *stream_file = nullptr, *output = nullptr;
    const char* timing_out = nullptr;  // live: when each frame was written, for latency figures
    int width = 240, height = 240;
    bool size_given = false, format_given = false, image_given = false;
    aamrt::PixelFormat format = aamrt::PixelFormat::Rgb888;
    bool raw = false, quiet = false;
    aamplay::ImageType image = aamplay::ImageType::Png;
    aamrt::Color background{};
    float clamp_sd = 3.0f;
};

int usageError(const char* what, const char* value)
{
    std::fprintf(stderr, "aam-play: %s%s%s\n(aam-play --help lists the options)\n", what, value ? ": " : "",
                 value ? value : "");
    return 2;
}

bool liveMode(const aam::player::PlayerOptions& play)
{
    return !play.script.empty() || play.stdinInput || play.oscInput || play.streamInput ||
           play.display != aam::player::DisplayKind::None || play.testPattern;
}

// One aam-play option's value: "--size 64x48" or, CLI11 style (and as --config hands them on),
// "--size=64x48".
int parseSize(const char* v, Options& o)
{
    // Wider than int so that 4294967297x1 is refused instead of wrapping to 1x1.
    long long w = 0, h = 0;
    int used = 0;
    if (std::sscanf(v, "%lldx%lld%n", &w, &h, &used) != 2 || v[used] || w < 1 || h < 1 || w > 8192 || h > 8192)
        return usageError("--size must be WxH with sides 1..8192, got", v);
    o.width = int(w), o.height = int(h);
    o.size_given = true;
    return 0;
}

int parseImageType(const char* v, Options& o)
{
    if (!std::strcmp(v, "png"))
        o.image = aamplay::ImageType::Png;
    else if (!std::strcmp(v, "ppm"))
        o.image = aamplay::ImageType::Ppm;
    else if (!std::strcmp(v, "pgm"))
        o.image = aamplay::ImageType::Pgm;
    else
        return usageError("--image must be png, ppm or pgm, got", v);
    o.image_given = true;
    return 0;
}

int parseClampSd(const char* v, Options& o)
{
    char* end = nullptr;
    o.clamp_sd = std::strtof(v, &end);
    if (end == v || *end || !(o.clamp_sd > 0 && o.clamp_sd <= 6))
        return usageError("--clamp-sd must be in (0, 6], got", v);
    return 0;
}

// Applies an option that takes a value; 0 or the exit code.
int applyValue(const std::string& key, const char* v, Options& o)
{
    if (key == "--model")
        o.model = v;
    else if (key == "--params-file")
        o.params = v;
    else if (key == "--stream-file")
        o.stream_file = v;
    else if (key == "-o" || key == "--output")
        o.output = v;
    else if (key == "--timing-out")
        o.timing_out = v;
    else if (key == "--size")
        return parseSize(v, o);
    else if (key == "--format") {
        if (!aamrt::parseFormat(v, &o.format))
            return usageError("unknown --format", v);
        o.format_given = true;
    } else if (key == "--image")
        return parseImageType(v, o);
    else
        return parseClampSd(v, o);
    return 0;
}

bool takesValue(const std::string& key)
{
    for (const char* k : {"--model", "--params-file", "--stream-file", "-o", "--output", "--timing-out", "--size",
                          "--format", "--image", "--clamp-sd"})
        if (key == k)
            return true;
    return false;
}

// A flag given as "--raw=true" (CLI11 accepts that too); sets `on`, false if the value is not boolean.
bool flagValue(const char* v, bool& on)
{
    for (const char* t : {"true", "yes", "on", "1"})
        if (!std::strcmp(v, t))
            return on = true;
    for (const char* f : {"false", "no", "off", "0"})
        if (!std::strcmp(v, f))
            return !(on = false);
    return false;
}

// Checks that the options fit together for the mode they ask for; 0 or the exit code.
int checkMode(const Options& o, const aam::player::PlayerOptions& play)
{
    if (liveMode(play)) {
        if (!o.model && !play.testPattern)
            return usageError("--model is required", nullptr);
        if (o.params || o.stream_file)
            return usageError(o.params ? "--params-file is for batch mode; a live run takes --script or --input"
                                       : "--stream-file is for batch mode; a live stream is --input stream:PORT",
                              nullptr);
        // The panel check of a board whose config takes the call (firmware-config/aam-play.conf):
        // the bars need no stream, and the stream's decoder needs the model the pattern does without.
        if (play.streamInput && play.testPattern)
            std::fprintf(stderr, "aam-play: note: --test-pattern: the avatar stream input (port %d) is not opened\n",
                         play.streamPort);
        if (!o.output && play.display == aam::player::DisplayKind::None)
            return usageError("a live run without --display needs -o OUT", nullptr);
        return 0;
    }
    if (o.params && o.stream_file)
        return usageError("--params-file and --stream-file: one input at a time", nullptr);
    if (!o.model || !(o.params || o.stream_file) || !o.output)
        return usageError("--model, --params-file (or --stream-file) and -o are required (or a live input: --script, "
                          "--input)",
                          nullptr);
    return 0;
}

// aam-play's own options (the player library has taken its own out). Every long option takes
// its value as the next argument or after '='. Returns 0 on success, -1 after --help, else the
// exit code.
int parseArgs(int argc, char** argv, Options& o, const aam::player::PlayerOptions& play)
{
    for (int i = 1; i < argc; ++i) {
        std::string key = argv[i];
        const char* inline_value = nullptr;
        if (const std::size_t eq = key.find('='); key.rfind("--", 0) == 0 && eq != std::string::npos) {
            inline_value = argv[i] + eq + 1;
            key.resize(eq);
        }
        if (takesValue(key)) {
            const char* v = inline_value ? inline_value : (i + 1 < argc ? argv[++i] : nullptr);
            if (!v)
                return usageError("missing value for", argv[i]);
            if (int rc = applyValue(key, v, o); rc != 0)
                return rc;
            continue;
        }
        bool on = true;
        if (inline_value && !flagValue(inline_value, on))
            return usageError("a flag takes true or false, got", argv[i]);
        if (key == "-h" || key == "--help") {
            std::fputs(kUsage, stdout);
            std::fputs(aam::player::playerOptionsHelp(), stdout);
            return -1;
        } else if (key == "--raw") {
            o.raw = on;
        } else if (key == "-q" || key == "--quiet") {
            o.quiet = on;
        } else {
            return usageError("unknown argument", argv[i]);
        }
    }
    o.background = {play.background.r, play.background.g, play.background.b};
    return checkMode(o, play);
}

using Buffer = aam::stream::AlignedBuffer;
using aam::stream::allocateAligned;

enum class LineKind { Skip, Params, Error };

bool isSpace(char ch) { return ch == ' ' || ch == '\t' || ch == '\r' || ch == '\n'; }

// Skips spaces and commas; false for a second comma before the next value (an empty value,
// which would move every later value to an earlier parameter).
bool skipSeparators(char*& p, bool first)
{
    int commas = 0;
    while (isSpace(*p) || *p == ',')
        commas += *p++ == ',';
    return commas <= (first ? 0 : 1);  // one trailing comma is harmless
}

// "c1 c2, c3" into c. `non_finite` is set when a value is NaN or infinite (1e40 overflows).
LineKind parseNumbers(char* p, int modes, float* c, int& count, bool& non_finite, char* message,
                      std::size_t message_size)
{
    count = 0;
    for (bool first = true;; first = false) {
        char* start = p;
        if (!skipSeparators(p, first)) {
            std::snprintf(message, message_size, "empty value in '%.20s' (write 0 for a parameter left at the mean)",
                          start);
            return LineKind::Error;
        }
        if (!*p)
            return LineKind::Params;
        char* end = nullptr;
        const float v = std::strtof(p, &end);
        if (end == p || (*end && !isSpace(*end) && *end != ',')) {
            std::snprintf(message, message_size, "'%.20s' is not a number", p);
            return LineKind::Error;
        }
        if (count == modes) {
            std::snprintf(message, message_size, "more than the model's %d appearance parameters", modes);
            return LineKind::Error;
        }
        non_finite |= !std::isfinite(v);
        c[count++] = v;
        p = end;
    }
}

// What to say when a name is not among the model's expressions. The usual cause: an expression
// added to the .aam (`aam expression add`) after this .aamq was exported from it.
std::string expressionHintFor(const aamrt::Model& model)
{
    std::string names;
    for (int e = 0; e < model.expressionCount(); ++e)
        names += std::string(e ? ", " : "") + model.expressionName(e);
    return (names.empty() ? std::string("the .aamq holds no expressions") : "the .aamq holds expressions " + names) +
           "; after `aam expression add`, export the model again";
}

// Parses "c1 c2, c3" into c (count values) or an expression name. Fills `message` on error.
LineKind parseLine(char* line, const aamrt::Model& model, float* c, int& count, bool& non_finite, char* message,
                   std::size_t message_size)
{
    char* p = line;
    while (*p == ' ' || *p == '\t')
        ++p;
    if (*p == 0 || *p == '\n' || *p == '\r' || *p == '#')
        return LineKind::Skip;
    const bool numeric = (*p >= '0' && *p <= '9') || *p == '-' || *p == '+' || *p == '.' || *p == ',' ||
                         !std::strncmp(p, "nan", 3) || !std::strncmp(p, "inf", 3);
    if (numeric)
        return parseNumbers(p, model.modeCount(), c, count, non_finite, message, message_size);
    char* end = p + std::strcspn(p, " \t\r\n,");
    *end = 0;
    const int e = model.findExpression(p);
    if (e < 0) {
        std::snprintf(message, message_size, "'%.40s' is neither a number nor an expression of the model (%s)", p,
                      expressionHintFor(model).c_str());
        return LineKind::Error;
    }
    model.expressionParams(e, c);
    count = model.modeCount();
    return LineKind::Params;
}

bool isFolderTarget(const char* path)
{
    const std::size_t n = std::strlen(path);
    struct stat st {};
    return (n > 0 && path[n - 1] == '/') || (stat(path, &st) == 0 && S_ISDIR(st.st_mode));
}

// The loaded model and its renderer, set up once before the first frame.
struct Runtime {
    Buffer model_data, arena;
    aamrt::Model model;
    aamrt::Renderer renderer;
};

bool loadRuntime(const Options& o, Runtime& rt)
{
    std::size_t model_size = 0;
    if (!aam::stream::readAamqFile("aam-play", o.model, rt.model_data, model_size))
        return false;
    aamrt::Diagnostic diagnostic;
    if (aamrt::Status st = rt.model.load(rt.model_data.get(), model_size, &diagnostic); st != aamrt::Status::Ok) {
        std::fprintf(stderr, "aam-play: %s: %s (%s)\n", o.model, diagnostic.message, aamrt::statusText(st));
        return false;
    }
    const std::size_t arena_bytes = aamrt::arenaBytes(rt.model);
    rt.arena = allocateAligned(arena_bytes);
    if (!rt.arena || rt.renderer.init(rt.model, rt.arena.get(), arena_bytes) != aamrt::Status::Ok ||
        rt.renderer.setClampSd(o.clamp_sd) != aamrt::Status::Ok) {
        std::fprintf(stderr, "aam-play: cannot set up the renderer (%zu bytes of working memory)\n", arena_bytes);
        return false;
    }
    return true;
}

// Which kind of output `o.output` names: a folder (existing, or ending in /), one image (an
// image extension), else a stream. Fills `message` when the options contradict it.
bool chooseSink(const Options& o, aamplay::Sink& sink, aamplay::ImageType& image, char* message, std::size_t size)
{
    image = o.image;
    if (isFolderTarget(o.output)) {
        sink = aamplay::Sink::Folder;
        if (o.raw)
            std::snprintf(message, size, "--raw writes a stream; %s is a folder", o.output);
        return !o.raw;
    }
    if (aamplay::imageTypeOfPath(o.output, &image)) {
        sink = aamplay::Sink::Image;
        if (o.raw)
            std::snprintf(message, size, "%s: --raw writes a stream, not an image", o.output);
        else if (o.image_given && image != o.image)
            std::snprintf(message, size, "%s: the extension and --image name different image types", o.output);
        return !o.raw && !(o.image_given && image != o.image);
    }
    sink = o.raw ? aamplay::Sink::Raw : aamplay::Sink::Y4m;
    return true;
}

// Opens the file output for `o.output` (if any) for frames of the given size and format.
bool openWriter(const Options& o, int width, int height, aamrt::PixelFormat format, int fps,
                aamplay::FrameWriter& writer)
{
    aamplay::Sink sink;
    aamplay::ImageType image;
    char message[4400];
    if (!chooseSink(o, sink, image, message, sizeof message)) {
        std::fprintf(stderr, "aam-play: %s\n", message);
        return false;
    }
    const bool monochrome = format == aamrt::PixelFormat::Gray8;
    const bool images = sink == aamplay::Sink::Folder || sink == aamplay::Sink::Image;
    if (images && image == aamplay::ImageType::Ppm && monochrome)
        std::fprintf(stderr, "aam-play: note: gray8 frames written as PPM (grey in RGB)\n");
    if (!writer.open(sink, o.output, image, width, height, format, fps, monochrome)) {
        std::fprintf(stderr, "aam-play: %s\n", writer.error());
        return false;
    }
    return true;
}

// What is wrong with a line fgets read, or null: too long for the buffer, or holding a NUL
// byte (which ends fgets' string early, so it looks like a line without its newline).
const char* lineProblem(const char* line, std::size_t buffer_size, std::FILE* stream)
{
    if (std::strchr(line, '\n') || std::feof(stream))
        return nullptr;
    static char text[64];
    if (std::strlen(line) < buffer_size - 1)
        return "a NUL byte in the line (not a text file?)";
    std::snprintf(text, sizeof text, "line longer than %zu bytes", buffer_size - 1);
    return text;
}

// Batch mode: one frame per line of the parameter file.
int runBatch(const Options& o, int fps, Runtime& rt)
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
    aamplay::FrameWriter writer;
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
        const LineKind kind = parseLine(line, rt.model, c.get(), count, non_finite, message, sizeof message);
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
        if (aamrt::Status st = rt.renderer.render(c.get(), count, pose, frame, o.background); st != aamrt::Status::Ok) {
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

// Where a face from an avatar stream goes on a width x height frame (docs/player.md): by
// default a display smaller than the sender's frame shows the face filling it, since the
// sender's whole frame scaled down would leave the face a few dozen pixels.
aamrt::Pose streamPose(const aamrt::Pose& sent, const aamrt::StreamSettings& stream, const Runtime& rt,
                       const aam::player::PlayerOptions& play, int width, int height)
{
    using aam::player::StreamPose;
    const bool smallDisplay = width < stream.frame_width || height < stream.frame_height;
    if (play.streamPose == StreamPose::Fill || (play.streamPose == StreamPose::Auto && smallDisplay))
        return aamrt::defaultPose(rt.model, width, height, float(play.margin));
    return aam::stream::mapPoseToDisplay(sent, stream.frame_width, stream.frame_height, width, height);
}

// Batch mode on an avatar stream file: the file is read and checked whole, then every frame is
// decoded again and rendered at the stream's frame rate.
int runStreamFile(const Options& o, const aam::player::PlayerOptions& play, Runtime& rt)
{
    aam::stream::StreamFileReader reader;
    if (!reader.open(o.stream_file, rt.model)) {
        std::fprintf(stderr, "aam-play: %s\n", reader.error());
        return 1;
    }
    if (reader.warning()[0])
        std::fprintf(stderr, "aam-play: %s\n", reader.warning());
    const int stride = o.width * aamrt::bytesPerPixel(o.format);
    Buffer pixels = allocateAligned(std::size_t(stride) * o.height);
    const aamrt::Frame frame{pixels.get(), o.width, o.height, stride, o.format};
    const int fps = std::max(1, int(std::lround(reader.settings().frame_rate)));
    aamplay::FrameWriter writer;
    if (!openWriter(o, o.width, o.height, o.format, fps, writer))
        return 1;
    const float* c = nullptr;
    aamrt::Pose sent;
    aamrt::Light light;
    bool held = false, seen_face = false;
    for (int i = 0; reader.next(&c, &sent, &light, &held); ++i) {
        // Frames held before the sender first saw the face carry no place: the mean face
        // where a live player shows it before the first frame.
        seen_face = seen_face || !held;
        const aamrt::Pose pose = seen_face ? streamPose(sent, reader.settings(), rt, play, o.width, o.height)
                                           : aamrt::defaultPose(rt.model, o.width, o.height, float(play.margin));
        if (aamrt::Status st = rt.renderer.render(c, rt.model.modeCount(), pose, frame, o.background,
                                                  play.streamLight ? &light : nullptr);
            st != aamrt::Status::Ok) {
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

// What the player library needs of the model: the dimension of c, its clamp limits and the
// named expressions the trainer stored.
class ModelParameters final : public aam::player::ParameterSpace {
public:
    ModelParameters(const aamrt::Model& model, float clamp_sd)
        : model_(model), clamp_sd_(clamp_sd), hint_(expressionHintFor(model))
    {
    }
    int dimension() const override { return model_.modeCount(); }
    float limit(int i) const override { return clamp_sd_ * model_.modeSd(i); }
    float sd(int i) const override { return model_.modeSd(i); }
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

// Live mode: the player library drives c, paces frames and shows them on the display.
int runLive(const Options& o, aam::player::PlayerOptions play, Runtime* rt)
{
    aam::player::Diagnostic pd;
    std::unique_ptr<aam::player::ParameterSpace> space;
    if (rt)
        space = std::make_unique<ModelParameters>(rt->model, o.clamp_sd);
    else
        space = std::make_unique<aam::player::ExpressionTable>(std::vector<float>(8, 3.0f));
    // Writing only files needs no pacing unless asked: frame times come from the frame index.
    if (!play.paceGiven)
        play.pace = play.display != aam::player::DisplayKind::None || play.stdinInput || play.oscInput ||
                    play.streamInput;
    aam::player::Player player;
    if (player.open(play, *space, pd) < 0) {
        std::fprintf(stderr, "aam-play: %s\n", pd.text);
        return 1;
    }
    int width = o.width, height = o.height;
    aamrt::PixelFormat format = o.format;
    if (aam::player::Display* display = player.display()) {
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
    aamplay::FrameWriter writer;
    if (o.output && !openWriter(o, width, height, format, int(std::lround(play.fps)), writer))
        return 1;
    const aamrt::Pose pose = rt ? aamrt::defaultPose(rt->model, width, height, float(play.margin)) : aamrt::Pose{};
    // The avatar stream: its frames, once one has arrived, take precedence over every other
    // input; the last one is held while none comes.
    std::unique_ptr<aam::stream::AvatarStreamSource> stream;
    const std::string stream_allow_text = std::string("--stream-allow ") + play.streamAllow.text() +
                                          ": add its address or network to hear it";
    if (play.streamInput && rt) {
        stream = std::make_unique<aam::stream::AvatarStreamSource>();
        char error[256];
        if (stream->open(rt->model, play.streamBind.c_str(), play.streamPort, error, sizeof error) < 0) {
            std::fprintf(stderr, "aam-play: %s\n", error);
            return 1;
        }
        if (!play.streamAllow.allowsAny())
            stream->setSenderCheck(&aam::player::SenderAllow::check, &play.streamAllow, stream_allow_text.c_str());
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

    const float* c = nullptr;
    int r = 0, status = 0;
    while ((r = player.beginFrame(&c, pd)) == 1) {
        aamrt::Pose frame_pose = pose;
        const aamrt::Light* light = nullptr;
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
            if (taken || stream->hasFrame()) {
                c = stream->heldParams();
                frame_pose = streamPose(stream->heldPose(), stream->decoder().settings(), *rt, play, width, height);
                light = play.streamLight ? &stream->heldLight() : nullptr;
            }
        }
        if (rt) {
            if (aamrt::Status st = rt->renderer.render(c, space->dimension(), frame_pose, frame, o.background, light);
                st != aamrt::Status::Ok) {
                std::fprintf(stderr, "aam-play: frame %lld: render failed: %s\n", (long long)player.frameIndex(),
                             aamrt::statusText(st));
                status = 1;
                break;
            }
        } else {
            aam::player::renderTestPattern(*space, c, frame);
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

}  // namespace

int main(int argc, char** argv)
{
    aam::player::PlayerOptions play;
    std::vector<std::string> rest;
    aam::player::Diagnostic pd;
    if (aam::player::parsePlayerOptions(argc, argv, play, rest, pd) < 0) {
        std::fprintf(stderr, "aam-play: %s\n", pd.text);
        return 2;
    }
    std::vector<char*> own{argv[0]};
    for (auto& arg : rest)
        own.push_back(arg.data());
    Options o;
    if (int rc = parseArgs(int(own.size()), own.data(), o, play); rc != 0)
        return rc < 0 ? 0 : rc;
    const int fps = std::max(1, int(std::lround(play.fps)));
    // The test pattern is for bringing up a panel before there is a model: a model named by
    // --config (which may not be installed yet) is not loaded.
    const bool use_model = o.model && !play.testPattern;
    Runtime rt;
    if (use_model && !loadRuntime(o, rt))
        return 1;
    if (liveMode(play))
        return runLive(o, play, use_model ? &rt : nullptr);
    if (o.stream_file)
        return runStreamFile(o, play, rt);
    return runBatch(o, fps, rt);
}
