// The player's options, from `--config FILE` (one `key = value` a line, '#' comments, keys are
// the long option names without "--") and the command line, which wins. Options the player does
// not know (aam-play's own: --model, --size, --format, -o, ...) are handed back in order for
// the program's own parser, with the config file's values for them first as `--key=value`
// (`--key` for the value "true", nothing for "false") unless the command line gives them too.
// Runs once at start; allocation is fine here.
#pragma once

#include "player_diagnostic.h"
#include "player_frame.h"
#include "keyframe_script.h"
#include "screen_layout.h"
#include "sender_allow.h"

#include <cstdint>
#include <string>
#include <vector>

namespace aam::player {

enum class DisplayKind : uint8_t { None, Fbdev, Drm };
enum class StopAction : uint8_t { Blank, Keep };
// Where a face from an avatar stream goes: the sender's pose scaled from its frame onto the
// display (Map), placed to fill the display as for every other input (Fill), or (Auto, the
// default) Fill on a display smaller than the sender's frame, where Map would shrink the face
// with the whole frame (a 640x480 sender's face is about 60 px on a 240x240 panel), else Map.
enum class StreamPose : uint8_t { Auto, Map, Fill };

// What an avatar stream's c is (`--stream-c`).
enum class StreamC { Auto, Seen, Expression };

struct PlayerOptions {
    double fps = 30.0;
    int64_t frames = 0;    // 0: no limit
    double timeout = 0.0;  // seconds, 0: no limit
    std::string script;    // keyframe script file
    Interpolation interpolation = Interpolation::Smooth;
    // Repeat the script (whatever its own `loop` line says). Without it a script played only
    // into files (no display, no live input, no --frames/--timeout) ends at its last keyframe;
    // on a display a script loops when it says `loop`.
    bool loop = false;
    bool stdinInput = false;
    bool oscInput = false;
    // OSC listens on loopback unless told otherwise (--osc-bind 0.0.0.0): it is control without
    // any check of who sends it, meant for scripts on the board itself (docs/player.md).
    std::string oscBind = "127.0.0.1";
    int oscPort = 9000;
    SenderAllow oscAllow;  // whose datagrams are heard (default `local`)
    double smoothing = 0.1;  // seconds, time constant toward live targets
    // The avatar stream over UDP (docs/avatar-stream.md): aam-play opens it (the decoder needs
    // the model), the player library only parses the options.
    bool streamInput = false;
    int streamPort = 0;
    // The stream is a call from another machine: it listens on every address of the board by
    // default and hears senders from loopback, link-local and private networks only
    // (`--stream-allow local`; firmware-config/README.md, "The avatar call").
    std::string streamBind = "0.0.0.0";
    SenderAllow streamAllow;
    StreamPose streamPose = StreamPose::Auto;
    bool streamLight = true;  // render in the stream's light (packet version 2), or the model's own
    // Show the stream's face turned to this yaw and pitch (degrees) instead of as it was seen:
    // a model with the head's depth (HEAD_3D) and a stream with the head's angles (packet
    // version 3). Off: c drawn as it is.
    bool streamHead = false;
    float streamHeadYaw = 0, streamHeadPitch = 0;
    // `--stream-head live`: the yaw and pitch the other live inputs ask for (OSC /aam/head,
    // stdin's `head` clause, a script), straight on until they do.
    bool streamHeadLive = false;
    // What the stream's c is. `auto` (the default): what the stream's settings say (packet
    // version 4: aam-track --frontal-c says it sends the expression apart from the pose; older
    // streams cannot say so, and send c as seen). `expression`: the expression apart from the
    // pose whatever they say, the turn the sent angles say put back first (aamrt::cAtHead, a
    // model with C_BY_ANGLES), then the frame is drawn as any other. `seen`: c drawn as it is.
    StreamC streamC = StreamC::Auto;

    DisplayKind display = DisplayKind::None;
    std::string displayPath;  // /dev/fb0, /dev/dri/card0, or a fake framebuffer file
    bool haveFbMode = false;  // fb-mode given: layout for a file-backed framebuffer
    ScreenLayout fbMode;      // fb-channels, when given, replaces its channel fields
    bool haveFbChannels = false;
    ChannelField fbRed, fbGreen, fbBlue;
    int rotate = 0;
    bool byteSwap = false;
    std::string drmConnector;  // empty: the first connected one
    int drmWidth = 0, drmHeight = 0;  // 0: the connector's preferred mode

    StopAction onStop = StopAction::Blank;
    Rgb background = {0, 0, 0};
    double margin = 0.05;  // fraction of the display kept free around the face
    bool testPattern = false;
    int verbose = 0;
    bool pace = true;        // sleep to the frame rate
    bool paceGiven = false;  // --pace was given: the program keeps it (else it may decide,
                             // e.g. no sleeping when only writing files)
    std::string configFile;
};

struct ConfigEntry {
    std::string key, value;
    int line = 0;
};

// Parses `key = value` lines. Errors are "FILE:LINE: problem" (a line without '=', an empty or
// invalid key, a key given twice).
int parseConfigText(const std::string& text, const char* name, std::vector<ConfigEntry>& entries,
                    Diagnostic& diag);
int loadConfigFile(const char* path, std::vector<ConfigEntry>& entries, Diagnostic& diag);

// argv[0] is skipped. On success `rest` holds the options for the program's own parser.
int parsePlayerOptions(int argc, const char* const* argv, PlayerOptions& options,
                       std::vector<std::string>& rest, Diagnostic& diag);

// The player's options with a line of help each, for --help.
const char* playerOptionsHelp();

}  // namespace aam::player
