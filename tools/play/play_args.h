// aam-play's own command line (the player library's options are parsed first, by
// parsePlayerOptions; what it leaves is read here): the model, batch inputs, the output and its
// frame size and format.
#pragma once

#include "aam_play_output.h"
#include "aamq_file.h"
#include "aamrt/renderer.h"
#include "player_options.h"

namespace aam::player {

struct PlayArgs {
    const char *model = nullptr, *params = nullptr, *stream_file = nullptr, *output = nullptr;
    const char* timing_out = nullptr;  // live: when each frame was written, for latency figures
    int width = 240, height = 240;
    bool size_given = false, format_given = false, image_given = false;
    aamrt::PixelFormat format = aamrt::PixelFormat::Rgb888;
    bool raw = false, quiet = false;
    ImageType image = ImageType::Png;
    aamrt::Color background{};
    float clamp_sd = 3.0f;
};

// The loaded model and its renderer, set up once before the first frame.
using Runtime = aamrt::host::HostedModel;

// Whether the player options ask for a live run (a script, live input or a display).
bool liveMode(const PlayerOptions& play);

// 0 when the arguments make a run, -1 after printing the help, else the exit status after
// printing what is wrong.
int parsePlayArgs(int argc, char** argv, PlayArgs& o, const PlayerOptions& play);

}  // namespace aam::player
