// aam-track MODEL (--device /dev/videoN | --camera ID | --replay REC | --input FILE.y4m | --input -)
//           [--osc HOST:PORT] [--stream HOST:PORT | --stream-file F.aams] [--params-out F.txt] [--landmarks-out F.txt] [--overlay OUT.y4m]
//           [--plot F.png] [--fps N|0] [--frames N] [-v]
// Tracks the model's face through a camera's frames, a recording or a Y4M video (a file or a pipe
// from ffmpeg) and sends its parameters on. docs/tracking.md.
#include "face_tracker.h"
#include "fit_doubt.h"
#include "fit_model.h"
#include "track_outputs.h"

#include "convert.h"
#include "error.h"
#include "libcamera_source.h"
#include "params.h"
#include "replay_source.h"
#include "v4l2_source.h"
#include "y4m_source.h"
#include "avatar_stream_io.h"

#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <deque>
#include <sys/stat.h>
#include <ctime>
#include <cstdio>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace cap = aam::capture;
using Clock = std::chrono::steady_clock;

struct Args {
    std::string model, device, camera, replay, input;
    std::string osc, params_out, sequence_out, timing_out, overlay, landmarks_out, plot, stream, stream_file;
    aamrt::StreamSettings stream_settings;  // the format's defaults unless given
    bool stream_light = true;               // send the light the face is seen in
    double light_smoothing = 0;             // seconds: time constant of the light sent
    aam::track::DoubtLimits doubt;          // fits held, not sent, although converged
    std::string solver = "project-out", channels = "luminance";
    double fps = -1;         // -1: not given; > 0: the stream's rate, files paced at it, asked of a camera; 0: no pacing
    long max_frames = 0;     // 0: every frame
    double lost_residual = 0;
    int verbose = 0;
};

void installSignalHandlers()
{
    cap::stopOnSignals();
    std::signal(SIGPIPE, SIG_IGN);  // a closed output pipe is a write error with a message
}

void check(const cap::Status& s)
{
    if (!s.isOk())
        aam::fail(s.message());
}

bool isCamera(const Args& a)
{
    return !a.device.empty() || !a.camera.empty();
}

// A Y4M input that is not a regular file (a pipe from ffmpeg, a FIFO, a socket): it gives frames
// as fast as its writer makes them, so without --fps it is tracked at its own rate.
bool isPipedInput(const Args& a)
{
    if (a.input.empty())
        return false;
    struct stat st {};
    const int r = a.input == "-" ? ::fstat(0, &st) : ::stat(a.input.c_str(), &st);
    return r == 0 && !S_ISREG(st.st_mode);
}

std::unique_ptr<cap::FrameSource> openSource(const Args& a)
{
    const int given = int(!a.device.empty()) + int(!a.camera.empty()) + int(!a.replay.empty()) + int(!a.input.empty());
    if (given != 1)
        aam::fail("give one input: --device, --camera, --replay or --input");
    std::unique_ptr<cap::FrameSource> source;
    const double ask = a.fps > 0 ? a.fps : 0;
    if (!a.input.empty()) {
        check(cap::openY4m(a.input, source));
    } else if (!a.replay.empty()) {
        check(cap::openRecording(a.replay, cap::ReplayPace::Fast, source));
    } else if (!a.camera.empty()) {
#ifdef AAM_HAVE_LIBCAMERA
        cap::LibcameraRequest request;
        request.camera = a.camera;
        request.fps = ask;
        check(cap::openLibcamera(request, source));
#else
        aam::fail("--camera needs libcamera, which this build does not have (use --device)");
#endif
    } else {
        cap::V4l2Request request;
        request.device = a.device;
        request.fps = ask;
        check(cap::openV4l2(request, source));
    }
    return source;
}

