// aam-play: the device program. Two ways to run:
//   batch:  --model M.aamq --params-file F -o OUT   one frame per line of F, as fast as it goes,
//           into a Y4M stream, raw framebuffer frames, or a folder of images;
//   live:   --model M.aamq with --script or --input stdin,osc, and/or --display fbdev:/dev/fbN|drm:...:
//           the player library (player.h) paces frames, takes c from the keyframe script
//           or live input, shows them on the display and, with -o, also writes them out.
// Links only the runtime, the player library and stb_image_write, so it cross-builds for the
// board. The frame loops allocate nothing: fixed line buffer, buffers sized before the first frame.
#include "aamq_file.h"
#include "play_args.h"
#include "play_modes.h"
#include "player_options.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using namespace aam::player;

bool loadRuntime(const PlayArgs& o, const PlayerOptions& play, Runtime& rt)
{
    if (!aamrt::host::loadAamqFile("aam-play", o.model, aamrt::host::HostedUse::Render, rt))
        return false;
    if (rt.renderer.setClampSd(o.clamp_sd) != aamrt::Status::Ok) {
        std::fprintf(stderr, "aam-play: cannot clamp the parameters at %g sd\n", double(o.clamp_sd));
        return false;
    }
    if (play.streamHead && !rt.model.hasHead3d()) {
        // Shown as seen would be a silent no-op: the option asks for what the file cannot do.
        std::fprintf(stderr, "aam-play: %s: --stream-head needs a model exported with its 3D shape (aam train --3d)\n",
                     o.model);
        return false;
    }
    if (play.streamC == aam::player::StreamC::Expression && !rt.model.hasCByAngles()) {
        std::fprintf(stderr, "aam-play: %s: --stream-c expression needs a model exported with c's change with the head's "
                             "angles (C_BY_ANGLES: aam train or build --3d, then aam export)\n",
                     o.model);
        return false;
    }
    return true;
}

}  // namespace

int main(int argc, char** argv)
{
    PlayerOptions play;
    std::vector<std::string> rest;
    Diagnostic pd;
    if (parsePlayerOptions(argc, argv, play, rest, pd) < 0) {
        std::fprintf(stderr, "aam-play: %s\n", pd.text);
        return 2;
    }
    std::vector<char*> own{argv[0]};
    for (auto& arg : rest)
        own.push_back(arg.data());
    PlayArgs o;
    if (int rc = parsePlayArgs(int(own.size()), own.data(), o, play); rc != 0)
        return rc < 0 ? 0 : rc;
    const int fps = std::max(1, int(std::lround(play.fps)));
    // The test pattern is for bringing up a panel before there is a model: a model named by
    // --config (which may not be installed yet) is not loaded.
    const bool use_model = o.model && !play.testPattern;
    Runtime rt;
    if (use_model && !loadRuntime(o, play, rt))
        return 1;
    if (liveMode(play))
        return runLive(o, play, use_model ? &rt : nullptr);
    if (o.stream_file)
        return runStreamFile(o, play, rt);
    return runBatch(o, fps, rt);
}
