// The avatar stream codec (runtime/src/avatar_stream.cpp, docs/avatar-stream.md) on real data:
// the c and poses of the bundled man's photos (tests/player/data/cootes-photos.params, from
// `aam project` with the model the committed fixture was exported from), in photo order (a
// worst case for delta coding) and interpolated (a face moving at video rate).
#include "aamrt/avatar_stream.h"
#include "aamrt/renderer.h"
#include "param_sequence.h"
#include "synthetic_model.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

using namespace aamrt;

namespace {

struct Fixture {
    explicit Fixture(const char* name)
        : bytes(aamtest::readFile((std::string(AAM_RUNTIME_FIXTURES) + "/" + name).c_str()))
    {
        REQUIRE(bytes.size > 0);
        REQUIRE(model.load(bytes.data.get(), bytes.size) == Status::Ok);
        for (int i = 0; i < model.modeCount(); ++i)
            sd.push_back(model.modeSd(i));
    }
    aamtest::AlignedBytes bytes;
    Model model;
    std::vector<float> sd;
};

std::vector<aam::stream::ParamFrame> photoSequence(int modes, int steps)
{
    std::vector<aam::stream::ParamFrame> frames;
    std::string error;
    REQUIRE(aam::stream::readParamSequence(AAM_STREAM_SEQUENCE, modes, frames, error));
    REQUIRE(frames.size() == 22);
    return aam::stream::interpolateSequence(frames, steps);
}

// The step of c_j as docs/avatar-stream.md specifies it: q g (sd_j / g)^a, g the geometric mean.
float specStep(const std::vector<float>& sd, float q, float a, int j)
{
    double log_sum = 0;
    for (float v : sd)
        log_sum += std::log(double(v));
    const double g = std::exp(log_sum / double(sd.size()));
    return float(q * g * std::pow(sd[std::size_t(j)] / g, double(a)));
}

StreamSettings settingsFor(const Fixture& f, float q, int frames_per_packet, int key_interval = 25)
{
    StreamSettings s;
    s.model_id = modelFingerprint(f.model);
    s.mode_count = f.model.modeCount();
    s.frame_rate = 25;
    s.frame_width = 640;  // the photos' size: the poses are in their pixels
    s.frame_height = 480;
    s.q = q;
    s.key_interval = key_interval;
    s.frames_per_packet = frames_per_packet;
    return s;
}

using Packet = std::vector<std::uint8_t>;

std::vector<Packet> encode(const Fixture& f, const StreamSettings& s, const std::vector<aam::stream::ParamFrame>& frames)
{
    StreamEncoder encoder;
    Diagnostic why;
    REQUIRE(encoder.open(s, f.sd.data(), &why) == Status::Ok);
    std::vector<Packet> packets;
    const std::uint8_t* p = nullptr;
    std::size_t n = 0;
    for (const auto& frame : frames) {
        REQUIRE(encoder.addFrame(frame.c.data(), int(frame.c.size()), frame.pose, &p, &n) == Status::Ok);
        if (n)
            packets.emplace_back(p, p + n);
    }
    REQUIRE(encoder.flush(&p, &n) == Status::Ok);
    if (n)
        packets.emplace_back(p, p + n);
    return packets;
}

struct Decoded {
    std::vector<std::vector<float>> c;
    std::vector<Pose> pose;
};

void collect(const StreamDecoder& decoder, const StreamPacketResult& r, Decoded& out)
{
    for (int i = 0; i < r.frames; ++i) {
        const float* c = nullptr;
        Pose pose;
        REQUIRE(decoder.frame(i, &c, &pose));
        out.c.emplace_back(c, c + decoder.modeCount());
        out.pose.push_back(pose);
    }
}

Decoded decodeAll(const Fixture& f, const std::vector<Packet>& packets)
{
    StreamDecoder decoder;
    REQUIRE(decoder.open(f.model) == Status::Ok);
    Decoded out;
    for (const Packet& p : packets) {
        StreamPacketResult r;
        Diagnostic why;
        INFO(why.message);
        REQUIRE(decoder.decodePacket(p.data(), p.size(), &r, &why) == Status::Ok);
        collect(decoder, r, out);
    }
    CHECK(decoder.refused() == 0);
    CHECK(decoder.framesLost() == 0);
    return out;
}

// The packet CRC as docs/avatar-stream.md specifies it, written again here: CRC-16/CCITT-FALSE
// over the model fingerprint (u32 little-endian) and the packet without its last two bytes.
void repairCrc(Packet& p, std::uint32_t model_id)
{
    std::uint16_t crc = 0xFFFF;
    auto feed = [&](std::uint8_t b) {
        crc = std::uint16_t(crc ^ (b << 8));
        for (int k = 0; k < 8; ++k)
            crc = std::uint16_t(crc & 0x8000 ? (crc << 1) ^ 0x1021 : crc << 1);
    };
    for (int i = 0; i < 4; ++i)
        feed(std::uint8_t(model_id >> (8 * i)));
    for (std::size_t i = 0; i + 2 < p.size(); ++i)
        feed(p[i]);
    p[p.size() - 2] = std::uint8_t(crc);
    p[p.size() - 1] = std::uint8_t(crc >> 8);
}

// PSNR over the pixels either render covers (two backgrounds tell the face's pixels).
struct FaceRender {
    std::vector<std::uint8_t> dark, light;
};

FaceRender renderFace(Renderer& renderer, const float* c, int m, const Pose& pose)
{
    FaceRender r{std::vector<std::uint8_t>(640 * 480 * 3), std::vector<std::uint8_t>(640 * 480 * 3)};
    REQUIRE(renderer.render(c, m, pose, {r.dark.data(), 640, 480, 640 * 3, PixelFormat::Rgb888}, {0, 0, 0}) == Status::Ok);
    REQUIRE(renderer.render(c, m, pose, {r.light.data(), 640, 480, 640 * 3, PixelFormat::Rgb888}, {255, 255, 255}) ==
            Status::Ok);
    return r;
}

double facePsnr(const FaceRender& a, const FaceRender& b)
{
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t p = 0; p < a.dark.size(); p += 3) {
        const bool in_a = std::equal(&a.dark[p], &a.dark[p] + 3, &a.light[p]);
        const bool in_b = std::equal(&b.dark[p], &b.dark[p] + 3, &b.light[p]);
        if (!in_a && !in_b)
            continue;
        for (int k = 0; k < 3; ++k)
            sum += (double(a.dark[p + k]) - b.dark[p + k]) * (double(a.dark[p + k]) - b.dark[p + k]);
        n += 3;
    }
    REQUIRE(n > 10000);  // a face, not an empty frame
    return sum == 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / (sum / double(n)));
}

}  // namespace