// The frame as the model wants it: RGB for a colour model, grey for a grey one.
cv::Mat toModelImage(const cap::FrameSource& source, const cap::Frame& frame, int channels, cv::Mat& scratch)
{
    const cap::FrameFormat& format = source.format();
    if (cap::isCompressed(format.fourcc)) {
        scratch = cv::imdecode(frame.payload, channels == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
        if (scratch.empty())
            aam::fail(source.name() + ": frame " + std::to_string(frame.sequence) + " is not a readable JPEG");
        if (channels == 3)
            cv::cvtColor(scratch, scratch, cv::COLOR_BGR2RGB);
        return scratch;
    }
    check(cap::convertFrame(format, frame, channels == 1 ? cap::ImageKind::Grey : cap::ImageKind::Natural, scratch));
    if (channels == 3 && scratch.channels() == 1)
        cv::cvtColor(scratch, scratch, cv::COLOR_GRAY2RGB);  // a mono video fits a colour model's luminance
    return scratch;
}

// The avatar stream (docs/avatar-stream.md) to a UDP receiver or a file, named by the model's
// fingerprint so that it drives this person's face only. Opened at the first frame: the header
// carries the frame's size, which the pose is in.
class StreamOutput {
public:
    StreamOutput(const Args& a, const aam::AamModel& model, double fps, double lost_residual)
        : args_(a), doubt_(a.doubt, aam::fit::boundingBox(model.frame.mean_shape).width, lost_residual), fps_(fps)
    {
        const aam::Vec sd = model.appearanceSd();
        for (Eigen::Index i = 0; i < sd.size(); ++i)
            sd_.push_back(float(sd[i]));
        c_.resize(sd_.size());
    }
    void send(const aam::track::TrackedFrame& t, int width, int height)
    {
        if (!opened_)
            open(width, height);
        if (!t.fit.converged) {
            // The slot is kept, flagged: the receiver shows the face before it again, and a
            // recorded call stays as long as its source.
            if (!sink_.sendHeld())
                aam::fail(sink_.error());
            have_light_ = false;  // the face comes back in a light of its own
            doubt_.forget();
            return;
        }
        if (doubt_.doubtful(t)) {
            if (!sink_.sendHeld())
                aam::fail(sink_.error());
            return;
        }
        for (std::size_t i = 0; i < c_.size(); ++i)
            c_[i] = float(t.params.c[Eigen::Index(i)]);
        aamrt::Pose pose;
        pose.scale = float(t.pose.scale), pose.rotation = float(t.pose.rotation);
        pose.tx = float(t.pose.tx), pose.ty = float(t.pose.ty);
        const aamrt::Light light = smoothLight(t.light);
        if (!sink_.send(c_.data(), int(c_.size()), pose, args_.stream_light ? &light : nullptr))
            aam::fail(sink_.error());
    }
    void finish()
    {
        if (opened_ && !sink_.close())
            aam::fail(sink_.error());
    }
    const aam::stream::AvatarStreamSink& sink() const { return sink_; }
    const aam::track::FitDoubt& doubt() const { return doubt_; }

private:
    // The light as measured jitters from frame to frame with the expression and the fit (a
    // mouth opening darkens the texture as a dimmer light would); light itself changes slowly.
    // An exponential average over light_smoothing seconds keeps what is light.
    aamrt::Light smoothLight(const aam::ChannelLight& measured)
    {
        const double tau = args_.light_smoothing * (fps_ > 0 ? fps_ : 25.0);
        const double k = have_light_ && tau > 0 ? 1.0 - std::exp(-1.0 / tau) : 1.0;
        for (int ch = 0; ch < 3; ++ch) {
            light_.gain[ch] += k * (measured.gain[ch] - light_.gain[ch]);
            light_.offset[ch] += k * (measured.offset[ch] - light_.offset[ch]);
        }
        have_light_ = true;
        aamrt::Light out;
        for (int ch = 0; ch < 3; ++ch)
            out.gain[ch] = float(light_.gain[ch]), out.offset[ch] = float(light_.offset[ch]);
        return out;
    }

    void open(int width, int height)
    {
        aamrt::StreamSettings s;
        s.model_id = aamrt::modelFingerprint(sd_.data(), int(sd_.size()));
        s.mode_count = int(sd_.size());
        s.frame_rate = float(fps_);
        s.frame_width = width, s.frame_height = height;
        s.q = args_.stream_settings.q;
        s.key_interval = args_.stream_settings.key_interval;
        s.frames_per_packet = args_.stream_settings.frames_per_packet;
        s.packet_version = args_.stream_settings.packet_version;
        s.translation_step = args_.stream_settings.translation_step;
        s.rotation_step = args_.stream_settings.rotation_step;
        s.log_scale_step = args_.stream_settings.log_scale_step;
        const bool ok = args_.stream.empty() ? sink_.openFile(args_.stream_file.c_str(), s, sd_.data())
                                             : sink_.openUdp(args_.stream.c_str(), s, sd_.data());
        if (!ok)
            aam::fail(sink_.error());
        opened_ = true;
    }

    const Args& args_;
    aam::ChannelLight light_;
    bool have_light_ = false;
    aam::track::FitDoubt doubt_;
    double fps_;
    std::vector<float> sd_, c_;
    aam::stream::AvatarStreamSink sink_;
    bool opened_ = false;
};

// One line a frame for latency measurements: the frame's index, whether it was tracked (and so
// sent), and CLOCK_MONOTONIC nanoseconds when it had arrived (read whole from the source) and when
// its outputs were sent. The same clock as a receiver's on this machine.
class TimingLog {
public:
    explicit TimingLog(const std::string& path)
    {
        if (!file_.open(path.c_str()))
            aam::fail(file_.error());
        const char header[] = "# frame tracked arrived_ns sent_ns (CLOCK_MONOTONIC)\n";
        write(header, sizeof header - 1);
    }
    static std::int64_t now()
    {
        timespec t{};
        clock_gettime(CLOCK_MONOTONIC, &t);
        return std::int64_t(t.tv_sec) * 1000000000 + t.tv_nsec;
    }
    void add(long frame, bool tracked, std::int64_t arrived, std::int64_t sent)
    {
        char line[96];
        const int n = std::snprintf(line, sizeof line, "%ld %d %lld %lld\n", frame, tracked ? 1 : 0, (long long)arrived,
                                    (long long)sent);
        write(line, std::size_t(n));
    }
    void finish()
    {
        if (!file_.commit())
            aam::fail(file_.error());
    }

private:
    void write(const char* data, std::size_t size)
    {
        if (!file_.write(data, size))
            aam::fail(file_.error());
    }
    aam::output::OutputFile file_;
};

// The outputs that failed while tracking (a full disk, a closed pipe): each is dropped with its
// message while the others go on, so one lost file does not take the rest with it. The run
// still fails, saying what was lost.
class OutputLosses {
public:
    // `step(output)` while the output is still there; a step that throws drops it (an unfinished
    // file's temporary is removed: the target keeps what it had).
    template <class Output, class Step>
    void run(std::optional<Output>& output, Step&& step)
    {
        if (!output)
            return;
        try {
            step(*output);
        } catch (const aam::Error& e) {
            messages_.emplace_back(e.what());
            output.reset();
        }
    }
    bool any() const { return !messages_.empty(); }
    void report() const
    {
        for (const std::string& m : messages_)
            std::fprintf(stderr, "aam-track: %s (that output is lost; the others were written)\n", m.c_str());
    }

private:
    std::vector<std::string> messages_;
};

struct Totals {
    long frames = 0, tracked = 0, lost = 0, reinitialisations = 0;
    double milliseconds = 0, worst_ms = 0, residual_sum = 0;
};

void printFrame(long index, const aam::track::TrackedFrame& t)
{
    std::fprintf(stderr, "frame %ld: %s, residual %.3f, %d iterations, %.2f ms (fit %.2f), start %s%s\n", index,
                 t.fit.converged ? "tracked" : "lost", t.fit.residual, t.fit.iterations, t.milliseconds, t.fit.times.total,
                 aam::track::startName(t.start), t.reinitialised ? " (re-initialised)" : "");
}

struct FrameRate {
    double fps = 25;
    std::string why;
};

// The stream's frame rate: --fps for a file or a pipe; a camera's negotiated rate (what it
// made of --fps, if asked); the source's own (a Y4M's F, a recording's timestamps); for a camera
// that does not say, measured from its first frames' timestamps (read ahead into `ahead`: about
// three frame times at the start); else 25.
FrameRate chooseFrameRate(const Args& a, cap::FrameSource& source, std::deque<std::pair<cap::Frame, std::int64_t>>& ahead,
                          std::string& source_error)
{
    const double own = source.frameRate();
    if (a.fps > 0 && !(isCamera(a) && own > 0))
        return {a.fps, "--fps"};
    if (own > 0)
        return {own, isCamera(a) ? "the camera's negotiated rate" + std::string(a.fps > 0 ? ", asked --fps" : "")
                                 : !a.replay.empty() ? "the recording's timestamps" : "the Y4M header's F"};
    if (a.fps > 0)
        return {a.fps, "--fps; the camera does not say its rate"};
    if (isCamera(a)) {
        constexpr std::size_t kFrames = 4;
        std::vector<std::uint64_t> stamps;
        while (ahead.size() < kFrames) {
            cap::Frame frame;
            const cap::Status s = source.next(frame);
            if (!s.isOk()) {
                if (s.isError())
                    source_error = s.message();
                break;
            }
            stamps.push_back(frame.timestampNs);
            ahead.emplace_back(std::move(frame), TimingLog::now());
        }
        const double measured = cap::rateFromTimestamps(stamps.data(), stamps.size());
        if (measured > 0)
            return {measured, "measured from the camera's first " + std::to_string(stamps.size()) + " frames"};
        return {25, "the camera does not say its rate and its first frames' timestamps do not tell: 25, the default"};
    }
    return {25, "the source does not say its rate: 25, the default"};
}

int runTrack(const Args& a)
{
    const aam::AamModel model = aam::loadModel(a.model);
    aam::cli::Fitting fitting = aam::cli::makeFitting(model, a.solver, a.channels);
    if (a.lost_residual > 0)
        fitting.options.lost_residual = a.lost_residual;
    std::unique_ptr<cap::FrameSource> source = openSource(a);
    const double lost_residual = fitting.options.lost_residual;
    aam::track::FaceTracker tracker(model, std::move(fitting));
    check(source->start());
    installSignalHandlers();
    // The first frames, read ahead when the rate must be measured from their timestamps.
    std::deque<std::pair<cap::Frame, std::int64_t>> ahead;
    std::string source_error;
    const FrameRate rate = chooseFrameRate(a, *source, ahead, source_error);
    const double fps = rate.fps;
    // Files are read as fast as possible (scripts rely on it) unless --fps paces them; a pipe
    // is tracked at its own rate unless --fps 0 says otherwise; a camera paces itself.
    const double pace = isCamera(a) ? 0 : a.fps > 0 ? a.fps : a.fps < 0 && isPipedInput(a) ? fps : 0;
    if (a.verbose > 0) {
        std::fprintf(stderr, "aam-track: frame rate %.3f fps (%s)", fps, rate.why.c_str());
        if (pace > 0)
            std::fprintf(stderr, "; input paced at %.3f fps%s", pace,
                         a.fps > 0 ? " (--fps)" : " (a pipe is tracked at its own rate: --fps 0 reads it as fast as it comes)");
        std::fprintf(stderr, "\n");
    }
    std::optional<aam::track::OscSender> osc;
    std::optional<aam::track::ParamsWriter> params, sequence;
    std::optional<aam::track::OverlayWriter> overlay;
    std::optional<aam::track::LandmarksWriter> landmarks;
    std::optional<aam::track::ResidualPlot> plot;
    std::optional<StreamOutput> stream;
    std::optional<TimingLog> timing;
    if (!a.timing_out.empty())
        timing.emplace(a.timing_out);
    if (!a.stream.empty() && !a.stream_file.empty())
        aam::fail("give --stream or --stream-file, not both");
    if (!a.stream.empty() || !a.stream_file.empty())
        stream.emplace(a, model, fps, lost_residual);
    if (!a.osc.empty())
        osc.emplace(a.osc);
    if (!a.params_out.empty())
        params.emplace(a.params_out);
    if (!a.sequence_out.empty())
        sequence.emplace(a.sequence_out, true);
    if (!a.overlay.empty())
        overlay.emplace(a.overlay, fps);
    if (!a.landmarks_out.empty())
        landmarks.emplace(a.landmarks_out);
    if (!a.plot.empty())
        plot.emplace(a.plot, lost_residual);
    tracker.setParamsNeeded(osc || stream || params || sequence);

    Totals totals;
    OutputLosses losses;
    cap::Frame frame;
    cv::Mat image;
    const auto begin = Clock::now();
    Clock::time_point first_arrival;
    while (a.max_frames == 0 || totals.frames < a.max_frames) {
        std::int64_t arrived = 0;
        if (!ahead.empty()) {
            frame = std::move(ahead.front().first);
            arrived = ahead.front().second;
            ahead.pop_front();
        } else {
            if (!source_error.empty())  // met while the first frames were read ahead
                break;
            const cap::Status s = source->next(frame);
            if (s.isEnd() || s.isInterrupted())
                break;
            if (!s.isOk()) {
                // A camera that vanished or a stream cut short: what was tracked until then is kept
                // (the outputs are completed below), and the run still fails.
                source_error = s.message();
                break;
            }
            arrived = TimingLog::now();
        }
        if (totals.frames == 0)
            first_arrival = Clock::now();
        const cv::Mat& rgb = toModelImage(*source, frame, model.channels, image);
        const aam::track::TrackedFrame t = tracker.track(rgb);
        ++totals.frames;
        totals.milliseconds += t.milliseconds;
        totals.worst_ms = std::max(totals.worst_ms, t.milliseconds);
        totals.reinitialisations += t.reinitialised ? 1 : 0;
        if (t.fit.converged) {
            ++totals.tracked;
            totals.residual_sum += t.fit.residual;
        } else {
            ++totals.lost;
        }
        const long index = totals.frames - 1;
        if (osc)
            osc->send(t, rgb.cols, rgb.rows);
        losses.run(stream, [&](StreamOutput& o) { o.send(t, rgb.cols, rgb.rows); });
        losses.run(timing, [&](TimingLog& o) { o.add(index, t.fit.converged, arrived, TimingLog::now()); });
        losses.run(params, [&](aam::track::ParamsWriter& o) { o.write(t); });
        losses.run(sequence, [&](aam::track::ParamsWriter& o) { o.write(t); });
        losses.run(overlay, [&](aam::track::OverlayWriter& o) { o.write(model, rgb, t); });
        losses.run(landmarks, [&](aam::track::LandmarksWriter& o) { o.write(index, t); });
        if (plot)
            plot->add(t);
        if (a.verbose > 0)
            printFrame(totals.frames - 1, t);
        // The next frame no sooner than its time after the first one's arrival: the timeline is
        // the source's (a slow frame is caught up, not carried forward).
        if (pace > 0 && !cap::stopRequested())
            std::this_thread::sleep_until(first_arrival + std::chrono::duration_cast<Clock::duration>(
                                                              std::chrono::duration<double>(double(totals.frames) / pace)));
    }
    source->stop();
    losses.run(params, [](aam::track::ParamsWriter& o) { o.finish(); });
    losses.run(sequence, [](aam::track::ParamsWriter& o) { o.finish(); });
    losses.run(stream, [](StreamOutput& o) { o.finish(); });
    losses.run(timing, [](TimingLog& o) { o.finish(); });
    losses.run(overlay, [](aam::track::OverlayWriter& o) { o.finish(); });
    losses.run(landmarks, [](aam::track::LandmarksWriter& o) { o.finish(); });
    losses.run(plot, [&](aam::track::ResidualPlot& o) { o.write(source->name()); });
    const double wall = std::chrono::duration<double>(Clock::now() - begin).count();
    std::fprintf(stderr,
                 "aam-track: %ld frames from %s: %ld tracked, %ld lost, %ld re-initialisations; mean residual %.3f; "
                 "%.2f ms a frame tracking (worst %.2f), %.1f frames a second overall\n",
                 totals.frames, source->name().c_str(), totals.tracked, totals.lost, totals.reinitialisations,
                 totals.tracked ? totals.residual_sum / double(totals.tracked) : 0.0,
                 totals.frames ? totals.milliseconds / double(totals.frames) : 0.0, totals.worst_ms,
                 wall > 0 ? double(totals.frames) / wall : 0.0);
    if (stream) {
        const auto& e = stream->sink().encoder();
        const double seconds = double(totals.frames) / fps;
        std::fprintf(stderr, "aam-track: avatar stream: %llu frames (%llu held) in %llu packets, %llu payload bytes (%.0f bits a frame, %.2f kbit/s at %.3g fps)\n",
                     (unsigned long long)e.framesAdded(), (unsigned long long)e.framesHeld(), (unsigned long long)e.packetsMade(),
                     (unsigned long long)e.payloadBytes(), e.framesAdded() ? 8.0 * double(e.payloadBytes()) / double(e.framesAdded()) : 0.0,
                     seconds > 0 ? 8.0 * double(e.payloadBytes()) / seconds / 1000.0 : 0.0, fps);
        const auto& d = stream->doubt();
        if (d.jumpCount() + d.residualCount() > 0)
            std::fprintf(stderr,
                         "aam-track: avatar stream: %ld converged fits held as doubtful (%ld jumps no face makes in a "
                         "frame, %ld residuals near the lost threshold)\n",
                         d.jumpCount() + d.residualCount(), d.jumpCount(), d.residualCount());
    }
    if (osc && osc->failed() > 0)
        std::fprintf(stderr, "aam-track: %ld OSC frames could not be sent to %s\n", osc->failed(), a.osc.c_str());
    losses.report();
    if (!source_error.empty()) {
        std::fprintf(stderr, "aam-track: %s (the %ld frames before it are in the outputs)\n", source_error.c_str(),
                     totals.frames);
        return 1;
    }
    if (losses.any())
        return 1;
    return cap::stopRequested() ? 130 : 0;
}

}  // namespace

