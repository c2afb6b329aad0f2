#include "play_args.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace aam::player {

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
    "A model with a 3D shape (HEAD_3D) turns its head: a line, keyframe or stdin target may end\n"
    "with 'head YAW [PITCH [ROLL]]' (degrees; without it straight at the camera), OSC /aam/head.\n"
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


int usageError(const char* what, const char* value)
{
    std::fprintf(stderr, "aam-play: %s%s%s\n(aam-play --help lists the options)\n", what, value ? ": " : "",
                 value ? value : "");
    return 2;
}


// One aam-play option's value: "--size 64x48" or, CLI11 style (and as --config hands them on),
// "--size=64x48".
int parseSize(const char* v, PlayArgs& o)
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

int parseImageType(const char* v, PlayArgs& o)
{
    if (!std::strcmp(v, "png"))
        o.image = ImageType::Png;
    else if (!std::strcmp(v, "ppm"))
        o.image = ImageType::Ppm;
    else if (!std::strcmp(v, "pgm"))
        o.image = ImageType::Pgm;
    else
        return usageError("--image must be png, ppm or pgm, got", v);
    o.image_given = true;
    return 0;
}

int parseClampSd(const char* v, PlayArgs& o)
{
    char* end = nullptr;
    o.clamp_sd = std::strtof(v, &end);
    if (end == v || *end || !(o.clamp_sd > 0 && o.clamp_sd <= 6))
        return usageError("--clamp-sd must be in (0, 6], got", v);
    return 0;
}

// Applies an option that takes a value; 0 or the exit code.
int applyValue(const std::string& key, const char* v, PlayArgs& o)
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
int checkMode(const PlayArgs& o, const PlayerOptions& play)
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
        if (!o.output && play.display == DisplayKind::None)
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

}  // namespace

bool liveMode(const PlayerOptions& play)
{
    return !play.script.empty() || play.stdinInput || play.oscInput || play.streamInput ||
           play.display != DisplayKind::None || play.testPattern;
}

// aam-play's own options (the player library has taken its own out). Every long option takes
// its value as the next argument or after '='. Returns 0 on success, -1 after --help, else the
// exit code.
int parsePlayArgs(int argc, char** argv, PlayArgs& o, const PlayerOptions& play)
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
            std::fputs(playerOptionsHelp(), stdout);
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

}  // namespace aam::player