TEST_CASE("avatar stream: the model fingerprint is the .aamq's mode count and sds", "[runtime][stream]")
{
    const Fixture colour("cootes-colour-dense.aamq"), grey("cootes-grey.aamq"), subdivided("cootes-colour.aamq");
    CHECK(modelFingerprint(colour.model) == modelFingerprint(colour.sd.data(), int(colour.sd.size())));
    CHECK(modelFingerprint(colour.model) != modelFingerprint(grey.model));
    CHECK(modelFingerprint(colour.model) != modelFingerprint(subdivided.model));
    std::vector<float> changed = colour.sd;
    changed.back() = std::nextafter(changed.back(), 1e9f);
    CHECK(modelFingerprint(changed.data(), int(changed.size())) != modelFingerprint(colour.model));
}

TEST_CASE("avatar stream: decoded parameters are within half a step, renders >= 35 dB", "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq");
    const int m = f.model.modeCount();
    aamtest::AlignedBytes arena(std::vector<std::uint8_t>(arenaBytes(f.model)));
    Renderer renderer;
    REQUIRE(renderer.init(f.model, arena.data.get(), arena.size) == Status::Ok);
    for (int steps : {1, 4})
        for (int bundle : {1, 5})
            for (float q : {0.02f, 0.05f}) {
                const float exponent = bundle == 1 ? 0.0f : 1.0f;  // both step rules
                INFO("interpolation " << steps << ", frames a packet " << bundle << ", q " << q << ", exponent "
                                      << exponent);
                const auto frames = photoSequence(m, steps);
                StreamSettings s = settingsFor(f, q, bundle);
                s.step_exponent = exponent;
                const auto packets = encode(f, s, frames);
                CHECK(packets.size() == (frames.size() + bundle - 1) / bundle);
                const Decoded d = decodeAll(f, packets);
                REQUIRE(d.c.size() == frames.size());
                double psnr_sum = 0, psnr_min = 1e9;
                const std::size_t stride = steps == 1 ? 2 : 3;
                for (std::size_t i = 0; i < frames.size(); ++i) {
                    for (int j = 0; j < m; ++j)
                        REQUIRE(std::fabs(d.c[i][j] - frames[i].c[j]) <= 0.5f * specStep(f.sd, q, exponent, j) * 1.0001f);
                    const Pose &a = frames[i].pose, &b = d.pose[i];
                    REQUIRE(std::fabs(b.tx - a.tx) <= 0.025f + 1e-3f);
                    REQUIRE(std::fabs(b.ty - a.ty) <= 0.025f + 1e-3f);
                    REQUIRE(std::fabs(b.rotation - a.rotation) <= 0.00025f + 1e-6f);
                    REQUIRE(std::fabs(std::log(b.scale / a.scale)) <= 0.00025f + 1e-6f);
                    // Every other photo; every third interpolated frame (3 is prime to the 4
                    // steps, so most are between two photos). Fast under qemu too.
                    if (i % stride != 0)
                        continue;
                    const double p = facePsnr(renderFace(renderer, frames[i].c.data(), m, a),
                                              renderFace(renderer, d.c[i].data(), m, b));
                    psnr_sum += p;
                    psnr_min = std::min(psnr_min, p);
                }
                const double mean = psnr_sum / double((frames.size() + stride - 1) / stride);
                INFO("PSNR mean " << mean << " dB, min " << psnr_min << " dB");
                CHECK(mean >= 35.0);
                if (q <= 0.02f)
                    CHECK(psnr_min >= 35.0);
            }
}

