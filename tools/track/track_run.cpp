#include "track_run.h"

#include "expression_apart.h"
#include "face_tracker.h"
#include "fit_doubt.h"
#include "fit_model.h"
#include "stream_output.h"
#include "track_outputs.h"

#include "frame_image.h"
#include "error.h"
#include "params.h"
#include "source_choice.h"
#include "avatar_stream_io.h"

#include <chrono>
#include <csignal>
#include <deque>
#include <sys/stat.h>
#include <ctime>
#include <cstdio>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace aam::track {

namespace {

namespace cap = aam::capture;
using Clock = std::chrono::steady_clock;

// SIGINT and SIGTERM end the run cleanly (outputs closed, the summary printed); a closed output
// pipe is a write error with a message, not a signal.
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

bool isCamera(const TrackArgs& a)
{
    return !a.device.empty() || !a.camera.empty();
}

// A Y4M input that is not a regular file (a pipe from ffmpeg, a FIFO, a socket): it gives frames
// as fast as its writer makes them, so without --fps it is tracked at its own rate.
bool isPipedInput(const TrackArgs& a)
{
    if (a.input.empty())
        return false;
    struct stat st {};
    const int r = a.input == "-" ? ::fstat(0, &st) : ::stat(a.input.c_str(), &st);
    return r == 0 && !S_ISREG(st.st_mode);
}

std::unique_ptr<cap::FrameSource> openSource(const TrackArgs& a)
{
    cap::SourceChoice choice;
    choice.y4m = a.input;
    choice.recording = a.replay;
    choice.camera = a.camera;
    choice.device = a.device;
    choice.fps = a.fps > 0 ? a.fps : 0;
    if (cap::sourcesNamed(choice) != 1)
        aam::fail("give one input: --device, --camera, --replay or --input");
    std::unique_ptr<cap::FrameSource> source;
    check(cap::openChosenSource(choice, source));
    return source;
}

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

void printFrame(long index, const TrackedFrame& t)
{
    std::fprintf(stderr, "frame %ld: %s, residual %.3f, %d iterations, %.2f ms (fit %.2f), start %s%s\n", index,
                 t.fit.converged ? "tracked" : "lost", t.fit.residual, t.fit.iterations, t.milliseconds, t.fit.times.total,
                 startName(t.start), t.reinitialised ? " (re-initialised)" : "");
}

struct FrameRate {
    double fps = 25;
    std::string why;
};

// The stream's frame rate: --fps for a file or a pipe; a camera's negotiated rate (what it
// made of --fps, if asked); the source's own (a Y4M's F, a recording's timestamps); for a camera
// that does not say, measured from its first frames' timestamps (read ahead into `ahead`: about
// three frame times at the start); else 25.
FrameRate chooseFrameRate(const TrackArgs& a, cap::FrameSource& source, std::deque<std::pair<cap::Frame, std::int64_t>>& ahead,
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

}  // namespace


int runTrack(const TrackArgs& a)
{
    const aam::AamModel model = aam::loadModel(a.model);
    aam::fit::Fitting fitting = aam::fit::makeFitting(model, a.solver, a.channels);
    if (a.lost_residual > 0)
        fitting.options.lost_residual = a.lost_residual;
    if (a.shape3d_weight >= 0)
        aam::fit::setShape3dWeight(fitting, model, a.model, a.shape3d_weight);
    std::unique_ptr<cap::FrameSource> source = openSource(a);
    const double lost_residual = fitting.options.lost_residual;
    if (a.verbose > 0 && fitting.options.shape3d_weight > 0)
        std::fprintf(stderr, "aam-track: the 2D+3D constraint at weight %g (%s)\n", fitting.options.shape3d_weight,
                     a.shape3d_weight >= 0 ? "--shape3d-weight" : "the model's own; --shape3d-weight 0 turns it off");
    FaceTracker tracker(model, std::move(fitting));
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
    std::optional<OscSender> osc;
    std::optional<ParamsWriter> params, sequence;
    std::optional<OverlayWriter> overlay;
    std::optional<LandmarksWriter> landmarks;
    std::optional<ResidualPlot> plot;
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
        landmarks.emplace(a.landmarks_out, tracker.hasHeadAngles());
    if (!a.plot.empty())
        plot.emplace(a.plot, lost_residual);
    tracker.setParamsNeeded(osc || stream || params || sequence);
    tracker.setLightNeeded(stream && a.stream_light && streamPacketVersion(a) >= 2);
    tracker.setHeadNeeded(tracker.hasHeadAngles() && (osc || landmarks || (stream && stream->sendsHeadAngles())));
    if (a.frontal_c && !tracker.hasHeadAngles())
        aam::fail(a.model + ": --frontal-c needs a model with a 3D shape (aam train --3d)");
    if (a.frontal_c && !aam::pose3d::hasCByAngles(model))
        aam::fail(a.model + ": --frontal-c needs a model that learnt c's change with the head's angles, which this "
                            "one, trained before it did, has not: train or build it again with --3d");
    if (a.frontal_c && stream && streamPacketVersion(a) < 4)
        aam::fail("--frontal-c sends the expression apart from the pose, which only packet version 4 and later can say (an "
                  "older player would draw the face straight on whatever way it turned): leave out --stream-version " +
                  std::to_string(a.stream_version));
    tracker.setFrontalParams(a.frontal_c);

    Totals totals;
    OutputLosses losses;
    cap::Frame frame;
    cv::Mat rgb;  // the frame as the model reads it (grey for a grey model), reused frame to frame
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
        check(cap::modelImage(*source, frame, model.channels, rgb));
        const TrackedFrame t = tracker.track(rgb);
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
        losses.run(params, [&](ParamsWriter& o) { o.write(t); });
        losses.run(sequence, [&](ParamsWriter& o) { o.write(t); });
        losses.run(overlay, [&](OverlayWriter& o) { o.write(model, rgb, t); });
        losses.run(landmarks, [&](LandmarksWriter& o) { o.write(index, t); });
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
    losses.run(params, [](ParamsWriter& o) { o.finish(); });
    losses.run(sequence, [](ParamsWriter& o) { o.finish(); });
    losses.run(stream, [](StreamOutput& o) { o.finish(); });
    losses.run(timing, [](TimingLog& o) { o.finish(); });
    losses.run(overlay, [](OverlayWriter& o) { o.finish(); });
    losses.run(landmarks, [](LandmarksWriter& o) { o.finish(); });
    losses.run(plot, [&](ResidualPlot& o) { o.write(source->name()); });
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

}  // namespace aam::track
