// aam-play --model M.aamq --params-file F -o OUT [--size WxH] [--format F] [--raw] ...
// The device player, first part: renders one frame per line of appearance parameters with the
// fixed-point runtime into a Y4M stream, raw framebuffer frames, or a folder of images.
// Links only the runtime and stb_image_write, so it cross-builds for the board. The frame loop
// allocates nothing: fixed line buffer, buffers sized before the first frame.
#include "aam_play_output.h"
#include "aamrt/model.h"
#include "aamrt/renderer.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <sys/stat.h>

namespace {

const char* const kUsage =
    "usage: aam-play --model M.aamq --params-file F -o OUT [options]\n"
    "Renders one frame per line of F (appearance parameters c separated by spaces or commas;\n"
    "a line holding a name renders that expression of the model; empty lines and # comments\n"
    "are skipped; F may be - for stdin).\n"
    "  -o OUT               x.y4m or - (stdout): a Y4M stream (pipe into mpv - or ffmpeg -i -)\n"
    "                       with --raw: raw frames in --format, back to back, as a framebuffer takes them\n"
    "                       an existing folder or a path ending in /: one image a frame, 000001.png, ...\n"
    "  --size WxH           frame size (default 240x240)\n"
    "  --format F           gray8|rgb888|rgb565|rgb565be|xrgb8888 (default rgb888)\n"
    "  --raw                raw frames instead of Y4M\n"
    "  --image png|ppm|pgm  image type in folder output (default png)\n"
    "  --fps N              frame rate written in the Y4M header (default 25)\n"
    "  --background RRGGBB  background colour (default 000000)\n"
    "  --clamp-sd X         clamp c to +-X standard deviations, 0 < X <= 6 (default 3)\n"
    "  -q, --quiet          no summary on stderr\n";

struct Options {
    const char *model = nullptr, *params = nullptr, *output = nullptr;
    int width = 240, height = 240, fps = 25;
    aamrt::PixelFormat format = aamrt::PixelFormat::Rgb888;
    bool raw = false, quiet = false;
    aamplay::ImageType image = aamplay::ImageType::Png;
    aamrt::Color background{};
    float clamp_sd = 3.0f;
};

int usageError(const char* what, const char* value)
{
    std::fprintf(stderr, "aam-play: %s%s%s\n%s", what, value ? ": " : "", value ? value : "", kUsage);
    return 2;
}

bool parseInt(const char* s, int low, int high, int* out)
{
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(s, &end, 10);
    if (errno || end == s || *end || v < low || v > high)
        return false;
    *out = int(v);
    return true;
}

// Returns 0 on success, else the exit code.
int parseArgs(int argc, char** argv, Options& o)
{
    for (int i = 1; i < argc; ++i) {
        const char* a = argv[i];
        auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
        if (!std::strcmp(a, "-h") || !std::strcmp(a, "--help")) {
            std::fputs(kUsage, stdout);
            return -1;
        } else if (!std::strcmp(a, "--raw")) {
            o.raw = true;
        } else if (!std::strcmp(a, "-q") || !std::strcmp(a, "--quiet")) {
            o.quiet = true;
        } else if (!std::strcmp(a, "--model") || !std::strcmp(a, "--params-file") || !std::strcmp(a, "-o") ||
                   !std::strcmp(a, "--output") || !std::strcmp(a, "--size") || !std::strcmp(a, "--format") ||
                   !std::strcmp(a, "--image") || !std::strcmp(a, "--fps") || !std::strcmp(a, "--background") ||
                   !std::strcmp(a, "--clamp-sd")) {
            const char* v = value();
            if (!v)
                return usageError("missing value for", a);
            if (!std::strcmp(a, "--model")) {
                o.model = v;
            } else if (!std::strcmp(a, "--params-file")) {
                o.params = v;
            } else if (!std::strcmp(a, "-o") || !std::strcmp(a, "--output")) {
                o.output = v;
            } else if (!std::strcmp(a, "--size")) {
                int used = 0;
                if (std::sscanf(v, "%dx%d%n", &o.width, &o.height, &used) != 2 || v[used] || o.width < 1 ||
                    o.height < 1 || o.width > 8192 || o.height > 8192)
                    return usageError("--size must be WxH with sides 1..8192, got", v);
            } else if (!std::strcmp(a, "--format")) {
                if (!aamrt::parseFormat(v, &o.format))
                    return usageError("unknown --format", v);
            } else if (!std::strcmp(a, "--image")) {
                if (!std::strcmp(v, "png"))
                    o.image = aamplay::ImageType::Png;
                else if (!std::strcmp(v, "ppm"))
                    o.image = aamplay::ImageType::Ppm;
                else if (!std::strcmp(v, "pgm"))
                    o.image = aamplay::ImageType::Pgm;
                else
                    return usageError("--image must be png, ppm or pgm, got", v);
            } else if (!std::strcmp(a, "--fps")) {
                if (!parseInt(v, 1, 1000, &o.fps))
                    return usageError("--fps must be 1..1000, got", v);
            } else if (!std::strcmp(a, "--background")) {
                char* end = nullptr;
                const unsigned long rgb = std::strtoul(v, &end, 16);
                if (std::strlen(v) != 6 || *end)
                    return usageError("--background must be RRGGBB (hex), got", v);
                o.background = {std::uint8_t(rgb >> 16), std::uint8_t(rgb >> 8), std::uint8_t(rgb)};
            } else {
                char* end = nullptr;
                o.clamp_sd = std::strtof(v, &end);
                if (*end || !(o.clamp_sd > 0 && o.clamp_sd <= 6))
                    return usageError("--clamp-sd must be in (0, 6], got", v);
            }
        } else {
            return usageError("unknown argument", a);
        }
    }
    if (!o.model || !o.params || !o.output)
        return usageError("--model, --params-file and -o are required", nullptr);
    return 0;
}

struct Free {
    void operator()(void* p) const { std::free(p); }
};
using Buffer = std::unique_ptr<std::uint8_t, Free>;

Buffer allocateAligned(std::size_t bytes)
{
    return Buffer(static_cast<std::uint8_t*>(std::aligned_alloc(16, (bytes + 15) / 16 * 16 + 16)));
}

// Reads the whole model file into a 16-byte-aligned buffer.
bool readModel(const char* path, Buffer& data, std::size_t& size)
{
    std::FILE* f = std::fopen(path, "rb");
    struct stat st {};
    if (!f || fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        std::fprintf(stderr, "aam-play: %s: cannot read the model: %s\n", path, std::strerror(errno ? errno : EINVAL));
        if (f)
            std::fclose(f);
        return false;
    }
    size = std::size_t(st.st_size);
    data = allocateAligned(size);
    const bool ok = data && std::fread(data.get(), 1, size, f) == size;
    std::fclose(f);
    if (!ok)
        std::fprintf(stderr, "aam-play: %s: read error\n", path);
    return ok;
}

enum class LineKind { Skip, Params, Error };

// Parses "c1 c2, c3" into c (count values) or an expression name. Fills `message` on error.
LineKind parseLine(char* line, const aamrt::Model& model, float* c, int& count, char* message, std::size_t message_size)
{
    char* p = line;
    while (*p == ' ' || *p == '\t')
        ++p;
    if (*p == 0 || *p == '\n' || *p == '\r' || *p == '#')
        return LineKind::Skip;
    const bool numeric = (*p >= '0' && *p <= '9') || *p == '-' || *p == '+' || *p == '.' ||
                         !std::strncmp(p, "nan", 3) || !std::strncmp(p, "inf", 3);
    if (!numeric) {
        char* end = p + std::strcspn(p, " \t\r\n,");
        *end = 0;
        const int e = model.findExpression(p);
        if (e < 0) {
            std::snprintf(message, message_size, "'%.40s' is neither a number nor an expression of the model", p);
            return LineKind::Error;
        }
        model.expressionParams(e, c);
        count = model.modeCount();
        return LineKind::Params;
    }
    count = 0;
    while (*p) {
        while (*p == ' ' || *p == '\t' || *p == ',' || *p == '\r' || *p == '\n')
            ++p;
        if (!*p)
            break;
        char* end = nullptr;
        const float v = std::strtof(p, &end);
        if (end == p) {
            std::snprintf(message, message_size, "'%.20s' is not a number", p);
            return LineKind::Error;
        }
        if (count == model.modeCount()) {
            std::snprintf(message, message_size, "more than the model's %d appearance parameters", model.modeCount());
            return LineKind::Error;
        }
        c[count++] = v;
        p = end;
        if (*p && *p != ' ' && *p != '\t' && *p != ',' && *p != '\r' && *p != '\n') {
            std::snprintf(message, message_size, "'%.20s' is not a number", p);
            return LineKind::Error;
        }
    }
    return LineKind::Params;
}

bool isFolderTarget(const char* path)
{
    const std::size_t n = std::strlen(path);
    struct stat st {};
    return (n > 0 && path[n - 1] == '/') || (stat(path, &st) == 0 && S_ISDIR(st.st_mode));
}

}  // namespace