TEST_CASE("avatar stream: the encoder's own decoded values are the decoder's, bit for bit", "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq");
    const auto frames = photoSequence(f.model.modeCount(), 2);
    StreamEncoder encoder;
    StreamDecoder decoder;
    REQUIRE(encoder.open(settingsFor(f, 0.1f, 1), f.sd.data()) == Status::Ok);
    REQUIRE(decoder.open(f.model) == Status::Ok);
    for (const auto& frame : frames) {
        const std::uint8_t* p = nullptr;
        std::size_t n = 0;
        REQUIRE(encoder.addFrame(frame.c.data(), int(frame.c.size()), frame.pose, &p, &n) == Status::Ok);
        StreamPacketResult r;
        REQUIRE(decoder.decodePacket(p, n, &r) == Status::Ok);
        const float* c = nullptr;
        Pose pose;
        REQUIRE(decoder.frame(0, &c, &pose));
        CHECK(std::memcmp(c, encoder.lastDecodedParams(), sizeof(float) * f.sd.size()) == 0);
        CHECK(pose.scale == encoder.lastDecodedPose().scale);
        CHECK(pose.tx == encoder.lastDecodedPose().tx);
    }
    CHECK(encoder.payloadBytes() > 0);
    CHECK(decoder.framesDecoded() == frames.size());
}

