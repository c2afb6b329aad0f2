// aam-stream-bench: the avatar stream's bitrate and quality on real parameter sequences
// (docs/avatar-stream.md, "Figures"). For each sequence and each q it codes every frame,
// decodes the packets with the receiver's decoder, renders the decoded frame and the
// unquantised one with the runtime renderer at the sender's frame size (the pose as sent), and
// prints bits a frame, kbit/s at the stream's rate (payload, and with 28 bytes of UDP/IPv4
// headers a packet) and the PSNR over the face (pixels either render covers). A benchmark that
// prints figures, not a test.
//
//   aam-stream-bench --model M.aamq SEQUENCE.params... [--interpolate N] [--q 0.05,0.1,...]
//                    [--frames-per-packet 1,5] [--key-interval 25] [--fps 25] [--frame WxH]
//                    [--step-exponent A] [--pose-steps T,R,L]
#include "aamq_file.h"
#include "aamrt/avatar_stream.h"
#include "aamrt/model.h"
#include "aamrt/renderer.h"
#include "param_sequence.h"

#include <algorithm>
#include <cmath>
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <cstdint>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Options {
    std::string model;
    std::vector<std::string> sequences;
    std::vector<float> qs = {0.02f, 0.03f, 0.05f, 0.08f, 0.12f};
    std::vector<int> bundles = {1, 3};
    int interpolate = 1;
    int key_interval = aamrt::StreamSettings{}.key_interval;
    float fps = 25;
    // The defaults of aamrt::StreamSettings.
    float translation_step = aamrt::StreamSettings{}.translation_step, rotation_step = aamrt::StreamSettings{}.rotation_step,
          log_scale_step = aamrt::StreamSettings{}.log_scale_step;
    float step_exponent = 0.0f;
    int width = 640, height = 480;
};

double geometricMean(const aamrt::Model& model)
{
    double sum = 0;
    for (int i = 0; i < model.modeCount(); ++i)
        sum += std::log(double(model.modeSd(i)));
    return std::exp(sum / model.modeCount());
}

struct Render {
    std::vector<std::uint8_t> dark, light;
};

// Two renders on different backgrounds: pixels equal in both are the face's.
void render(aamrt::Renderer& renderer, const float* c, int m, const aamrt::Pose& pose, int w, int h, Render& out)
{
    out.dark.assign(std::size_t(w) * h * 3, 0);
    out.light.assign(std::size_t(w) * h * 3, 0);
    renderer.render(c, m, pose, {out.dark.data(), w, h, w * 3, aamrt::PixelFormat::Rgb888}, {0, 0, 0});
    renderer.render(c, m, pose, {out.light.data(), w, h, w * 3, aamrt::PixelFormat::Rgb888}, {255, 255, 255});
}

// PSNR over the pixels that either render covers (the conformance test's measure), or with
// `both`, over those both cover (the silhouette's moved pixels left out).
double facePsnr(const Render& a, const Render& b, bool both = false)
{
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t p = 0; p < a.dark.size(); p += 3) {
        const bool face_a = std::equal(&a.dark[p], &a.dark[p] + 3, &a.light[p]);
        const bool face_b = std::equal(&b.dark[p], &b.dark[p] + 3, &b.light[p]);
        if (both ? !(face_a && face_b) : !(face_a || face_b))
            continue;
        for (int k = 0; k < 3; ++k) {
            const double d = double(a.dark[p + k]) - double(b.dark[p + k]);
            sum += d * d;
        }
        n += 3;
    }
    if (n == 0 || sum == 0)
        return 99.0;
    return 10 * std::log10(255.0 * 255.0 / (sum / double(n)));
}

struct Figures {
    std::uint64_t bytes = 0, packets = 0, frames = 0;
    double mean_psnr = 0, min_psnr = 1e9;
    double mean_c_psnr = 0, min_c_psnr = 1e9;  // the pose not quantised (a receiver placing the face itself)
    double mean_inside_psnr = 0, min_inside_psnr = 1e9;  // c and pose, pixels both renders cover
};

