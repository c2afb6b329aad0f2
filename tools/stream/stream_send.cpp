// aam-stream-send: a parameter sequence (tools/stream/param_sequence.h: c, then optionally the
// pose, one frame a line) as an avatar stream, into a stream file or over UDP at the frame rate.
// For trying aam-play's stream inputs without a tracker, and for checks across machines.
//
//   aam-stream-send --model M.aamq PARAMS (-o F.aams | --udp HOST:PORT) [--fps 25] [--q 0.05]
//                   [--frames-per-packet N] [--key-interval N] [--frame WxH] [--interpolate N] [--loop]
#include "aamrt/avatar_stream.h"
#include "aamrt/model.h"
#include "aamq_file.h"
#include "avatar_stream_io.h"
#include "param_sequence.h"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

namespace {

const char* const kUsage =
    "usage: aam-stream-send --model M.aamq PARAMS (-o F.aams | --udp HOST:PORT) [--fps F] [--q Q]\n"
    "                       [--frames-per-packet N] [--key-interval N] [--frame WxH] [--interpolate N] [--loop]\n"
    "PARAMS: one frame a line, c_1..c_m and optionally scale rotation tx ty (the sender's pixels;\n"
    "without them the face fills --frame). -o writes a stream file (- for stdout); --udp sends at\n"
    "--fps (default 25), --loop until interrupted. docs/avatar-stream.md has the format.\n";

int usage(const char* problem)
{
    std::fprintf(stderr, "aam-stream-send: %s\n%s", problem, kUsage);
    return 2;
}

}  // namespace

int main(int argc, char** argv)
{
    std::string model_path, params, output, udp;
    aamrt::StreamSettings s;
    s.frame_width = 640;
    s.frame_height = 480;
    int interpolate = 1;
    bool loop = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
        auto number = [&](float& out) { return v && (out = std::strtof(argv[++i], nullptr), true); };
        float f = 0;
        if (a == "-h" || a == "--help")
            return std::fputs(kUsage, stdout), 0;
        else if (a == "--model" && v)
            model_path = argv[++i];
        else if (a == "-o" && v)
            output = argv[++i];
        else if (a == "--udp" && v)
            udp = argv[++i];
        else if (a == "--fps" && number(f))
            s.frame_rate = f;
        else if (a == "--q" && number(f))
            s.q = f;
        else if (a == "--frames-per-packet" && number(f))
            s.frames_per_packet = int(f);
        else if (a == "--key-interval" && number(f))
            s.key_interval = int(f);
        else if (a == "--interpolate" && number(f))
            interpolate = int(f);
        else if (a == "--loop")
            loop = true;
        else if (a == "--frame" && v) {
            if (std::sscanf(argv[++i], "%dx%d", &s.frame_width, &s.frame_height) != 2)
                return usage("--frame takes WxH");
        } else if (a[0] == '-' && a != "-")
            return usage(("unknown or incomplete option " + a).c_str());
        else if (params.empty())
            params = a;
        else
            return usage("one parameter file");
    }
    if (model_path.empty() || params.empty() || output.empty() == udp.empty())
        return usage("--model, PARAMS and one of -o or --udp are required");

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