TEST_CASE("avatar stream: a lost packet is counted and heals at the next key frame", "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq");
    const auto frames = photoSequence(f.model.modeCount(), 4);  // 85 frames
    const int key_interval = 10;
    const auto packets = encode(f, settingsFor(f, 0.05f, 1, key_interval), frames);
    const Decoded whole = decodeAll(f, packets);
    StreamDecoder decoder;
    REQUIRE(decoder.open(f.model) == Status::Ok);
    const std::size_t lost = 13;  // a delta frame: the next key frame is frame 20
    for (std::size_t i = 0; i < packets.size(); ++i) {
        if (i == lost)
            continue;
        StreamPacketResult r;
        Diagnostic why;
        const Status st = decoder.decodePacket(packets[i].data(), packets[i].size(), &r, &why);
        if (i > lost && i < 20) {
            CHECK(st == Status::BadContent);
            CHECK(r.reason == StreamRefusal::NoKeyFrame);
            CHECK(std::string(why.message).find("waiting for a key frame") != std::string::npos);
            CHECK(r.lost_frames == (i == lost + 1 ? 1 : 0));
            continue;
        }
        REQUIRE(st == Status::Ok);
        CHECK(r.key == (i % key_interval == 0));
        const float* c = nullptr;
        REQUIRE(decoder.frame(0, &c, nullptr));
        // From the key frame on, exactly what the lossless receiver decoded.
        CHECK(std::vector<float>(c, c + f.model.modeCount()) == whole.c[i]);
    }
    CHECK(decoder.framesLost() == 20 - lost);
    CHECK(decoder.refusals(StreamRefusal::NoKeyFrame) == 20 - lost - 1);
    CHECK(decoder.framesDecoded() == frames.size() - (20 - lost));

    // A duplicated or reordered old packet is refused and leaves the stream as it was.
    StreamPacketResult r;
    CHECK(decoder.decodePacket(packets[packets.size() - 3].data(), packets[packets.size() - 3].size(), &r) ==
          Status::BadContent);
    CHECK(r.reason == StreamRefusal::Stale);
    CHECK(decoder.synced());

    // A key frame asked for arrives at once.
    StreamEncoder encoder;
    REQUIRE(encoder.open(settingsFor(f, 0.05f, 1, 100), f.sd.data()) == Status::Ok);
    const std::uint8_t* p = nullptr;
    std::size_t n = 0;
    for (int i = 0; i < 5; ++i) {
        if (i == 3)
            encoder.requestKeyFrame();
        REQUIRE(encoder.addFrame(frames[i].c.data(), int(frames[i].c.size()), frames[i].pose, &p, &n) == Status::Ok);
        CHECK(((p[0] & 0x08) != 0) == (i == 0 || i == 3));
    }
}

TEST_CASE("avatar stream: corrupted, truncated and foreign packets are refused with a reason", "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq"), grey("cootes-grey.aamq");
    const auto frames = photoSequence(f.model.modeCount(), 1);
    for (int bundle : {1, 3}) {
        INFO("frames a packet " << bundle);
        const auto packets = encode(f, settingsFor(f, 0.05f, bundle, 4), frames);
        // Every single-bit flip and every truncation of every packet: refused, the decoder's
        // state untouched (the next packet still decodes as in the clean stream).
        const Decoded clean = decodeAll(f, packets);
        StreamDecoder decoder;
        REQUIRE(decoder.open(f.model) == Status::Ok);
        std::size_t frame = 0;
        for (const Packet& good : packets) {
            for (std::size_t bit = 0; bit < good.size() * 8; ++bit) {
                Packet bad = good;
                bad[bit / 8] ^= std::uint8_t(1u << (bit % 8));
                StreamPacketResult r;
                REQUIRE(decoder.decodePacket(bad.data(), bad.size(), &r) == Status::BadContent);
                CHECK((r.reason == StreamRefusal::BadCrc || r.reason == StreamRefusal::NotAStream));
            }
            for (std::size_t size = 0; size < good.size(); ++size) {
                StreamPacketResult r;
                REQUIRE(decoder.decodePacket(good.data(), size, &r) == Status::BadContent);
            }
            StreamPacketResult r;
            REQUIRE(decoder.decodePacket(good.data(), good.size(), &r) == Status::Ok);
            for (int i = 0; i < r.frames; ++i) {
                const float* c = nullptr;
                REQUIRE(decoder.frame(i, &c, nullptr));
                CHECK(std::vector<float>(c, c + f.model.modeCount()) == clean.c[frame++]);
            }
        }
        CHECK(frame == frames.size());

        // Another model's receiver: the key frame names both models, delta packets fail the CRC.
        StreamDecoder other;
        REQUIRE(other.open(grey.model) == Status::Ok);
        StreamPacketResult r;
        Diagnostic why;
        REQUIRE(other.decodePacket(packets[0].data(), packets[0].size(), &r, &why) == Status::BadContent);
        CHECK(r.reason == StreamRefusal::ForeignModel);
        char expected[64];
        std::snprintf(expected, sizeof expected, "stream is for model %08x", unsigned(modelFingerprint(f.model)));
        CHECK(std::string(why.message).find(expected) != std::string::npos);
        REQUIRE(other.decodePacket(packets[1].data(), packets[1].size(), &r, &why) == Status::BadContent);
        CHECK(r.reason == StreamRefusal::BadCrc);
        CHECK(other.framesDecoded() == 0);
        CHECK(other.refused() == 2);
    }

    // Not a stream at all: an OSC message on the same port.
    StreamDecoder decoder;
    REQUIRE(decoder.open(f.model) == Status::Ok);
    const std::uint8_t osc[] = {'/', 'a', 'a', 'm', '/', 'c', 0, 0, ',', 'f', 0, 0, 0x3f, 0x80, 0, 0};
    StreamPacketResult r;
    Diagnostic why;
    CHECK(decoder.decodePacket(osc, sizeof osc, &r, &why) == Status::BadContent);
    CHECK(r.reason == StreamRefusal::NotAStream);
    CHECK(std::string(why.message).find("0x2f") != std::string::npos);
}

