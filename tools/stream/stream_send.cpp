// aam-stream-send: a parameter sequence (tools/stream/param_sequence.h: c, then optionally the
// pose, one frame a line) as an avatar stream, into a stream file or over UDP at the frame rate.
// For trying aam-play's stream inputs without a tracker, and for checks across machines.
//
//   aam-stream-send --model M.aamq PARAMS (-o F.aams | --udp HOST:PORT) [--fps 25] [--q 0.08]
//                   [--frames-per-packet N] [--key-interval N] [--frame WxH] [--interpolate N] [--loop]
#include "aamrt/avatar_stream.h"
#include "aamrt/model.h"
#include "aamq_file.h"
#include "avatar_stream_io.h"
#include "param_sequence.h"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

int main(int argc, char** argv)
{
    std::string model_path, params, output, udp, frame_size = "640x480";
    aamrt::StreamSettings s;
    int interpolate = 1;
    bool loop = false;
    CLI::App app{"aam-stream-send: a parameter sequence as an avatar stream, into a file or over UDP at --fps. "
                 "PARAMS: one frame a line, c_1..c_m and optionally scale rotation tx ty (the sender's pixels; "
                 "without them the face fills --frame). docs/avatar-stream.md has the format."};
    app.add_option("--model", model_path, "the exported model (.aamq)")->required();
    app.add_option("params", params, "the parameter sequence")->required();
    auto* file = app.add_option("-o", output, "write a stream file (- for stdout)");
    auto* net = app.add_option("--udp", udp, "send to HOST:PORT at --fps");
    file->excludes(net);
    app.add_option("--fps", s.frame_rate, "frames a second")->capture_default_str()->check(CLI::Range(0.01f, 655.0f));
    app.add_option("--q", s.q, "the quantiser")->capture_default_str()->check(CLI::Range(0.001f, 8.0f));
    app.add_option("--frames-per-packet", s.frames_per_packet, "frames bundled into a packet")
        ->capture_default_str()->check(CLI::Range(1, 8));
    app.add_option("--key-interval", s.key_interval, "a key frame every N frames")
        ->capture_default_str()->check(CLI::Range(1, 65535));
    app.add_option("--frame", frame_size, "the sender's frame WxH, which the pose is in")->capture_default_str();
    app.add_option("--interpolate", interpolate, "frames made between two lines, the first included")
        ->capture_default_str()->check(CLI::Range(1, 1000));
    app.add_flag("--loop", loop, "with --udp: send the sequence again and again until interrupted");
    CLI11_PARSE(app, argc, argv);
    char tail = 0;
    if (std::sscanf(frame_size.c_str(), "%dx%d%c", &s.frame_width, &s.frame_height, &tail) != 2 || s.frame_width < 1 ||
        s.frame_height < 1 || s.frame_width > 65535 || s.frame_height > 65535) {
        std::fprintf(stderr, "aam-stream-send: --frame takes WxH (1..65535 each), not '%s'\n", frame_size.c_str());
        return 2;
    }
    if (output.empty() == udp.empty()) {
        std::fprintf(stderr, "aam-stream-send: one of -o or --udp is required\n");
        return 2;
    }

    aamrt::host::HostedModel hosted;
    if (!aamrt::host::loadAamqFile("aam-stream-send", model_path.c_str(), aamrt::host::HostedUse::Decode, hosted))
        return 1;
    const aamrt::Model& model = hosted.model;
    std::vector<float> sd;
    for (int i = 0; i < model.modeCount(); ++i)
        sd.push_back(model.modeSd(i));
    s.model_id = aamrt::modelFingerprint(model);
    s.mode_count = model.modeCount();

    std::vector<aam::stream::ParamFrame> frames;
    std::string error;
    if (!aam::stream::readParamSequence(params, model.modeCount(), frames, error))
        return std::fprintf(stderr, "aam-stream-send: %s\n", error.c_str()), 1;
    frames = aam::stream::interpolateSequence(frames, interpolate);
    const aamrt::Pose fill = aamrt::defaultPose(model, s.frame_width, s.frame_height);

    aamrt::host::AvatarStreamSink sink;
    if (!(udp.empty() ? sink.openFile(output.c_str(), s, sd.data()) : sink.openUdp(udp.c_str(), s, sd.data())))
        return std::fprintf(stderr, "aam-stream-send: %s\n", sink.error()), 1;
    const auto interval = std::chrono::duration<double>(1.0 / double(s.frame_rate));
    auto due = std::chrono::steady_clock::now();
    std::uint64_t sent = 0;
    do {
        for (const auto& frame : frames) {
            if (!sink.send(frame.c.data(), int(frame.c.size()), frame.has_pose ? frame.pose : fill))
                return std::fprintf(stderr, "aam-stream-send: %s\n", sink.error()), 1;
            ++sent;
            if (!udp.empty()) {
                due += std::chrono::duration_cast<std::chrono::steady_clock::duration>(interval);
                std::this_thread::sleep_until(due);
            }
        }
    } while (loop && !udp.empty());
    if (!sink.close())
        return std::fprintf(stderr, "aam-stream-send: %s\n", sink.error()), 1;
    const aamrt::StreamEncoder& e = sink.encoder();
    std::fprintf(stderr, "aam-stream-send: %llu frames in %llu packets, %llu bytes (%.1f bits a frame, %.2f kbit/s at %g fps) to %s\n",
                 (unsigned long long)sent, (unsigned long long)e.packetsMade(), (unsigned long long)e.payloadBytes(),
                 8.0 * double(e.payloadBytes()) / double(sent),
                 8.0 * double(e.payloadBytes()) / double(sent) * double(s.frame_rate) / 1000.0, double(s.frame_rate),
                 udp.empty() ? output.c_str() : udp.c_str());
    return 0;
}