int main(int argc, char** argv)
{
    Options o;
    if (int rc = parseArgs(argc, argv, o); rc != 0)
        return rc < 0 ? 0 : rc;

    Buffer model_data;
    std::size_t model_size = 0;
    if (!readModel(o.model, model_data, model_size))
        return 1;
    aamrt::Model model;
    aamrt::Diagnostic diagnostic;
    if (aamrt::Status st = model.load(model_data.get(), model_size, &diagnostic); st != aamrt::Status::Ok) {
        std::fprintf(stderr, "aam-play: %s: %s (%s)\n", o.model, diagnostic.message, aamrt::statusText(st));
        return 1;
    }
    const std::size_t arena_bytes = aamrt::arenaBytes(model);
    Buffer arena = allocateAligned(arena_bytes);
    aamrt::Renderer renderer;
    if (!arena || renderer.init(model, arena.get(), arena_bytes) != aamrt::Status::Ok ||
        renderer.setClampSd(o.clamp_sd) != aamrt::Status::Ok) {
        std::fprintf(stderr, "aam-play: cannot set up the renderer (%zu bytes of working memory)\n", arena_bytes);
        return 1;
    }
    const int stride = o.width * aamrt::bytesPerPixel(o.format);
    Buffer pixels = allocateAligned(std::size_t(stride) * o.height);
    std::unique_ptr<float[]> c(new float[std::size_t(model.modeCount())]);
    const aamrt::Frame frame{pixels.get(), o.width, o.height, stride, o.format};
    const aamrt::Pose pose = aamrt::defaultPose(model, o.width, o.height);

    std::FILE* params = std::strcmp(o.params, "-") == 0 ? stdin : std::fopen(o.params, "r");
    if (!params) {
        std::fprintf(stderr, "aam-play: %s: cannot open: %s\n", o.params, std::strerror(errno));
        return 1;
    }
    const bool folder = isFolderTarget(o.output);
    const aamplay::Sink sink = folder ? aamplay::Sink::Folder : (o.raw ? aamplay::Sink::Raw : aamplay::Sink::Y4m);
    if (folder && o.raw) {
        std::fprintf(stderr, "aam-play: --raw writes a stream; %s is a folder\n", o.output);
        return 2;
    }
    const bool monochrome = o.format == aamrt::PixelFormat::Gray8;
    if (folder && o.image == aamplay::ImageType::Ppm && monochrome)
        std::fprintf(stderr, "aam-play: note: gray8 frames written as PPM (grey in RGB)\n");
    aamplay::FrameWriter writer;
    if (!writer.open(sink, o.output, o.image, o.width, o.height, o.format, o.fps, monochrome)) {
        std::fprintf(stderr, "aam-play: %s\n", writer.error());
        return 1;
    }

    static char line[1 << 16];
    char message[256];
    long line_number = 0, frames = 0;
    int status = 0;
    while (std::fgets(line, sizeof line, params)) {
        ++line_number;
        if (!std::strchr(line, '\n') && !std::feof(params)) {
            std::fprintf(stderr, "aam-play: %s:%ld: line longer than %zu bytes\n", o.params, line_number, sizeof line - 1);
            status = 1;
            break;
        }
        int count = 0;
        const LineKind kind = parseLine(line, model, c.get(), count, message, sizeof message);
        if (kind == LineKind::Skip)
            continue;
        if (kind == LineKind::Error) {
            std::fprintf(stderr, "aam-play: %s:%ld: %s\n", o.params, line_number, message);
            status = 1;
            break;
        }
        if (aamrt::Status st = renderer.render(c.get(), count, pose, frame, o.background); st != aamrt::Status::Ok) {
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