TEST_CASE("avatar stream: a packet too long and one too short are refused as such", "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq");
    const auto packets = encode(f, settingsFor(f, 0.05f, 1, 4), photoSequence(f.model.modeCount(), 1));
    StreamDecoder decoder;
    REQUIRE(decoder.open(f.model) == Status::Ok);
    // A real key packet with bytes appended past the largest packet (a datagram too large for
    // the receive buffer arrives cut to kMaxPacketBytes + 1).
    Packet longer = packets[0];
    longer.resize(stream::kMaxPacketBytes + 1, 0);
    StreamPacketResult r;
    Diagnostic why;
    CHECK(decoder.decodePacket(longer.data(), longer.size(), &r, &why) == Status::BadContent);
    CHECK(r.reason == StreamRefusal::TooLong);
    CHECK(std::string(refusalText(r.reason)) == "too long");
    CHECK(std::string(why.message).find("longer than 8192") != std::string::npos);
    CHECK(decoder.decodePacket(packets[0].data(), 3, &r, &why) == Status::BadContent);
    CHECK(r.reason == StreamRefusal::TooShort);
    CHECK(decoder.refusals(StreamRefusal::TooLong) == 1);
    CHECK(decoder.refusals(StreamRefusal::TooShort) == 1);
}

TEST_CASE("avatar stream: the file end record carries the packet and frame counts under its CRC",
          "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq");
    StreamEncoder encoder;
    REQUIRE(encoder.open(settingsFor(f, 0.05f, 3), f.sd.data()) == Status::Ok);
    const auto frames = photoSequence(f.model.modeCount(), 1);
    for (std::size_t i = 0; i < 7; ++i) {
        const std::uint8_t* p = nullptr;
        std::size_t n = 0;
        REQUIRE(encoder.addFrame(frames[i].c.data(), int(frames[i].c.size()), frames[i].pose, &p, &n) == Status::Ok);
    }
    const std::uint8_t* p = nullptr;
    std::size_t n = 0;
    REQUIRE(encoder.flush(&p, &n) == Status::Ok);
    std::uint8_t record[stream::kEndRecordBytes];
    encoder.fileEndRecord(record);
    CHECK((record[0] == 0 && record[1] == 0));
    StreamDecoder decoder;
    REQUIRE(decoder.open(f.model) == Status::Ok);
    std::uint32_t packets = 0, counted = 0;
    REQUIRE(decoder.readFileEndRecord(record, sizeof record, &packets, &counted) == Status::Ok);
    CHECK(packets == 3);  // 3 + 3 + 1 frames
    CHECK(counted == 7);
    for (std::size_t byte = 0; byte < sizeof record; ++byte) {
        std::uint8_t bad[sizeof record];
        std::memcpy(bad, record, sizeof record);
        bad[byte] ^= 0x04;
        INFO("byte " << byte);
        CHECK(decoder.readFileEndRecord(bad, sizeof bad, &packets, &counted) != Status::Ok);
    }
    CHECK(decoder.readFileEndRecord(record, sizeof record - 1, &packets, &counted) != Status::Ok);
    // The header of a file with an end record says version 2; version 1 files are still read.
    std::uint8_t header[stream::kFileHeaderBytes];
    encoder.fileHeader(header);
    REQUIRE(decoder.readFileHeader(header, sizeof header) == Status::Ok);
    CHECK(decoder.fileVersion() == 2);
}

