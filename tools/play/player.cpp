#include "player.h"

#include "drm_display.h"
#include "fbdev_display.h"
#include "stop_signal.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <unistd.h>

namespace aam::player {

Player::Player() = default;

// Within a thousandth of each parameter's range of the target: the rest of an exponential
// approach is invisible.
bool Player::nearTarget(const float* c, const float* target) const
{
    for (int i = 0; i < space_->dimension(); ++i)
        if (std::fabs(c[i] - target[i]) > 1e-3f * space_->limit(i))
            return false;
    return true;
}
Player::~Player() = default;

// A script played only into files (no display, no live input, no --frames or --timeout) has
// nothing to end the run but its last keyframe: without this it would loop, or hold its last
// frame, until the disk is full. --loop repeats it anyway; a display repeats a script that says
// `loop`, as a panel showing an idle face should.
int Player::setUpScriptEnd(Diagnostic& diag)
{
    lastScriptFrame_ = -1;
    if (options_.loop) {
        if (!script_->setLoop(true))
            return diag.fail(-EINVAL, "--loop needs a script whose last keyframe is after time 0");
        return 0;
    }
    const bool onlyFiles = options_.display == DisplayKind::None && !options_.stdinInput && !options_.oscInput &&
                           !options_.streamInput;
    if (!onlyFiles || options_.frames > 0 || options_.timeout > 0)
        return 0;
    script_->setLoop(false);
    lastScriptFrame_ = int64_t(std::floor(script_->duration() * options_.fps + 1e-6));
    return 0;
}

int Player::open(const PlayerOptions& options, const ParameterSpace& space, Diagnostic& diag, std::FILE* log)
{
    options_ = options;
    space_ = &space;
    log_ = log;
    faults_ = FaultCounter(log);
    faults_.setUnknownExpressionHint(space.unknownExpressionHint());
    if (space.dimension() < 1 || space.dimension() > kMaxParams)
        return diag.fail(-EINVAL, "model has %d parameters (1..%d supported)", space.dimension(), kMaxParams);

    if (!options.script.empty()) {
        script_ = std::make_unique<KeyframeScript>();
        if (int r = script_->load(options.script.c_str(), space, options.interpolation, diag); r < 0)
            return r;
        if (int r = setUpScriptEnd(diag); r < 0)
            return r;
    } else if (options.loop) {
        return diag.fail(-EINVAL, "--loop repeats a script: give one with --script");
    }
    live_ = std::make_unique<LiveTarget>(space);
    smoother_ = std::make_unique<Smoother>(space.dimension(), options.smoothing, 1.0 / options.fps);
    if (options.stdinInput)
        stdin_ = std::make_unique<LineInput>(STDIN_FILENO, "stdin", *live_, faults_);
    if (options.oscInput) {
        osc_ = std::make_unique<OscInput>(*live_, faults_);
        osc_->setAllow(options.oscAllow);
        if (int r = osc_->open(options.oscBind.c_str(), options.oscPort, diag); r < 0)
            return r;
    }

    if (options.display == DisplayKind::Fbdev) {
        auto fb = std::make_unique<FbdevDisplay>();
        FbdevSettings s;
        s.path = options.displayPath.c_str();
        s.haveFileLayout = options.haveFbMode;
        s.fileLayout = options.fbMode;
        s.byteSwap = options.byteSwap;
        s.rotation = options.rotate;
        if (int r = fb->open(s, diag); r < 0)
            return r;
        display_ = std::move(fb);
    } else if (options.display == DisplayKind::Drm) {
        // The kernel removes a program's DRM framebuffers when it exits, and with them the
        // picture: there is nothing for "keep" to leave on the screen.
        if (options.onStop == StopAction::Keep && log_)
            std::fprintf(log_, "aam-play: note: on-stop keep cannot keep the last frame on a DRM display (the kernel "
                               "removes a program's framebuffers when it exits); the CRTC goes back to what it showed "
                               "before, if anything; fbdev:/dev/fbN keeps it\n");
        auto drm = std::make_unique<DrmDisplay>();
        DrmSettings s;
        s.path = options.displayPath.c_str();
        s.connector = options.drmConnector.c_str();
        s.width = options.drmWidth;
        s.height = options.drmHeight;
        s.byteSwap = options.byteSwap;
        s.rotation = options.rotate;
        if (int r = drm->open(s, diag); r < 0)
            return r;
        display_ = std::move(drm);
    }
    if (int r = installStopHandlers(); r < 0)
        return diag.fail(r, "cannot install signal handlers: %s", std::strerror(-r));
    clock_ = FrameClock(options.fps);
    frame_ = -1;
    shown_ = 0;
    return 0;
}

int Player::beginFrame(const float** c, Diagnostic& diag)
{
    const int n = space_->dimension();
    int64_t now = monotonicNanoseconds();
    if (frame_ < 0) {
        clock_.startAt(now);
        // --timeout counts frame slots (media time), so 2 s at 30 fps is exactly 60 frames,
        // paced or not; paced, the slots follow the wall clock.
        lastFrame_ = options_.timeout > 0 ? int64_t(std::ceil(options_.timeout * options_.fps - 1e-9)) : 0;
        frame_ = 0;
    } else {
        int64_t next = options_.pace ? clock_.nextFrame(frame_, now) : frame_ + 1;
        stats_.addDropped(uint64_t(next - frame_ - 1));
        frame_ = next;
    }
    if (options_.frames > 0 && int64_t(shown_) >= options_.frames)
        return 0;
    if (lastScriptFrame_ >= 0 && frame_ > lastScriptFrame_)
        return 0;
    if (options_.pace) {
        while (!stopRequested() && clock_.waitFor(frame_) == -EINTR) {
        }
    }
    if (stopRequested())
        return 0;
    if (lastFrame_ > 0 && frame_ >= lastFrame_)
        return 0;
    frameStart_ = monotonicNanoseconds();

    if (stdin_) {
        if (int r = stdin_->poll(); r < 0)
            return diag.fail(r, "reading stdin: %s", std::strerror(-r));
    }
    if (osc_) {
        if (int r = osc_->poll(); r < 0)
            return diag.fail(r, "reading OSC: %s", std::strerror(-r));
    }
    // Nothing more can come (stdin ended, no script, OSC, avatar stream, display or limit): the
    // motion toward the last target is finished, as a script's last segment is, and then the run
    // stops.
    const bool lastMotion = stdin_ && stdin_->atEnd() && !osc_ && !options_.streamInput && !script_ && options_.frames == 0 &&
                            options_.timeout == 0 && !display_;
    if (lastMotion && (!live_->hasTarget() || lastTargetShown_))
        return 0;

    if (live_->hasTarget()) {
        if (!smootherStarted_) {
            // Start from where the face is (script or mean) so the first live target is eased in.
            if (script_)
                script_->evaluate(frameTime(), c_);
            else
                std::memset(c_, 0, sizeof c_);
            clampToSpace(*space_, c_);
            smoother_->reset(c_);
            smootherStarted_ = true;
        }
        std::memcpy(c_, smoother_->step(live_->values()), size_t(n) * sizeof(float));
        if (lastMotion && nearTarget(c_, live_->values())) {
            std::memcpy(c_, live_->values(), size_t(n) * sizeof(float));  // the last frame shows it exactly
            lastTargetShown_ = true;
        }
    } else if (script_) {
        script_->evaluate(frameTime(), c_);
    } else {
        std::memset(c_, 0, size_t(n) * sizeof(float));
    }
    clampToSpace(*space_, c_);
    *c = c_;
    return 1;
}

int Player::endFrame(const Frame& frame, Diagnostic& diag)
{
    if (display_) {
        if (int r = display_->present(frame, diag); r < 0)
            return r;
    }
    ++shown_;
    int64_t now = monotonicNanoseconds();
    stats_.addFrame(now - frameStart_);
    if (options_.verbose > 0) {
        char line[200];
        if (stats_.report(now, false, line, sizeof line) && log_)
            std::fprintf(log_, "%s\n", line);
    }
    return 0;
}

int Player::finish(Diagnostic& diag)
{
    int result = 0;
    if (display_ && options_.onStop == StopAction::Blank)
        result = display_->clear(options_.background, diag);
    if (options_.verbose > 0 && log_) {
        char line[200];
        // The last partial second, unless the last report already covered every frame.
        if (!stats_.windowEmpty() && stats_.report(monotonicNanoseconds(), true, line, sizeof line))
            std::fprintf(log_, "%s\n", line);
        // The faults counted here are stdin's and OSC's only (an avatar stream's refused packets
        // are aam-play's own line): say so, and say nothing of inputs that are not there.
        char faults[96] = "";
        if (stdin_ || osc_)
            std::snprintf(faults, sizeof faults, ", %llu bad %s skipped", (unsigned long long)faults_.total(),
                          stdin_ && osc_ ? "stdin lines or OSC packets" : stdin_ ? "stdin lines" : "OSC packets");
        std::fprintf(log_, "aam-play: %llu frames shown, %llu dropped%s\n", (unsigned long long)shown_,
                     (unsigned long long)clock_.dropped(), faults);
    }
    return result;
}

}  // namespace aam::player