int main(int argc, char** argv)
{
    CLI::App app{"aam-track: tracks a model's face through camera frames or a Y4M video and sends its parameters"};
    Args a;
    app.add_option("model", a.model, "the float model (aam train)")->required();
    app.add_option("--device", a.device, "a V4L2 capture device, e.g. /dev/video0");
    app.add_option("--camera", a.camera, "a libcamera camera: its index or id");
    app.add_option("--replay", a.replay, "a recording made by aam-capture --record");
    app.add_option("--input", a.input, "a Y4M video file, or - for a Y4M stream on stdin (ffmpeg -f yuv4mpegpipe)");
    app.add_option("--osc", a.osc, "send /aam/c and /aam/pose to HOST:PORT over UDP");
    app.add_option("--stream", a.stream, "send the avatar stream to HOST:PORT over UDP (aam-play --input stream:PORT)");
    app.add_option("--stream-file", a.stream_file, "write the avatar stream to a file (.aams; - for stdout)");
    app.add_option("--stream-q", a.stream_settings.q, "the stream's quantiser (docs/avatar-stream.md)")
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
    app.add_option("--translation-step", a.stream_settings.translation_step, "the stream's pose step in pixels")
        ->capture_default_str()
        ->check(CLI::Range(0.001, 65.0));
    app.add_option("--rotation-step", a.stream_settings.rotation_step, "the stream's rotation step in radians")
        ->capture_default_str()
        ->check(CLI::Range(0.00001, 0.65));
    app.add_option("--scale-step", a.stream_settings.log_scale_step, "the stream's step of ln(scale)")
        ->capture_default_str()
        ->check(CLI::Range(0.00001, 0.65));
    app.add_option("--stream-version", a.stream_settings.packet_version,
                   "the stream's packet version: 1 for players older than the light (no light, no held frames)")
        ->capture_default_str()
        ->check(CLI::Range(1, 2));
    app.add_option("--frames-per-packet", a.stream_settings.frames_per_packet,
                   "frames bundled into a packet: fewer header bytes, (N-1) frames more latency")
        ->capture_default_str()
        ->check(CLI::Range(1, 8));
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
    app.add_flag("-v,--verbose", a.verbose, "print every frame: tracked or lost, residual, time, start");
    CLI11_PARSE(app, argc, argv);
    // Past a file size limit (ulimit -f) a write fails with EFBIG, which drops that output only,
    // instead of the signal killing the run with every output's temporary left behind.
    std::signal(SIGXFSZ, SIG_IGN);
    try {
        return runTrack(a);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "aam-track: %s\n", e.what());
        return 1;
    }
}