TEST_CASE("avatar stream: packets with a valid CRC and hostile contents are refused or stay in range",
          "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq");
    const int m = f.model.modeCount();
    const auto frames = photoSequence(m, 1);
    const StreamSettings s = settingsFor(f, 0.05f, 2, 4);
    const auto packets = encode(f, s, frames);
    const std::uint32_t id = modelFingerprint(f.model);
    std::uint32_t state = 12345;
    auto next = [&] { return state = state * 1664525u + 1013904223u; };
    StreamDecoder decoder;
    REQUIRE(decoder.open(f.model) == Status::Ok);
    int decoded = 0, refused = 0;
    for (int trial = 0; trial < 20000; ++trial) {
        Packet p = packets[next() % packets.size()];
        const int edits = 1 + int(next() % 4);
        for (int e = 0; e < edits; ++e) {
            const std::uint32_t what = next() % 4;
            if (what == 0 && p.size() > 4)
                p[next() % (p.size() - 2)] = std::uint8_t(next());
            else if (what == 1 && p.size() < 200)
                p.insert(p.end() - 2, std::uint8_t(next()));
            else if (what == 2 && p.size() > 4)
                p.erase(p.begin() + 2 + std::ptrdiff_t(next() % (p.size() - 4)));
            else
                p[0] = std::uint8_t(0xA0 | (next() & 0x0F));
        }
        repairCrc(p, id);
        StreamPacketResult r;
        if (decoder.decodePacket(p.data(), p.size(), &r) != Status::Ok) {
            ++refused;
            continue;
        }
        ++decoded;
        for (int i = 0; i < r.frames; ++i) {
            const float* c = nullptr;
            Pose pose;
            REQUIRE(decoder.frame(i, &c, &pose));
            for (int j = 0; j < m; ++j)
                REQUIRE(std::fabs(c[j]) <= 8.001f * f.sd[j]);
            REQUIRE(std::isfinite(pose.scale));
            REQUIRE(pose.scale > 0);
            REQUIRE(pose.scale <= 1e4f);
            REQUIRE(std::fabs(pose.tx) <= 65536.0f);
            REQUIRE(std::fabs(pose.rotation) <= 3.2f);
        }
    }
    CHECK(decoded > 100);  // mutations reach the value decoding, not only the CRC
    CHECK(refused > 100);
    CHECK(decoder.refusals(StreamRefusal::BadPayload) + decoder.refusals(StreamRefusal::BadHeader) > 0);
}

TEST_CASE("avatar stream: the file header is checked against the model", "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq"), grey("cootes-grey.aamq");
    StreamEncoder encoder;
    REQUIRE(encoder.open(settingsFor(f, 0.05f, 1), f.sd.data()) == Status::Ok);
    std::uint8_t header[stream::kFileHeaderBytes];
    encoder.fileHeader(header);
    StreamDecoder decoder, other;
    REQUIRE(decoder.open(f.model) == Status::Ok);
    REQUIRE(other.open(grey.model) == Status::Ok);
    Diagnostic why;
    CHECK(decoder.readFileHeader(header, sizeof header, &why) == Status::Ok);
    CHECK(decoder.settings().q == Approx(0.05f));
    CHECK(decoder.settings().frame_width == 640);
    CHECK(other.readFileHeader(header, sizeof header, &why) == Status::BadHeader);
    CHECK(std::string(why.message).find("stream is for model") != std::string::npos);
    CHECK(decoder.readFileHeader(header, sizeof header - 1, &why) == Status::TooSmall);
    for (std::size_t byte = 0; byte < sizeof header; ++byte) {
        std::uint8_t bad[sizeof header];
        std::memcpy(bad, header, sizeof header);
        bad[byte] ^= 0x10;
        INFO("byte " << byte);
        CHECK(decoder.readFileHeader(bad, sizeof bad, &why) != Status::Ok);
    }
}

