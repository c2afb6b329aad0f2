#include "player_options.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace aam::player {

namespace {

std::string trim(const std::string& s)
{
    size_t b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos)
        return {};
    size_t e = s.find_last_not_of(" \t\r");
    return s.substr(b, e - b + 1);
}

bool validKey(const std::string& key)
{
    if (key.empty())
        return false;
    for (char ch : key)
        if (!((ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '-' || ch == '_'))
            return false;
    return true;
}

bool parseDouble(const std::string& text, double* value)
{
    if (text.empty())
        return false;
    char* end = nullptr;
    errno = 0;
    *value = std::strtod(text.c_str(), &end);
    return errno == 0 && end == text.c_str() + text.size() && std::isfinite(*value);
}

bool parseInt(const std::string& text, int64_t* value)
{
    if (text.empty())
        return false;
    char* end = nullptr;
    errno = 0;
    long long v = std::strtoll(text.c_str(), &end, 10);
    *value = v;
    return errno == 0 && end == text.c_str() + text.size();
}

bool parseBool(const std::string& text, bool* value)
{
    if (text == "true" || text == "yes" || text == "on" || text == "1" || text.empty())
        *value = true;
    else if (text == "false" || text == "no" || text == "off" || text == "0")
        *value = false;
    else
        return false;
    return true;
}

// "240x240-16" or "240x240-32": a file-backed framebuffer's size and depth.
bool parseFbMode(const std::string& text, ScreenLayout* layout)
{
    int w = 0, h = 0, bpp = 0;
    char tail;
    if (std::sscanf(text.c_str(), "%dx%d-%d%c", &w, &h, &bpp, &tail) != 3)
        return false;
    if (bpp == 16)
        *layout = rgb565Layout(w, h);
    else if (bpp == 32)
        *layout = xrgb8888Layout(w, h);
    else
        return false;
    return w > 0 && h > 0 && w <= 16384 && h <= 16384;
}

// "r:11/5,g:5/6,b:0/5": channel offsets and lengths (what vfb and odd panels need).
bool parseChannels(const std::string& text, ScreenLayout* layout)
{
    int ro, rl, go, gl, bo, bl;
    char tail;
    if (std::sscanf(text.c_str(), "r:%d/%d,g:%d/%d,b:%d/%d%c", &ro, &rl, &go, &gl, &bo, &bl, &tail) != 6)
        return false;
    auto ok = [](int o, int l) { return o >= 0 && o < 32 && l > 0 && l <= 8; };
    if (!ok(ro, rl) || !ok(go, gl) || !ok(bo, bl))
        return false;
    layout->red = {uint8_t(ro), uint8_t(rl)};
    layout->green = {uint8_t(go), uint8_t(gl)};
    layout->blue = {uint8_t(bo), uint8_t(bl)};
    return true;
}

bool parseColour(const std::string& text, Rgb* colour)
{
    std::string hex = text[0] == '#' ? text.substr(1) : text;
    if (hex.size() != 6 || hex.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
        return false;
    unsigned long v = std::strtoul(hex.c_str(), nullptr, 16);
    *colour = {uint8_t(v >> 16), uint8_t(v >> 8), uint8_t(v)};
    return true;
}

struct OptionSpec {
    const char* key;
    bool takesValue;  // false: a flag (config value true/false)
    const char* help;
};

constexpr OptionSpec kOptions[] = {
    {"config", true, "FILE   more options, one 'key = value' a line (the command line wins)"},
    {"fps", true, "N      frame rate (default 30)"},
    {"frames", true, "N      stop after N frames (0: no limit)"},
    {"timeout", true, "S      stop after S seconds of frames, S x fps slots (0: no limit)"},
    {"script", true, "FILE   keyframe script: 'TIME TARGET [linear|smooth]' lines"},
    {"loop", false, "       repeat the script; without it a script played only into files (-o, no display or\n"
                    "                          live input, no --frames/--timeout) ends at its last keyframe, while a\n"
                    "                          display repeats a script that says 'loop'"},
    {"interpolation", true, "M      linear or smooth (default smooth), for script lines without one"},
    {"input", true, "LIST   live inputs: stdin, osc, stream:PORT (an avatar stream over UDP), comma-separated"},
    {"osc-port", true, "N      UDP port for OSC (default 9000)"},
    {"osc-bind", true, "ADDR   address OSC listens on (default 127.0.0.1: the board itself; 0.0.0.0 for all)"},
    {"osc-allow", true, "LIST   senders OSC hears (default local; as --stream-allow)"},
    {"stream-bind", true, "ADDR   address the avatar stream input listens on (default 0.0.0.0: all of them)"},
    {"stream-allow", true, "LIST   senders the stream input hears: any, local (default: localhost, link-local and\n"
                           "                          private networks), localhost, link-local, private, A.B.C.D[/N], comma-separated"},
    {"stream-pose", true, "P      auto (default: fill on a display smaller than the sender's frame, else map),\n"
                          "                          map (the sender's pose scaled onto the display) or fill (the face fills it)"},
    {"smoothing", true, "S      time constant toward live targets in seconds (default 0.1; 0: none)"},
    {"display", true, "D      fbdev:/dev/fbN, drm:/dev/dri/cardN or none (default)"},
    {"fb-mode", true, "WxH-B  layout of a file used as framebuffer (B 16 or 32)"},
    {"fb-channels", true, "r:O/L,g:O/L,b:O/L  channel offsets/lengths for fb-mode"},
    {"rotate", true, "R      0, 90, 180 or 270 degrees clockwise"},
    {"byte-swap", false, "       swap the bytes of each display pixel"},
    {"drm-connector", true, "NAME   DRM connector (e.g. HDMI-A-1, SPI-1; default: first connected)"},
    {"drm-mode", true, "WxH    DRM mode (default: the connector's preferred)"},
    {"on-stop", true, "A      blank or keep the last frame when stopping (default blank)"},
    {"background", true, "RRGGBB background colour (default 000000)"},
    {"margin", true, "F      fraction of the display kept free around the face (default 0.05)"},
    {"stream-light", true, "B      draw the face in the light the stream carries (default true; false: the model's own)"},
    {"stream-head", true, "Y,P    show the stream's face turned to yaw Y and pitch P degrees, whatever way it was seen,\n"
                          "                          or live: to the head OSC /aam/head, stdin or a script asks for\n"
                          "                          (a model exported with its 3D shape; off, the default: as seen)"},
    {"stream-c", true, "K      auto (the default): as the stream says; expression: the stream's c is the expression\n"
                       "                          apart from the pose (aam-track --frontal-c), its sent angles' turn put\n"
                       "                          back (a model exported with it: aam inspect says C_BY_ANGLES); seen:\n"
                       "                          c drawn as sent"},
    {"test-pattern", false, "       show colour bars driven by c instead of the face (panel bring-up)"},
    {"verbose", false, "       -v: print fps, frame time p50/p99 and dropped frames each second"},
    {"pace", true, "B      sleep to the frame rate (default: true with a display or live input; false when only\n"
                   "                          writing files (-o), which renders as fast as it can)"},
};

constexpr const char* kAllowForms =
    "any, local, localhost, link-local, private or A.B.C.D[/N], comma-separated";

const OptionSpec* findOption(const std::string& key)
{
    for (const OptionSpec& spec : kOptions)
        if (key == spec.key)
            return &spec;
    return nullptr;
}

// Applies one option; `where` names its origin for messages ("--fps" or "FILE:LINE").
int applyOption(PlayerOptions& o, const std::string& key, const std::string& value, const std::string& where,
                Diagnostic& diag)
{
    auto bad = [&](const char* expected) {
        return diag.fail(-EINVAL, "%s: bad value '%s' for %s (expected %s)", where.c_str(), value.c_str(),
                         key.c_str(), expected);
    };
    double d;
    int64_t i;
    if (key == "config") {
        o.configFile = value;
    } else if (key == "fps") {
        if (!parseDouble(value, &d) || d <= 0 || d > 1000) return bad("a rate in (0, 1000]");
        o.fps = d;
    } else if (key == "frames") {
        if (!parseInt(value, &i) || i < 0) return bad("a count >= 0");
        o.frames = i;
    } else if (key == "timeout") {
        if (!parseDouble(value, &d) || d < 0) return bad("seconds >= 0");
        o.timeout = d;
    } else if (key == "script") {
        if (value.empty()) return bad("a file");
        o.script = value;
    } else if (key == "loop") {
        if (!parseBool(value, &o.loop)) return bad("true or false");
    } else if (key == "interpolation") {
        if (!parseInterpolation(value.c_str(), &o.interpolation)) return bad("linear or smooth");
    } else if (key == "input") {
        o.stdinInput = o.oscInput = o.streamInput = false;
        std::stringstream list(value);
        std::string item;
        while (std::getline(list, item, ',')) {
            item = trim(item);
            if (item == "stdin") o.stdinInput = true;
            else if (item == "osc") o.oscInput = true;
            else if (item.rfind("stream:", 0) == 0) {
                if (!parseInt(item.substr(7), &i) || i < 0 || i > 65535) return bad("stream:PORT with a port 0..65535");
                o.streamInput = true;
                o.streamPort = int(i);
            } else if (item != "none" || value != "none") return bad("stdin, osc, stream:PORT (comma-separated) or none");
        }
    } else if (key == "osc-port") {
        if (!parseInt(value, &i) || i < 0 || i > 65535) return bad("a port 0..65535");
        o.oscPort = int(i);
    } else if (key == "osc-bind") {
        o.oscBind = value;
    } else if (key == "osc-allow") {
        if (!o.oscAllow.parse(value.c_str())) return bad(kAllowForms);
    } else if (key == "stream-bind") {
        o.streamBind = value;
    } else if (key == "stream-allow") {
        if (!o.streamAllow.parse(value.c_str())) return bad(kAllowForms);
    } else if (key == "stream-pose") {
        if (value == "auto") o.streamPose = StreamPose::Auto;
        else if (value == "map") o.streamPose = StreamPose::Map;
        else if (value == "fill") o.streamPose = StreamPose::Fill;
        else return bad("auto, map or fill");
    } else if (key == "smoothing") {
        if (!parseDouble(value, &d) || d < 0 || d > 60) return bad("seconds in [0, 60]");
        o.smoothing = d;
    } else if (key == "display") {
        if (value == "none") { o.display = DisplayKind::None; o.displayPath.clear(); }
        else if (value.rfind("fbdev:", 0) == 0 && value.size() > 6) { o.display = DisplayKind::Fbdev; o.displayPath = value.substr(6); }
        else if (value.rfind("drm:", 0) == 0 && value.size() > 4) { o.display = DisplayKind::Drm; o.displayPath = value.substr(4); }
        else return bad("fbdev:PATH, drm:PATH or none");
    } else if (key == "fb-mode") {
        ScreenLayout mode;
        if (!parseFbMode(value, &mode)) return bad("WxH-16 or WxH-32");
        o.fbMode = mode;
        o.haveFbMode = true;
    } else if (key == "fb-channels") {
        ScreenLayout channels;
        if (!parseChannels(value, &channels)) return bad("r:O/L,g:O/L,b:O/L");
        o.haveFbChannels = true;
        o.fbRed = channels.red;
        o.fbGreen = channels.green;
        o.fbBlue = channels.blue;
    } else if (key == "rotate") {
        if (!parseInt(value, &i) || (i != 0 && i != 90 && i != 180 && i != 270)) return bad("0, 90, 180 or 270");
        o.rotate = int(i);
    } else if (key == "byte-swap") {
        if (!parseBool(value, &o.byteSwap)) return bad("true or false");
    } else if (key == "drm-connector") {
        o.drmConnector = value;
    } else if (key == "drm-mode") {
        int w = 0, h = 0;
        char tail;
        if (std::sscanf(value.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w <= 0 || h <= 0) return bad("WxH");
        o.drmWidth = w;
        o.drmHeight = h;
    } else if (key == "on-stop") {
        if (value == "blank") o.onStop = StopAction::Blank;
        else if (value == "keep") o.onStop = StopAction::Keep;
        else return bad("blank or keep");
    } else if (key == "background") {
        if (value.empty() || !parseColour(value, &o.background)) return bad("RRGGBB");
    } else if (key == "margin") {
        if (!parseDouble(value, &d) || d < 0 || d >= 0.5) return bad("a fraction in [0, 0.5)");
        o.margin = d;
    } else if (key == "stream-light") {
        if (!parseBool(value, &o.streamLight)) return bad("true or false");
    } else if (key == "stream-head") {
        double yaw = 0, pitch = 0;
        char tail = 0;
        if (value == "off") {
            o.streamHead = o.streamHeadLive = false;
        } else if (value == "live") {
            o.streamHead = o.streamHeadLive = true;
        } else if (std::sscanf(value.c_str(), "%lf,%lf%c", &yaw, &pitch, &tail) == 2 && std::fabs(yaw) <= 90 &&
                   std::fabs(pitch) <= 90) {
            o.streamHead = true;
            o.streamHeadLive = false;
            o.streamHeadYaw = float(yaw);
            o.streamHeadPitch = float(pitch);
        } else {
            return bad("off, live or YAW,PITCH in degrees within +-90");
        }
    } else if (key == "stream-c") {
        if (value == "auto") o.streamC = StreamC::Auto;
        else if (value == "seen") o.streamC = StreamC::Seen;
        else if (value == "expression") o.streamC = StreamC::Expression;
        else return bad("auto, seen or expression");
    } else if (key == "test-pattern") {
        if (!parseBool(value, &o.testPattern)) return bad("true or false");
    } else if (key == "verbose") {
        bool on;
        if (parseInt(value, &i) && i >= 0 && i <= 9) o.verbose = int(i);
        else if (parseBool(value, &on)) o.verbose = on ? (value.empty() ? o.verbose + 1 : 1) : 0;
        else return bad("true, false or a level 0..9");
    } else if (key == "pace") {
        if (!parseBool(value, &o.pace)) return bad("true or false");
        o.paceGiven = true;
    }
    return 0;
}

// One command-line argument split into key and value; short forms mapped to long ones.
struct CliOption {
    std::string key, value;
    bool hasValue = false;
};

bool splitLong(const std::string& arg, CliOption* out)
{
    if (arg.size() < 3 || arg.compare(0, 2, "--") != 0)
        return false;
    size_t eq = arg.find('=');
    out->key = arg.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
    out->hasValue = eq != std::string::npos;
    out->value = out->hasValue ? arg.substr(eq + 1) : std::string();
    return true;
}

// The long key a program option names, for "does the command line give it" (short aliases).
std::string keyOf(const std::string& arg)
{
    if (arg == "-o") return "output";
    if (arg == "-v") return "verbose";
    CliOption o;
    return splitLong(arg, &o) ? o.key : std::string();
}

}  // namespace

int parseConfigText(const std::string& text, const char* name, std::vector<ConfigEntry>& entries, Diagnostic& diag)
{
    std::istringstream in(text);
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        size_t hash = line.find('#');
        if (hash != std::string::npos)
            line.erase(hash);
        line = trim(line);
        if (line.empty())
            continue;
        size_t eq = line.find('=');
        if (eq == std::string::npos)
            return diag.failAt(-EINVAL, name, number, "expected 'key = value', got '%.60s'", line.c_str());
        std::string key = trim(line.substr(0, eq));
        std::string value = trim(line.substr(eq + 1));
        if (value.size() >= 2 && value.front() == '"' && value.back() == '"')
            value = value.substr(1, value.size() - 2);
        if (!validKey(key))
            return diag.failAt(-EINVAL, name, number, "'%.60s' is not an option name (a-z, 0-9, '-')", key.c_str());
        for (const ConfigEntry& e : entries)
            if (e.key == key)
                return diag.failAt(-EINVAL, name, number, "'%s' is already set on line %d", key.c_str(), e.line);
        if (key == "config")
            return diag.failAt(-EINVAL, name, number, "a config file cannot include another one");
        entries.push_back({key, value, number});
    }
    return 0;
}

int loadConfigFile(const char* path, std::vector<ConfigEntry>& entries, Diagnostic& diag)
{
    std::ifstream file(path, std::ios::binary);
    if (!file)
        return diag.failAt(-ENOENT, path, 0, "cannot open config file: %s", std::strerror(errno));
    std::ostringstream text;
    text << file.rdbuf();
    if (file.bad())
        return diag.failAt(-EIO, path, 0, "read error");
    return parseConfigText(text.str(), path, entries, diag);
}

int parsePlayerOptions(int argc, const char* const* argv, PlayerOptions& options, std::vector<std::string>& rest,
                       Diagnostic& diag)
{
    // 1. Split the command line into the player's options and the program's own, in order.
    struct Given {
        std::string key, value;
    };
    std::vector<Given> mine;
    std::vector<std::string> theirs;
    std::vector<std::string> theirKeys;
    for (int i = 1; i < argc; ++i) {
        std::string arg = argv[i];
        if (arg == "-v") {
            mine.push_back({"verbose", ""});
            continue;
        }
        CliOption o;
        const OptionSpec* spec = splitLong(arg, &o) ? findOption(o.key) : nullptr;
        if (!spec) {
            theirs.push_back(arg);
            std::string key = keyOf(arg);
            if (!key.empty())
                theirKeys.push_back(key);
            continue;
        }
        if (spec->takesValue && !o.hasValue) {
            if (i + 1 >= argc)
                return diag.fail(-EINVAL, "--%s needs a value", spec->key);
            o.value = argv[++i];
        }
        mine.push_back({o.key, o.value});
    }

    // 2. The config file first, so the command line overrides it.
    std::string configPath;
    for (const Given& g : mine)
        if (g.key == "config")
            configPath = g.value;
    if (!configPath.empty()) {
        std::vector<ConfigEntry> entries;
        if (int r = loadConfigFile(configPath.c_str(), entries, diag); r < 0)
            return r;
        std::vector<std::string> fromConfig;
        for (const ConfigEntry& e : entries) {
            bool onCommandLine = false;
            for (const Given& g : mine)
                onCommandLine |= g.key == e.key;
            for (const std::string& k : theirKeys)
                onCommandLine |= k == e.key;
            if (onCommandLine)
                continue;
            std::string where = configPath + ":" + std::to_string(e.line);
            if (const OptionSpec* spec = findOption(e.key)) {
                if (!spec->takesValue) {
                    bool flag;
                    if (!parseBool(e.value, &flag) && e.key != "verbose")
                        return diag.fail(-EINVAL, "%s: %s takes true or false, not '%s'", where.c_str(),
                                         e.key.c_str(), e.value.c_str());
                }
                if (int r = applyOption(options, e.key, e.value, where, diag); r < 0)
                    return r;
            } else if (e.value == "true") {
                fromConfig.push_back("--" + e.key);
            } else if (e.value != "false") {
                fromConfig.push_back("--" + e.key + "=" + e.value);
            }
        }
        theirs.insert(theirs.begin(), fromConfig.begin(), fromConfig.end());
    }
    options.configFile = configPath;

    // 3. The command line.
    for (const Given& g : mine) {
        if (int r = applyOption(options, g.key, g.value, "--" + g.key, diag); r < 0)
            return r;
    }
    // fb-channels applies to fb-mode whichever came first.
    if (options.haveFbMode && options.haveFbChannels) {
        options.fbMode.red = options.fbRed;
        options.fbMode.green = options.fbGreen;
        options.fbMode.blue = options.fbBlue;
    }
    if (options.haveFbMode) {
        options.fbMode.rotation = options.rotate;
        options.fbMode.byteSwap = options.byteSwap;
    }
    rest = std::move(theirs);
    return 0;
}

const char* playerOptionsHelp()
{
    static char text[8192];
    if (text[0] == '\0') {
        size_t used = 0;
        for (const OptionSpec& spec : kOptions) {
            int n = std::snprintf(text + used, sizeof text - used, "  --%-14s %s\n", spec.key, spec.help);
            if (n < 0 || size_t(n) >= sizeof text - used)
                break;
            used += size_t(n);
        }
    }
    return text;
}

}  // namespace aam::player
