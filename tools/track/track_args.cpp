#include "track_args.h"

#include "fit_setup.h"

#include <CLI/CLI.hpp>

namespace aam::track {

int parseTrackArgs(int argc, char** argv, TrackArgs& a)
{
    CLI::App app{"aam-track: tracks a model's face through camera frames or a Y4M video and sends its parameters"};
    app.add_option("model", a.model, "the float model (aam train)")->required();
    app.add_option("--device", a.device, "a V4L2 capture device, e.g. /dev/video0");
    app.add_option("--camera", a.camera, "a libcamera camera: its index or id");
    app.add_option("--replay", a.replay, "a recording made by aam-capture --record");
    app.add_option("--input", a.input, "a Y4M video file, or - for a Y4M stream on stdin (ffmpeg -f yuv4mpegpipe)");
    app.add_option("--osc", a.osc,
                   "send /aam/c, /aam/pose (the placement) and, for a 3D model, /aam/angles (the head's yaw, pitch, "
                   "roll) to HOST:PORT over UDP");
    app.add_option("--stream", a.stream, "send the avatar stream to HOST:PORT over UDP (aam-play --input stream:PORT)");
    app.add_option("--stream-file", a.stream_file, "write the avatar stream to a file (.aams; - for stdout)");
    app.add_option("--stream-q", a.stream_settings.q,
                   "the stream's quantiser (docs/avatar-stream.md; default 0.2 when the head's angles are sent)")
        ->capture_default_str()
        ->check(CLI::Range(0.001, 8.0));
    app.add_option("--key-interval", a.stream_settings.key_interval, "a key frame every N frames: a lost packet heals then")
        ->capture_default_str()
        ->check(CLI::Range(1, 65535));
    app.add_option("--stream-light", a.stream_light,
                   "send the light the face is seen in, so the receiver draws it so lit (false: the model's own)")
        ->capture_default_str();
    app.add_option("--doubt-residual", a.doubt.residual_share,
                   "hold, not send, a fit whose residual passes this share of the lost threshold (1: never)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    app.add_option("--doubt-jump", a.doubt.move_share,
                   "hold a fit whose face moved more than this share of its width since the frame before")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 100.0));
    app.add_option("--light-smoothing", a.light_smoothing,
                   "seconds over which the light sent is averaged (0: each frame's own measure)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 10.0));
    // Pose steps four times the format's: against the real face they cost 0.02 dB (franck) and
    // 0.04 dB (cap12_edit) and save 7 bits a frame, a tenth of the call (docs/avatar-stream.md,
    // "Against H.264"). The format's finer steps move the outline less against the sender's own
    // render, which is not what the receiver's viewer sees.
    a.stream_settings.translation_step = 0.2f;
    a.stream_settings.rotation_step = 0.002f;
    a.stream_settings.log_scale_step = 0.002f;
    app.add_option("--translation-step", a.stream_settings.translation_step, "the stream's pose step in pixels")
        ->capture_default_str()
        ->check(CLI::Range(0.001, 65.0));
    app.add_option("--rotation-step", a.stream_settings.rotation_step, "the stream's rotation step in radians")
        ->capture_default_str()
        ->check(CLI::Range(0.00001, 0.65));
    app.add_option("--scale-step", a.stream_settings.log_scale_step, "the stream's step of ln(scale)")
        ->capture_default_str()
        ->check(CLI::Range(0.00001, 0.65));
    app.add_option("--stream-version", a.stream_version,
                   "the stream's packet version (default: 5): 4 for players older than version 5 (about 5 bits a "
                   "frame more), 3 for players older than version 4 (two bytes a packet more), 2 for players older "
                   "than the head's angles (none sent), 1 for players older than the light (no light, no held frames)")
        ->check(CLI::Range(1, aamrt::stream::kVersion));
    app.add_option("--frames-per-packet", a.stream_settings.frames_per_packet,
                   "frames bundled into a packet: fewer header bytes, (N-1) frames more latency")
        ->capture_default_str()
        ->check(CLI::Range(1, 8));
    app.add_flag("--frontal-c", a.frontal_c,
                 "a model with a 3D shape: send c of the expression apart from the head's pose, the turn in its angles "
                 "only; the stream says so, and aam-play puts the turn back (a model exported with C_BY_ANGLES)");
    app.add_option("--params-out", a.params_out, "write one c vector a frame (aam-play --params-file format)");
    app.add_option("--overlay", a.overlay, "write a Y4M of each frame with the fitted mesh beside the rebuild");
    app.add_option("--sequence-out", a.sequence_out, "write c and the pose of each tracked frame (aam-stream-bench's input)");
    app.add_option("--timing-out", a.timing_out, "write when each frame arrived and was sent (CLOCK_MONOTONIC ns)");
    app.add_option("--landmarks-out", a.landmarks_out, "write each frame's fitted points (and residual) as text");
    app.add_option("--plot", a.plot, "write the residual of every frame over time as a PNG");
    app.add_option("--fps", a.fps,
                   "the stream's frame rate; files and pipes are read at it, a camera is asked for it (default: the "
                   "source's rate; files as fast as possible, pipes at their rate; 0: as fast as possible)")
        ->check(CLI::Range(0.0, 1000.0));
    app.add_option("--frames", a.max_frames, "stop after this many frames")->check(CLI::NonNegativeNumber);
    app.add_option("--solver", a.solver, "project-out (fast, default) or simultaneous")
        ->check(CLI::IsMember({"project-out", "simultaneous"}));
    app.add_option("--channels", a.channels, "what a colour model fits: luminance (default) or all")
        ->check(CLI::IsMember({"luminance", "all"}));
    app.add_option("--lost-residual", a.lost_residual, "residual beyond which a fit is lost (default 0.35)")
        ->check(CLI::PositiveNumber);
    app.add_option("--shape3d-weight", a.shape3d_weight, fit::kShape3dWeightHelp)->check(CLI::Range(0.0, 100.0));
    app.add_flag("-v,--verbose", a.verbose, "print every frame: tracked or lost, residual, time, start");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    a.stream_q_given = app.count("--stream-q") > 0;
    return -1;
}

}  // namespace aam::track