TEST_CASE("avatar stream: the encoder refuses settings out of range", "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq"), grey("cootes-grey.aamq");
    StreamEncoder encoder;
    Diagnostic why;
    StreamSettings s = settingsFor(f, 0.05f, 1);
    CHECK(encoder.open(s, grey.sd.data(), &why) == Status::BadOption);  // id of another model
    CHECK(std::string(why.message).find("fingerprint") != std::string::npos);
    for (auto change : {+[](StreamSettings& t) { t.q = 0; }, +[](StreamSettings& t) { t.q = 9; },
                        +[](StreamSettings& t) { t.frames_per_packet = 9; }, +[](StreamSettings& t) { t.frame_width = 0; },
                        +[](StreamSettings& t) { t.frame_rate = -1; }, +[](StreamSettings& t) { t.key_interval = 0; },
                        +[](StreamSettings& t) { t.translation_step = 100; }, +[](StreamSettings& t) { t.mode_count = 200; }}) {
        StreamSettings bad = s;
        change(bad);
        CHECK(encoder.open(bad, f.sd.data(), &why) != Status::Ok);
        CHECK(!encoder.isOpen());
    }
    REQUIRE(encoder.open(s, f.sd.data(), &why) == Status::Ok);
    const std::uint8_t* p = nullptr;
    std::size_t n = 0;
    const std::vector<float> c(std::size_t(f.model.modeCount()), 0.0f);
    CHECK(encoder.addFrame(c.data(), int(c.size()), Pose{NAN, 0, 0, 0}, &p, &n) == Status::BadPose);
    CHECK(encoder.addFrame(c.data(), int(c.size()), Pose{0, 0, 0, 0}, &p, &n) == Status::BadPose);
    CHECK(encoder.addFrame(c.data(), int(c.size()) + 1, Pose{}, &p, &n) == Status::BadParams);
    CHECK(encoder.framesAdded() == 0);
}

TEST_CASE("avatar stream: the extremes of every range round-trip", "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq");
    const int m = f.model.modeCount();
    StreamSettings s = settingsFor(f, 0.001f, 1, 3);  // the finest steps: the largest levels
    s.translation_step = 0.001f;
    s.rotation_step = 0.00001f;
    s.log_scale_step = 0.00001f;
    StreamEncoder encoder;
    StreamDecoder decoder;
    REQUIRE(encoder.open(s, f.sd.data()) == Status::Ok);
    REQUIRE(decoder.open(f.model) == Status::Ok);
    std::vector<float> high(static_cast<std::size_t>(m)), low(static_cast<std::size_t>(m));
    for (int j = 0; j < m; ++j) {
        high[std::size_t(j)] = 8 * f.sd[std::size_t(j)];
        low[std::size_t(j)] = -8 * f.sd[std::size_t(j)];
    }
    const Pose far{9999.0f, 3.14f, 65000.0f, -65000.0f}, near{-0.0002f, -3.14f, -65000.0f, 65000.0f};
    for (int i = 0; i < 8; ++i) {
        const bool odd = i % 2 != 0;
        const std::uint8_t* p = nullptr;
        std::size_t n = 0;
        REQUIRE(encoder.addFrame(odd ? low.data() : high.data(), m, odd ? near : far, &p, &n) == Status::Ok);
        StreamPacketResult r;
        Diagnostic why;
        INFO(why.message);
        REQUIRE(decoder.decodePacket(p, n, &r, &why) == Status::Ok);
        const float* c = nullptr;
        Pose pose;
        REQUIRE(decoder.frame(0, &c, &pose));
        CHECK(std::memcmp(c, encoder.lastDecodedParams(), sizeof(float) * std::size_t(m)) == 0);
        CHECK(std::fabs(c[0] - (odd ? low[0] : high[0])) <= 0.001f * 5.4f);
        CHECK(pose.tx == Approx(odd ? -65000.0f : 65000.0f).margin(0.001));
        // A negative scale is the same placement turned by pi, with the smallest scale kept.
        CHECK(pose.scale == Approx(odd ? 2e-4f : 9999.0f).epsilon(1e-4));
    }
}