bool run(const Options& o, const aamrt::Model& model, aamrt::Renderer& renderer,
         const std::vector<aam::stream::ParamFrame>& frames, float q, int bundle, Figures& out)
{
    const int m = model.modeCount();
    std::vector<float> sd(static_cast<std::size_t>(m));
    for (int i = 0; i < m; ++i)
        sd[std::size_t(i)] = model.modeSd(i);
    aamrt::StreamSettings s;
    s.model_id = aamrt::modelFingerprint(model);
    s.mode_count = m;
    s.frame_rate = o.fps;
    s.frame_width = o.width;
    s.frame_height = o.height;
    s.q = q;
    s.key_interval = o.key_interval;
    s.frames_per_packet = bundle;
    s.translation_step = o.translation_step;
    s.rotation_step = o.rotation_step;
    s.log_scale_step = o.log_scale_step;
    s.step_exponent = o.step_exponent;
    auto encoder = std::make_unique<aamrt::StreamEncoder>();
    auto decoder = std::make_unique<aamrt::StreamDecoder>();
    aamrt::Diagnostic why;
    if (encoder->open(s, sd.data(), &why) != aamrt::Status::Ok || decoder->open(model, &why) != aamrt::Status::Ok) {
        std::fprintf(stderr, "aam-stream-bench: %s\n", why.message);
        return false;
    }
    const aamrt::Pose fallback = aamrt::defaultPose(model, o.width, o.height);
    std::vector<const aam::stream::ParamFrame*> sent;
    Render original, received;
    double psnr_sum = 0, c_psnr_sum = 0, inside_sum = 0;
    auto take = [&](const std::uint8_t* packet, std::size_t size) {
        if (size == 0)
            return true;
        out.bytes += size;
        ++out.packets;
        aamrt::StreamPacketResult result;
        if (decoder->decodePacket(packet, size, &result, &why) != aamrt::Status::Ok) {
            std::fprintf(stderr, "aam-stream-bench: decoder refused a packet: %s\n", why.message);
            return false;
        }
        for (int f = 0; f < result.frames; ++f) {
            const aam::stream::ParamFrame& source = *sent[out.frames];
            const float* c = nullptr;
            aamrt::Pose pose;
            decoder->frame(f, &c, &pose);
            render(renderer, source.c.data(), m, source.has_pose ? source.pose : fallback, o.width, o.height, original);
            render(renderer, c, m, source.has_pose ? pose : fallback, o.width, o.height, received);
            const double p = facePsnr(original, received);
            psnr_sum += p;
            out.min_psnr = std::min(out.min_psnr, p);
            const double pi = facePsnr(original, received, true);
            inside_sum += pi;
            out.min_inside_psnr = std::min(out.min_inside_psnr, pi);
            render(renderer, c, m, source.has_pose ? source.pose : fallback, o.width, o.height, received);
            const double pc = facePsnr(original, received);
            c_psnr_sum += pc;
            out.min_c_psnr = std::min(out.min_c_psnr, pc);
            ++out.frames;
        }
        return true;
    };
    for (const auto& frame : frames) {
        sent.push_back(&frame);
        const std::uint8_t* packet = nullptr;
        std::size_t size = 0;
        if (encoder->addFrame(frame.c.data(), m, frame.has_pose ? frame.pose : fallback, &packet, &size) !=
                aamrt::Status::Ok ||
            !take(packet, size))
            return false;
    }
    const std::uint8_t* packet = nullptr;
    std::size_t size = 0;
    if (encoder->flush(&packet, &size) != aamrt::Status::Ok || !take(packet, size))
        return false;
    out.mean_psnr = psnr_sum / double(std::max<std::uint64_t>(out.frames, 1));
    out.mean_c_psnr = c_psnr_sum / double(std::max<std::uint64_t>(out.frames, 1));
    out.mean_inside_psnr = inside_sum / double(std::max<std::uint64_t>(out.frames, 1));
    return true;
}

}  // namespace

