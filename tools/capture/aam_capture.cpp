// aam-capture: collects training frames from a camera (V4L2 or libcamera) or a recording into
// PNG files and a manifest, and records raw frames for later replay. See docs/capture.md.
#include "capture_session.h"
#include "log.h"
#include "replay_source.h"
#include "source_choice.h"
#include "v4l2_source.h"
#ifdef AAM_HAVE_LIBCAMERA
#include "libcamera_source.h"
#endif

#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>

namespace {

using namespace aam::capture;

struct Options {
    bool list = false, list_all = false;
    std::string device, camera, replay, replayRaw;
    unsigned width = 0, height = 0;
    double fps = 0;
    std::string format;
    unsigned count = 0, every = 1, buffers = 4;
    int timeoutMs = 5000;
    std::string record, out;
    bool realtime = false, grey = false, still = false, quiet = false;
    int verbose = 0;
};


std::string fpsList(const std::vector<double>& fps)
{
    std::string text;
    for (double f : fps) {
        char number[32];
        std::snprintf(number, sizeof number, "%s%.4g", text.empty() ? "" : ", ", f);
        text += number;
    }
    return text.empty() ? "" : " @ " + text + " fps";
}

// `all`: also the formats aam-capture cannot convert (vivid lists about 400 lines of them).
void printDevice(const V4l2DeviceInfo& device, bool all)
{
    std::printf("%s: %s (driver %s, %s)%s\n", device.path.c_str(), device.card.c_str(), device.driver.c_str(),
                device.busInfo.c_str(), device.canCapture ? "" : " - not a capture device");
    int hidden = 0;
    for (const auto& format : device.formats) {
        if (!format.supported && !all) {
            ++hidden;
            continue;
        }
        std::printf("  %s '%s'%s\n", fourccName(format.fourcc).c_str(), format.description.c_str(),
                    format.supported ? "" : " (not supported by aam-capture)");
        for (const auto& size : format.sizes) {
            if (size.minWidth != size.width || size.minHeight != size.height)
                std::printf("    %ux%u to %ux%u%s\n", size.minWidth, size.minHeight, size.width, size.height,
                            fpsList(size.fps).c_str());
            else
                std::printf("    %ux%u%s\n", size.width, size.height, fpsList(size.fps).c_str());
        }
    }
    if (hidden)
        std::printf("  (%d more format%s aam-capture cannot use: --list-all shows them)\n", hidden,
                    hidden == 1 ? "" : "s");
}

int listSources(const Options& options)
{
    int failures = 0;
    if (!options.device.empty()) {
        V4l2DeviceInfo info;
        if (Status s = queryV4l2Device(options.device, info); !s.isOk()) {
            std::cerr << "aam-capture: error: " << s.message() << "\n";
            return 1;
        }
        printDevice(info, options.list_all);
        return 0;
    }
    const auto devices = listV4l2Devices();
    if (devices.empty())
        std::printf("V4L2: no devices (/dev/video0 to /dev/video63)\n");
    for (const auto& device : devices)
        printDevice(device, options.list_all);
#ifdef AAM_HAVE_LIBCAMERA
    std::vector<LibcameraInfo> cameras;
    if (Status s = listLibcameraCameras(cameras); !s.isOk()) {
        std::cerr << "aam-capture: error: " << s.message() << "\n";
        ++failures;
    } else if (cameras.empty()) {
        std::printf("libcamera: no cameras\n");
    } else {
        for (std::size_t i = 0; i < cameras.size(); ++i)
            std::printf("libcamera camera %zu: %s (%s)\n", i, cameras[i].id.c_str(), cameras[i].model.c_str());
    }
#else
    std::printf("libcamera: not built in\n");
#endif
    return failures ? 1 : 0;
}

Status parseFormat(const Options& options, std::uint32_t& fourcc)
{
    fourcc = 0;
    if (options.format.empty())
        return Status::ok();
    const auto parsed = parseFormatName(options.format);
    if (!parsed)
        return Status::error("unknown format '" + options.format + "' (use yuyv, mjpeg, grey, nv12, yu12, yuv444, rgb24 or bgr24)");
    fourcc = *parsed;
    return Status::ok();
}

Status openSource(const Options& options, std::unique_ptr<FrameSource>& source)
{
    SourceChoice choice;
    if (Status s = parseFormat(options, choice.fourcc); !s.isOk())
        return s;
    choice.recording = options.replay;
    choice.raw_dump = options.replayRaw;
    choice.camera = options.camera;
    choice.device = options.device;
    choice.width = options.width;
    choice.height = options.height;
    choice.fps = options.fps;
    choice.still = options.still;
    choice.buffers = options.buffers;
    choice.timeoutMs = options.timeoutMs;
    choice.pace = options.realtime ? ReplayPace::Recorded : ReplayPace::Fast;
    return openChosenSource(choice, source);
}

int capture(const Options& options)
{
    if ((options.width == 0) != (options.height == 0)) {
        std::cerr << "aam-capture: error: give --width and --height together\n";
        return 2;
    }
    SessionOptions session;
    session.count = options.count;
    session.every = options.every;
    session.outDir = options.out;
    session.recordPath = options.record;
    session.kind = options.grey ? ImageKind::Grey : ImageKind::Natural;
    if (Status s = checkOutputs(session); !s.isOk()) {  // before any camera time is spent
        std::cerr << "aam-capture: error: " << s.message() << "\n";
        return 1;
    }
    std::unique_ptr<FrameSource> source;
    if (Status s = openSource(options, source); !s.isOk()) {
        std::cerr << "aam-capture: error: " << s.message() << "\n";
        return 1;
    }
    log::info(source->name() + ": " + describe(source->format()));
    SessionResult result;
    stopOnSignals();
    const Status outcome = runSession(*source, session, result);
    // Only what is on disk under its name is reported (on stderr, as every message).
    if (result.folderOpened)
        log::summary("saved " + std::to_string(result.saved) + " frames (" + describe(source->format()) + ") to " +
                     options.out);
    if (result.recordingWritten) {
        char size[48];
        std::snprintf(size, sizeof size, "%.1f MB", double(result.recordedBytes) / 1e6);
        const std::string rate =
            dataRate(result.recordedBytes, result.firstTimestampNs, result.lastTimestampNs, result.recorded);
        log::summary("recorded " + std::to_string(result.recorded) + " frames to " + options.record + " (" + size +
                     (rate.empty() ? "" : ": " + rate) + ")");
    }
    if (!outcome.isOk()) {
        std::cerr << "aam-capture: error: " << outcome.message() << "\n";
        return 1;
    }
    if (options.count != 0 && (options.out.empty() ? result.recorded : result.saved) < options.count)
        log::warning(source->name() + " ended after " + std::to_string(result.received) + " frames, before " +
                     std::to_string(options.count) + " were saved");
    return 0;
}

// libcamera logs its own WARN and INFO lines (in colour, "No IPA found", pipeline probing) to
// stderr on every start, --list included: keep it to errors unless -v, or unless the user set
// LIBCAMERA_LOG_LEVELS (its own variable; read when its first CameraManager starts, later).
void quietLibcamera(bool verbose)
{
    if (!verbose)
        setenv("LIBCAMERA_LOG_LEVELS", "*:ERROR", 0);
}

}  // namespace

