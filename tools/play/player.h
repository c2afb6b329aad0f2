// The device player's frame loop, without the renderer: aam-play owns the model and the frame
// buffer and calls, per frame,
//
//   const float* c;
//   while (player.beginFrame(&c, diag) == 1) {   // waits for the frame's slot, polls the inputs
//       render(model, c, pose, frame);             // the runtime, into the caller's Frame
//       if (player.endFrame(frame, diag) < 0) ...  // shows it on the display, counts time
//   }
//   player.finish(frame, diag);                    // blank or keep, last statistics
//
// c comes from, in order of precedence: the latest live target (stdin or OSC, smoothed) once
// one has arrived; the keyframe script at the frame's time (frame index / fps, so renders are
// the same however late a frame is); else all zeros (the mean face). Every c is clamped to the
// model's limits. Nothing in beginFrame/endFrame allocates or throws.
#pragma once

#include "player_diagnostic.h"
#include "display.h"
#include "player_frame.h"
#include "frame_clock.h"
#include "input_faults.h"
#include "keyframe_script.h"
#include "live_target.h"
#include "osc.h"
#include "parameter_space.h"
#include "player_options.h"
#include "stdin_input.h"

#include <cstdio>
#include <memory>

namespace aam::player {

class Player {
public:
    Player();
    ~Player();
    Player(const Player&) = delete;
    Player& operator=(const Player&) = delete;

    // Loads the script, opens the inputs and the display, installs the stop handlers.
    // `space` must outlive the player. Log lines go to `log` (stderr).
    int open(const PlayerOptions& options, const ParameterSpace& space, Diagnostic& diag,
             std::FILE* log = stderr);

    // The display, when one was asked for (else nullptr): render frames of its size, ideally
    // in its preferred format.
    Display* display() { return display_.get(); }

    // 1: render the frame for *c (space.dimension() values, valid until the next call);
    // 0: stop (signal, --frames, --timeout: frame slots of 1/fps, a script played once into files
    // past its last keyframe, or, when stdin has ended with nothing else to play, once the face
    // has reached the last target);
    // negative errno: an input failed (diag says which).
    int beginFrame(const float** c, Diagnostic& diag);
    // Shows the rendered frame on the display (if any) and records the frame time: from the
    // end of beginFrame's wait to now, so whatever the caller does in between (render, write
    // a file) is counted.
    int endFrame(const Frame& frame, Diagnostic& diag);
    // Blanks the display to the background (on-stop blank) or leaves the last frame; prints the
    // final statistics when verbose.
    int finish(Diagnostic& diag);

    int64_t frameIndex() const { return frame_; }      // of the frame begun last
    double frameTime() const { return double(frame_) / options_.fps; }  // seconds
    uint64_t framesShown() const { return shown_; }
    const FaultCounter& faults() const { return faults_; }
    const FrameStats& stats() const { return stats_; }
    uint64_t dropped() const { return clock_.dropped(); }
    int oscPort() const { return osc_ ? osc_->port() : 0; }
    const LiveTarget& liveTarget() const { return *live_; }

private:
    bool nearTarget(const float* c, const float* target) const;
    int setUpScriptEnd(Diagnostic& diag);

    PlayerOptions options_;
    const ParameterSpace* space_ = nullptr;
    std::FILE* log_ = stderr;
    FaultCounter faults_;
    std::unique_ptr<Display> display_;
    std::unique_ptr<KeyframeScript> script_;
    std::unique_ptr<LiveTarget> live_;
    std::unique_ptr<LineInput> stdin_;
    std::unique_ptr<OscInput> osc_;
    std::unique_ptr<Smoother> smoother_;
    FrameClock clock_{30.0};
    FrameStats stats_;
    int64_t frame_ = -1;
    int64_t frameStart_ = 0;
    int64_t lastFrame_ = 0;  // from --timeout: the first frame not shown (0: no limit)
    int64_t lastScriptFrame_ = -1;  // a script played once into files: its last keyframe's frame
    uint64_t shown_ = 0;
    uint64_t liveUpdatesSeen_ = 0;
    bool smootherStarted_ = false;
    bool lastTargetShown_ = false;  // stdin ended and the last target has been shown
    float c_[kMaxParams] = {};
};

}  // namespace aam::player