int main(int argc, char** argv)
{
    CLI::App app{"aam-stream-bench: the avatar stream's rate and quality on parameter sequences"};
    Options o;
    std::string frame = "640x480";
    std::vector<float> pose_steps;
    app.add_option("--model", o.model, "the exported model (.aamq)")->required();
    app.add_option("sequence", o.sequences, "parameter sequences (aam-track --sequence-out)")->required();
    app.add_option("--q", o.qs, "quantisers to try")->delimiter(',')->capture_default_str();
    app.add_option("--frames-per-packet", o.bundles, "frames a packet to try")->delimiter(',')->capture_default_str()
        ->check(CLI::Range(1, aamrt::stream::kMaxFramesPerPacket));
    app.add_option("--interpolate", o.interpolate, "frames made between two of a sequence")->capture_default_str()
        ->check(CLI::Range(1, 1000));
    app.add_option("--key-interval", o.key_interval, "a key frame every N frames")->capture_default_str()
        ->check(CLI::Range(1, 65535));
    app.add_option("--step-exponent", o.step_exponent, "c_i's step grows as (sd_i / g)^E")->capture_default_str();
    app.add_option("--pose-steps", pose_steps, "translation, rotation and ln-scale steps: T,R,L")->delimiter(',')
        ->expected(3);
    app.add_option("--fps", o.fps, "the stream's frame rate")->capture_default_str()->check(CLI::Range(0.1, 1000.0));
    app.add_option("--frame", frame, "the sender's frame, WxH")->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    if (std::sscanf(frame.c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width < 1 || o.height < 1)
        return std::fprintf(stderr, "aam-stream-bench: --frame WxH, got %s\n", frame.c_str()), 2;
    if (!pose_steps.empty())
        o.translation_step = pose_steps[0], o.rotation_step = pose_steps[1], o.log_scale_step = pose_steps[2];

    aamrt::host::HostedModel hosted;
    if (!aamrt::host::loadAamqFile("aam-stream-bench", o.model.c_str(), aamrt::host::HostedUse::Render, hosted))
        return 1;
    const aamrt::Model& model = hosted.model;
    aamrt::Renderer& renderer = hosted.renderer;

    std::printf("model %s: %d modes, fingerprint %08x; frames rendered %dx%d; key frame every %d frames; %.0f fps\n",
                o.model.c_str(), model.modeCount(), unsigned(aamrt::modelFingerprint(model)), o.width, o.height,
                o.key_interval, double(o.fps));
    std::printf("step of c_i: q g (sd_i / g)^%g, g = %.3f (geometric mean of the sds); "
                "pose steps: %g px, %g rad, %g in ln(scale); PSNR over the face (either render's pixels), dB: "
                "c and pose as received / c as received, pose exact / c and pose, pixels both cover\n",
                double(o.step_exponent), geometricMean(model), double(o.translation_step), double(o.rotation_step),
                double(o.log_scale_step));
    std::printf("%-34s %6s %5s %5s %6s %8s %10s %8s %9s %6s %9s %6s %9s %6s\n", "sequence", "frames", "q", "f/pkt",
                "B/pkt", "bits/frm", "kbit/s pay", "+UDP/IP", "PSNR mean", "min", "c only", "min", "inside", "min");
    for (const std::string& path : o.sequences) {
        std::vector<aam::stream::ParamFrame> keys;
        std::string error;
        if (!aam::stream::readParamSequence(path, model.modeCount(), keys, error))
            return std::fprintf(stderr, "aam-stream-bench: %s\n", error.c_str()), 1;
        const auto frames = aam::stream::interpolateSequence(keys, o.interpolate);
        std::string name = path.substr(path.find_last_of('/') + 1);
        if (o.interpolate > 1)
            name += " (x" + std::to_string(o.interpolate) + " interp.)";
        for (int bundle : o.bundles)
            for (float q : o.qs) {
                Figures f;
                if (!run(o, model, renderer, frames, q, bundle, f))
                    return 1;
                const double bits = 8.0 * double(f.bytes) / double(f.frames);
                const double udp = 8.0 * double(f.bytes + 28 * f.packets) / double(f.frames);
                std::printf("%-34s %6llu %5.3f %5d %6.1f %8.1f %10.2f %8.2f %9.1f %6.1f %9.1f %6.1f %9.1f %6.1f\n", name.c_str(),
                            (unsigned long long)f.frames, double(q), bundle, double(f.bytes) / double(f.packets), bits,
                            bits * double(o.fps) / 1000, udp * double(o.fps) / 1000, f.mean_psnr, f.min_psnr,
                            f.mean_c_psnr, f.min_c_psnr, f.mean_inside_psnr, f.min_inside_psnr);
            }
    }
    return 0;
}