int main(int argc, char** argv)
{
    Options options;
    CLI::App app{"aam-capture: collect training frames from a camera (V4L2, libcamera) or a recording"};
    app.add_flag("--list,--list-devices,--list-cameras", options.list,
                 "List devices and cameras with the formats aam-capture can use");
    app.add_flag("--list-all", options.list_all, "List devices with every format they offer");
    auto* device = app.add_option("-d,--device", options.device, "V4L2 device (default /dev/video0)");
    auto* camera = app.add_option("--camera", options.camera, "libcamera camera: index or id (see --list)");
    auto* replay = app.add_option("--replay", options.replay, "Replay a recording made with --record");
    auto* raw = app.add_option("--replay-raw", options.replayRaw,
                               "Replay a raw dump from `v4l2-ctl --stream-to` (needs --format --width --height)");
    camera->excludes(device);
    replay->excludes(device, camera);
    raw->excludes(device, camera, replay);
    app.add_option("--width", options.width, "Frame width")->check(CLI::Range(1u, kMaxDimension));
    app.add_option("--height", options.height, "Frame height")->check(CLI::Range(1u, kMaxDimension));
    app.add_option("--fps,--framerate", options.fps, "Frame rate")->check(CLI::Range(0.1, 1000.0));
    app.add_option("-f,--format,--pixelformat", options.format, "yuyv, mjpeg, grey, nv12, yu12, yuv444, rgb24 or bgr24");
    app.add_option("-n,--count,--frames", options.count, "Frames to save (0: until the source ends or Ctrl-C)");
    app.add_option("--every", options.every, "Save every K-th frame")->check(CLI::PositiveNumber);
    app.add_option("--record", options.record, "Also record every frame received, raw, to FILE");
    app.add_option("-o,--out,--output", options.out, "Folder for the PNG (or JPEG) frames and manifest.csv");
    app.add_option("-t,--timeout", options.timeoutMs, "Error when no frame arrives for this many ms")
        ->check(CLI::Range(1, 3600000));
    app.add_option("--buffers", options.buffers, "V4L2 mmap buffers")->check(CLI::Range(2u, 32u));
    app.add_flag("--realtime", options.realtime, "Replay with the recorded timing (default: as fast as possible)");
    app.add_flag("--grey,--gray", options.grey, "Save grey images (the luma) instead of RGB");
    app.add_flag("--still", options.still, "libcamera: configure a still-capture stream instead of a viewfinder");
    app.add_flag("-v,--verbose", options.verbose, "More messages (repeat for debug)");
    app.add_flag("-q,--quiet", options.quiet, "Errors only");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    log::setVerbosity(options.quiet ? 0 : 1 + options.verbose);
    quietLibcamera(options.verbose > 0);
    if (options.list || options.list_all)
        return listSources(options);
    return capture(options);
}
