// The avatar stream codec (runtime/src/avatar_stream.cpp, docs/avatar-stream.md) on real data:
// the c and poses of the bundled man's photos (tests/player/data/cootes-photos.params, from
// `aam project` with the model the committed fixture was exported from), in photo order (a
// worst case for delta coding) and interpolated (a face moving at video rate).
#include "aamrt/avatar_stream.h"
#include "aamrt/crc32.h"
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
        const Status st = decoder.decodePacket(p.data(), p.size(), &r, &why);
        INFO(why.message);
        REQUIRE(st == Status::Ok);
        collect(decoder, r, out);
    }
    CHECK(decoder.refused() == 0);
    CHECK(decoder.framesLost() == 0);
    return out;
}

// The packet CRC as docs/avatar-stream.md specifies it, written again here: CRC-16/CCITT-FALSE
// over the model fingerprint (u32 little-endian), for a version 4 delta packet its implicit
// sequence number, and the first `size` bytes of the packet without their last two.
std::uint16_t crcOf(const Packet& p, std::size_t size, std::uint32_t model_id, int implicit_sequence = -1)
{
    std::uint16_t crc = 0xFFFF;
    auto feed = [&](std::uint8_t b) {
        crc = std::uint16_t(crc ^ (b << 8));
        for (int k = 0; k < 8; ++k)
            crc = std::uint16_t(crc & 0x8000 ? (crc << 1) ^ 0x1021 : crc << 1);
    };
    for (int i = 0; i < 4; ++i)
        feed(std::uint8_t(model_id >> (8 * i)));
    if (implicit_sequence >= 0)
        feed(std::uint8_t(implicit_sequence));
    for (std::size_t i = 0; i + 2 < size; ++i)
        feed(p[i]);
    return crc;
}

// A key packet begins with its kind, 0xA8 | (frames - 1); a version 4 delta packet has no kind,
// and begins below 0xA0 (docs/avatar-stream.md, "Packets").
bool isKey(const Packet& p) { return p.size() > 2 && (p[0] & 0xF8) == 0xA8; }

// Version 5's short settings (docs/avatar-stream.md, "Settings"): after kind, sequence and
// version, 12 bytes (model id, modes, width, height, q, the presence byte), then the optional
// fields that bit i of the presence byte names, of these sizes (the flags last).
constexpr std::size_t kShortSettingsAt = 3, kPresenceAt = kShortSettingsAt + 11;
constexpr int kOptionalBytes[8] = {2, 2, 2, 2, 2, 1, 1, 1};

// Where a key packet's flags byte is: version 4's after the 23-byte settings block, version 5's
// the last optional field (present only when a flag is set).
std::size_t flagsOffset(const Packet& p)
{
    if (p[2] < 5)
        return 3 + 23;
    REQUIRE((p[kPresenceAt] & 0x80) != 0);
    std::size_t at = kShortSettingsAt + 12;
    for (int i = 0; i < 7; ++i)
        at += (p[kPresenceAt] >> i & 1) ? std::size_t(kOptionalBytes[i]) : 0;
    return at;
}

void repairCrc(Packet& p, std::uint32_t model_id, int implicit_sequence = -1)
{
    const std::uint16_t crc = crcOf(p, p.size(), model_id, implicit_sequence);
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
            CHECK(r.lost_frames == 0);  // counted when the stream is taken up again
            continue;
        }
        REQUIRE(st == Status::Ok);
        CHECK(r.key == (i % key_interval == 0));
        CHECK(r.lost_frames == (i == 20 ? int(20 - lost) : 0));  // 13..19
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
        CHECK(isKey(Packet(p, p + n)) == (i == 0 || i == 3));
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
        const std::uint32_t id = modelFingerprint(f.model);
        int coincidences = 0;
        for (const Packet& good : packets) {
            for (std::size_t bit = 0; bit < good.size() * 8; ++bit) {
                Packet bad = good;
                bad[bit / 8] ^= std::uint8_t(1u << (bit % 8));
                StreamPacketResult r;
                INFO("bit " << bit << " of a packet of " << good.size() << " bytes, first byte " << int(good[0]) << " packet " << (&good - &packets[0]));
                REQUIRE(decoder.decodePacket(bad.data(), bad.size(), &r) == Status::BadContent);
                // A version 4 delta packet fails at the number expected; which other number its
                // CRC passes at only labels the refusal (and a key packet whose key bit flipped is
                // a delta packet that is not expected).
                CHECK((r.reason == StreamRefusal::BadCrc || r.reason == StreamRefusal::NotAStream ||
                       r.reason == StreamRefusal::NoKeyFrame || r.reason == StreamRefusal::Stale));
            }
            // Every truncation is refused, but for the one in 65,536 whose last two bytes happen to
            // be its CRC: a 16-bit CRC cannot tell those (UDP does not cut datagrams; a file's
            // packet lengths are checked against the file's end).
            for (std::size_t size = 0; size < good.size(); ++size) {
                const int implicit = isKey(good) ? -1 : int(decoder.expectedSequence());
                if (size >= 3 && crcOf(good, size, id, implicit) == (good[size - 2] | good[size - 1] << 8)) {
                    ++coincidences;
                    continue;
                }
                StreamPacketResult r;
                INFO("a packet of " << good.size() << " bytes cut to " << size);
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
        CHECK(coincidences <= 1);

        // Another model's receiver: the key frame names both models, delta packets are never taken.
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
        CHECK(r.reason == StreamRefusal::NoKeyFrame);  // version 4: no number is expected yet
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
    // The header of a file with an end record and version 5 packets says version 6; one of
    // version 4 packets (for players older than version 5) 5, of version 3 packets (older than
    // version 4) 4, of version 2 packets (older than the head angles) 3, of version 1 packets
    // (older than the light) 2; version 1 files are still read.
    std::uint8_t header[stream::kFileHeaderBytes];
    encoder.fileHeader(header);
    REQUIRE(decoder.readFileHeader(header, sizeof header) == Status::Ok);
    CHECK(decoder.fileVersion() == 6);
    for (const int packets_version : {4, 3, 2, 1}) {
        StreamSettings old = settingsFor(f, 0.05f, 3);
        old.packet_version = packets_version;
        StreamEncoder old_encoder;
        REQUIRE(old_encoder.open(old, f.sd.data()) == Status::Ok);
        old_encoder.fileHeader(header);
        REQUIRE(decoder.readFileHeader(header, sizeof header) == Status::Ok);
        CHECK(decoder.fileVersion() == packets_version + 1);
    }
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
        // A version 4 delta packet's CRC covers the number the decoder expects: repaired so, the
        // mutation reaches the values.
        repairCrc(p, id, isKey(p) ? -1 : int(decoder.expectedSequence()));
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

namespace {

// A light that drifts as a room's does over a call (a cloud, a lamp): contrast and brightness per
// channel, within what the other-day webcam take measured (docs/avatar-stream.md, "Light").
Light driftingLight(std::size_t frame)
{
    Light l;
    const double t = double(frame) / 25.0;
    for (int ch = 0; ch < 3; ++ch) {
        l.gain[ch] = float(1.0 + 0.15 * std::sin(0.7 * t + ch));
        l.offset[ch] = float(-18.0 + 6.0 * ch + 10.0 * std::cos(0.5 * t));
    }
    return l;
}

}  // namespace

TEST_CASE("avatar stream: the light and held frames travel with the face", "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq");
    const int m = f.model.modeCount();
    const auto frames = photoSequence(m, 4);
    for (const int bundle : {1, 3}) {
        INFO(bundle << " frames a packet");
        StreamEncoder encoder;
        REQUIRE(encoder.open(settingsFor(f, 0.05f, bundle, 10), f.sd.data()) == Status::Ok);
        StreamDecoder decoder;
        REQUIRE(decoder.open(f.model) == Status::Ok);
        std::vector<Light> sent;
        std::vector<bool> held;
        std::vector<Light> got;
        std::vector<bool> got_held;
        std::vector<std::vector<float>> got_c;
        auto take = [&](const std::uint8_t* p, std::size_t n) {
            if (!n)
                return;
            StreamPacketResult r;
            Diagnostic why;
            INFO(why.message);
            REQUIRE(decoder.decodePacket(p, n, &r, &why) == Status::Ok);
            for (int i = 0; i < r.frames; ++i) {
                const float* c = nullptr;
                Light light;
                bool h = false;
                REQUIRE(decoder.frame(i, &c, nullptr, &light, &h));
                got.push_back(light);
                got_held.push_back(h);
                got_c.emplace_back(c, c + m);
            }
        };
        for (std::size_t i = 0; i < frames.size(); ++i) {
            const std::uint8_t* p = nullptr;
            std::size_t n = 0;
            // Every 7th frame the sender lost the face; frame 10 (a key frame) too.
            const bool lost = i % 7 == 3 || i == 10;
            held.push_back(lost);
            sent.push_back(lost ? (sent.empty() ? Light{} : sent.back()) : driftingLight(i));
            if (lost)
                REQUIRE(encoder.addHeldFrame(&p, &n) == Status::Ok);
            else
                REQUIRE(encoder.addFrame(frames[i].c.data(), m, frames[i].pose, sent.back(), &p, &n) == Status::Ok);
            take(p, n);
        }
        const std::uint8_t* p = nullptr;
        std::size_t n = 0;
        REQUIRE(encoder.flush(&p, &n) == Status::Ok);
        take(p, n);
        REQUIRE(got.size() == frames.size());  // every slot kept, held ones too
        CHECK(decoder.framesHeld() == std::uint64_t(std::count(held.begin(), held.end(), true)));
        CHECK(encoder.framesHeld() == decoder.framesHeld());
        CHECK(decoder.packetVersion() == stream::kVersion);
        for (std::size_t i = 0; i < got.size(); ++i) {
            INFO("frame " << i);
            CHECK(got_held[i] == held[i]);
            if (held[i] && i > 0) {
                // A held frame shows the frame before it again, exactly.
                CHECK(got_c[i] == got_c[i - 1]);
                for (int ch = 0; ch < 3; ++ch)
                    CHECK((got[i].gain[ch] == got[i - 1].gain[ch] && got[i].offset[ch] == got[i - 1].offset[ch]));
                continue;
            }
            // Within a step and its dead band: 1/128 of ln(gain), 1 grey level of offset.
            for (int ch = 0; ch < 3; ++ch) {
                CHECK(std::fabs(std::log(got[i].gain[ch] / sent[i].gain[ch])) <= 1.0 / 128 + 1e-6);
                CHECK(std::fabs(got[i].offset[ch] - sent[i].offset[ch]) <= 1.0f + 1e-5f);
            }
        }
        // The light is nearly free: a steady light codes as no change. (Against version 1, which
        // has none, with version 4: its bits start at one half, as version 1's do. Version 5's
        // start where real calls take them, and this sequence's jumps from photo to photo are
        // no call's: it costs 4-8% more in version 5, docs/avatar-stream.md, "Version 5".)
        auto steadyBytes = [&](int version) {
            StreamEncoder e;
            StreamSettings sv = settingsFor(f, 0.05f, bundle, 10);
            sv.packet_version = version;
            REQUIRE(e.open(sv, f.sd.data()) == Status::Ok);
            for (const auto& frame : frames)
                REQUIRE((version == 1 ? e.addFrame(frame.c.data(), m, frame.pose, &p, &n)
                                      : e.addFrame(frame.c.data(), m, frame.pose, Light{}, &p, &n)) == Status::Ok);
            REQUIRE(e.flush(&p, &n) == Status::Ok);
            return e.payloadBytes();
        };
        const std::uint64_t v1 = steadyBytes(1), v4 = steadyBytes(4);
        INFO("steady light: version 4 " << v4 << " bytes, version 1 (no light): " << v1);
        CHECK(v4 <= v1 + frames.size() / 8 + 16 * (frames.size() / 10 + 1));
    }
}

// A head turning and nodding slowly, with the fit's frame-to-frame jitter (a fraction of a
// degree), as aam-track measures it on a tracked video.
HeadAngles movingHead(std::size_t frame)
{
    const double t = double(frame) / 25.0;
    const double jitter = 0.3 * std::sin(12.9898 * double(frame)) * std::cos(78.233 * double(frame));
    return {float(20.0 * std::sin(0.8 * t) + jitter), float(-6.0 + 5.0 * std::cos(0.5 * t) - jitter),
            float(3.0 * std::sin(0.3 * t) + 0.5 * jitter)};
}

TEST_CASE("avatar stream: the head's angles travel with the face, frame by frame optional", "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq");
    const int m = f.model.modeCount();
    const auto frames = photoSequence(m, 4);
    for (const int bundle : {1, 3}) {
        INFO(bundle << " frames a packet");
        StreamEncoder encoder;
        REQUIRE(encoder.open(settingsFor(f, 0.05f, bundle, 10), f.sd.data()) == Status::Ok);
        StreamDecoder decoder;
        REQUIRE(decoder.open(f.model) == Status::Ok);
        std::vector<StreamFrame> got;
        std::vector<std::vector<float>> got_c;
        std::vector<HeadAngles> sent;
        std::vector<bool> sent_has, held, encoder_has;
        std::vector<HeadAngles> encoder_head;
        auto take = [&](const std::uint8_t* p, std::size_t n) {
            if (!n)
                return;
            StreamPacketResult r;
            Diagnostic why;
            INFO(why.message);
            REQUIRE(decoder.decodePacket(p, n, &r, &why) == Status::Ok);
            for (int i = 0; i < r.frames; ++i) {
                StreamFrame frame;
                REQUIRE(decoder.frame(i, &frame));
                got.push_back(frame);
                got_c.emplace_back(frame.c, frame.c + m);
            }
        };
        for (std::size_t i = 0; i < frames.size(); ++i) {
            const std::uint8_t* p = nullptr;
            std::size_t n = 0;
            // Every 7th frame lost (frame 10, a key frame, too); every 5th without angles (frame
            // 20, a key frame, too); frames 30-33 without angles, then angles again.
            const bool lost = i % 7 == 3 || i == 10;
            const bool angles = !(i % 5 == 2 || i == 20 || (i >= 30 && i <= 33));
            held.push_back(lost);
            sent.push_back(movingHead(i));
            sent_has.push_back(angles);
            if (lost)
                REQUIRE(encoder.addHeldFrame(&p, &n) == Status::Ok);
            else
                REQUIRE(encoder.addFrame(frames[i].c.data(), m, frames[i].pose, Light{}, angles ? &sent.back() : nullptr,
                                         &p, &n) == Status::Ok);
            const HeadAngles* mine = encoder.lastDecodedHeadAngles();
            encoder_has.push_back(mine != nullptr);
            encoder_head.push_back(mine ? *mine : HeadAngles{});
            take(p, n);
        }
        const std::uint8_t* p = nullptr;
        std::size_t n = 0;
        REQUIRE(encoder.flush(&p, &n) == Status::Ok);
        take(p, n);
        REQUIRE(got.size() == frames.size());
        CHECK(decoder.packetVersion() == stream::kVersion);
        int with_angles = 0;
        for (std::size_t i = 0; i < got.size(); ++i) {
            INFO("frame " << i);
            CHECK(got[i].held == held[i]);
            // What the encoder says the receiver gets is what it gets, bit for bit.
            REQUIRE(got[i].has_head_angles == encoder_has[i]);
            CHECK(std::memcmp(&got[i].head, &encoder_head[i], sizeof(HeadAngles)) == 0);
            if (held[i]) {
                // A held frame shows the frame before again, its angles (or none) too.
                if (i > 0) {
                    CHECK(got[i].has_head_angles == got[i - 1].has_head_angles);
                    CHECK(std::memcmp(&got[i].head, &got[i - 1].head, sizeof(HeadAngles)) == 0);
                    CHECK(got_c[i] == got_c[i - 1]);
                }
                continue;
            }
            REQUIRE(got[i].has_head_angles == sent_has[i]);
            if (!sent_has[i]) {
                CHECK((got[i].head.yaw == 0 && got[i].head.pitch == 0 && got[i].head.roll == 0));
                continue;
            }
            ++with_angles;
            // Within a step (the dead band keeps a level until the angle leaves it by one).
            CHECK(std::fabs(got[i].head.yaw - sent[i].yaw) <= stream::kHeadAngleStep + 1e-4f);
            CHECK(std::fabs(got[i].head.pitch - sent[i].pitch) <= stream::kHeadAngleStep + 1e-4f);
            CHECK(std::fabs(got[i].head.roll - sent[i].roll) <= stream::kHeadAngleStep + 1e-4f);
        }
        CHECK(with_angles > int(frames.size()) / 2);
    }
}

TEST_CASE("avatar stream: a steady head costs almost nothing, version 2 sends no angles", "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq");
    const int m = f.model.modeCount();
    const auto frames = photoSequence(m, 4);
    auto payload = [&](int version, bool angles, bool steady) {
        StreamSettings s = settingsFor(f, 0.05f, 1, 25);
        s.packet_version = version;
        StreamEncoder encoder;
        REQUIRE(encoder.open(s, f.sd.data()) == Status::Ok);
        StreamDecoder decoder;
        REQUIRE(decoder.open(f.model) == Status::Ok);
        const std::uint8_t* p = nullptr;
        std::size_t n = 0;
        for (std::size_t i = 0; i < frames.size(); ++i) {
            HeadAngles head = movingHead(i);
            if (steady)  // a still head whose yaw jitters within the dead band
                head = {float(12.3 + 0.2 * std::sin(double(i))), -4.0f, 1.5f};
            REQUIRE(encoder.addFrame(frames[i].c.data(), m, frames[i].pose, Light{}, angles ? &head : nullptr, &p, &n) ==
                    Status::Ok);
            StreamPacketResult r;
            REQUIRE(decoder.decodePacket(p, n, &r) == Status::Ok);
            StreamFrame frame;
            REQUIRE(decoder.frame(0, &frame));
            CHECK(frame.has_head_angles == (angles && version >= 3));
        }
        return encoder.payloadBytes();
    };
    const std::uint64_t without = payload(3, false, false), v2 = payload(2, true, false);
    const std::uint64_t steady = payload(3, true, true), moving = payload(3, true, false);
    const std::uint64_t key_frames = frames.size() / 25 + 1;
    INFO("bytes: no angles " << without << ", version 2 " << v2 << ", steady head " << steady << ", moving head "
                             << moving << " over " << frames.size() << " frames");
    // Version 2 is the stream without the angles' flag: at most that bit a frame less.
    CHECK(v2 <= without);
    CHECK(without <= v2 + frames.size() / 8 + key_frames);
    // A still head: at each key frame its absolute angles (about 4 bytes) and the adaptive bits
    // learning again that the angles do not move (about 3 bytes), and little else.
    CHECK(steady <= without + 8 * key_frames + frames.size() / 8);
    // A moving one costs more, but a few bits a frame (1.5 bytes at most).
    CHECK(moving > steady);
    CHECK(moving <= without + 3 * frames.size() / 2);
}

TEST_CASE("avatar stream: a version 1 stream is still decoded, in the model's own light", "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq");
    const int m = f.model.modeCount();
    const auto frames = photoSequence(m, 2);
    StreamSettings s = settingsFor(f, 0.05f, 2, 10);
    s.packet_version = 1;
    StreamEncoder encoder;
    REQUIRE(encoder.open(s, f.sd.data()) == Status::Ok);
    StreamDecoder decoder;
    REQUIRE(decoder.open(f.model) == Status::Ok);
    int decoded = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const std::uint8_t* p = nullptr;
        std::size_t n = 0;
        if (i == 5)
            REQUIRE(encoder.addHeldFrame(&p, &n) == Status::Ok);  // no flag in version 1: a repeat
        else
            REQUIRE(encoder.addFrame(frames[i].c.data(), m, frames[i].pose, driftingLight(i), &p, &n) == Status::Ok);
        if (!n)
            continue;
        REQUIRE((p[0] >> 4) == 0xA);
        if (p[0] & 0x08)
            CHECK(p[2] == 1);  // the key packet says version 1
        StreamPacketResult r;
        REQUIRE(decoder.decodePacket(p, n, &r) == Status::Ok);
        for (int k = 0; k < r.frames; ++k, ++decoded) {
            const float* c = nullptr;
            Light light;
            bool held = true;
            REQUIRE(decoder.frame(k, &c, nullptr, &light, &held));
            CHECK_FALSE(held);
            for (int ch = 0; ch < 3; ++ch)
                CHECK((light.gain[ch] == 1.0f && light.offset[ch] == 0.0f));
            for (int j = 0; j < m; ++j)
                CHECK(std::fabs(c[j] - (decoded == 5 ? frames[4] : frames[std::size_t(decoded)]).c[std::size_t(j)]) <=
                      0.5f * decoder.step(j) + 1e-4f);
        }
    }
    CHECK(decoder.packetVersion() == 1);
    CHECK(decoded >= int(frames.size()) - 1);
}

TEST_CASE("the renderer draws the face in a light: contrast about mid-grey, then brightness", "[runtime][render]")
{
    const Fixture f("cootes-colour-dense.aamq");
    std::vector<std::uint8_t> arena_bytes(arenaBytes(f.model) + 16);
    void* arena = arena_bytes.data() + (16 - reinterpret_cast<std::uintptr_t>(arena_bytes.data()) % 16) % 16;
    Renderer renderer;
    REQUIRE(renderer.init(f.model, arena, arenaBytes(f.model)) == Status::Ok);
    const auto frames = photoSequence(f.model.modeCount(), 1);
    const float* c = frames[3].c.data();
    const int m = f.model.modeCount();
    const Pose pose = frames[3].pose;
    auto draw = [&](const Light* light) {
        std::vector<std::uint8_t> px(640 * 480 * 3);
        REQUIRE(renderer.render(c, m, pose, {px.data(), 640, 480, 640 * 3, PixelFormat::Rgb888}, {0, 255, 0}, light) ==
                Status::Ok);
        return px;
    };
    const auto plain = draw(nullptr);
    // The identity is the model's own light, byte for byte.
    const Light identity;
    CHECK(draw(&identity) == plain);
    Light dim;
    dim.gain[0] = 0.8f, dim.gain[1] = 1.1f, dim.gain[2] = 0.9f;
    dim.offset[0] = -20.0f, dim.offset[1] = 5.0f, dim.offset[2] = 12.0f;
    const auto lit = draw(&dim);
    long face = 0, off = 0;
    for (std::size_t p = 0; p < plain.size(); p += 3) {
        if (plain[p] == 0 && plain[p + 1] == 255 && plain[p + 2] == 0)
            continue;  // background
        for (int ch = 0; ch < 3; ++ch) {
            const double want = dim.gain[ch] * (plain[p + std::size_t(ch)] - 128.0) + 128.0 + dim.offset[ch];
            if (want < 2 || want > 253 || plain[p + std::size_t(ch)] < 2 || plain[p + std::size_t(ch)] > 253)
                continue;  // clamped one way or the other
            ++face;
            // Applied before the blend and the rounding to bytes: within a grey level or two.
            off += std::fabs(lit[p + std::size_t(ch)] - want) > 2.0 ? 1 : 0;
        }
    }
    CHECK(face > 30000);
    CHECK(off == 0);
    // Out of range or not a number: refused, nothing drawn.
    for (const float bad_gain : {0.0f, 0.01f, 17.0f, NAN}) {
        Light bad;
        bad.gain[1] = bad_gain;
        std::vector<std::uint8_t> px(640 * 480 * 3, 7);
        CHECK(renderer.render(c, m, pose, {px.data(), 640, 480, 640 * 3, PixelFormat::Rgb888}, {0, 0, 0}, &bad) ==
              Status::BadParams);
        CHECK(px[0] == 7);
    }
    Light far;
    far.offset[2] = 600.0f;
    std::vector<std::uint8_t> px(640 * 480 * 3);
    CHECK(renderer.render(c, m, pose, {px.data(), 640, 480, 640 * 3, PixelFormat::Rgb888}, {0, 0, 0}, &far) ==
          Status::BadParams);
}

// A sender that restarts begins again at sequence 0 with a key frame. Its 8-bit counter says
// nothing about frames lost: after 249 frames of the first run the gap to 0 is 7, which the
// decoder once counted as 7 lost frames.
TEST_CASE("avatar stream: a sender that restarts is not counted as lost frames", "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq");
    auto frames = photoSequence(f.model.modeCount(), 12);  // 253 frames
    frames.resize(249);
    const StreamSettings s = settingsFor(f, 0.05f, 1, 25);
    const auto first = encode(f, s, frames);
    const auto second = encode(f, s, std::vector<aam::stream::ParamFrame>(frames.begin(), frames.begin() + 60));
    REQUIRE(first.size() == 249);
    REQUIRE(second.front()[1] == 0);
    StreamDecoder decoder;
    REQUIRE(decoder.open(f.model) == Status::Ok);
    for (const auto* run : {&first, &second})
        for (const Packet& p : *run) {
            StreamPacketResult r;
            REQUIRE(decoder.decodePacket(p.data(), p.size(), &r) == Status::Ok);
            CHECK(r.lost_frames == 0);
            CHECK(r.restart == (run == &second && &p == &second.front()));
        }
    CHECK(decoder.framesLost() == 0);
    CHECK(decoder.restarts() == 1);
    CHECK(decoder.framesDecoded() == 249 + 60);

    // A restart whose first key frame is lost too: the first key frame it is heard from is at
    // sequence 25. After the receiver's silence resync (2 s without a packet) that is a restart;
    // without a silence the decoder cannot tell it from a loss of the 15 packets 10..24.
    for (const bool silence : {true, false}) {
        StreamDecoder d;
        REQUIRE(d.open(f.model) == Status::Ok);
        for (int i = 0; i < 10; ++i)
            REQUIRE(d.decodePacket(first[std::size_t(i)].data(), first[std::size_t(i)].size(), nullptr) == Status::Ok);
        if (silence)
            d.resync();
        for (std::size_t i = 25; i < second.size(); ++i) {
            StreamPacketResult r;
            REQUIRE(d.decodePacket(second[i].data(), second[i].size(), &r) == Status::Ok);
            CHECK(r.restart == (silence && i == 25));
        }
        CHECK(d.framesLost() == (silence ? 0u : 15u));
        CHECK(d.restarts() == (silence ? 1u : 0u));
        CHECK(d.framesDecoded() == 10 + 35);
    }
}

// Garbage that passes the CRC (repaired, as a hostile sender or a broken relay would) carries
// sequence numbers that mean nothing: 100 such packets among 122 frames were once counted as
// 3585 lost frames, and each one out of sequence dropped the receiver back to waiting for a key
// frame. Only packets taken count: a real loss is still counted, exactly.
TEST_CASE("avatar stream: the lost-frame count is true among garbage packets with valid CRCs", "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq");
    auto frames = photoSequence(f.model.modeCount(), 6);  // 127 frames
    frames.resize(122);
    const std::uint32_t id = modelFingerprint(f.model);
    // Version 3 spells every packet's number out; version 4 a key packet's only (a delta
    // packet's CRC covers it, so garbage deltas, repaired without it, fail).
    for (const int version : {3, 4}) {
        StreamSettings s = settingsFor(f, 0.05f, 1, 25);
        s.packet_version = version;
        const auto packets = encode(f, s, frames);
        REQUIRE(packets.size() == 122);
        for (const int dropped : {-1, 40}) {  // none; the delta packet 40 (the next key frame is 50)
            std::uint32_t state = 2024;
            auto next = [&] { return state = state * 1664525u + 1013904223u; };
            StreamDecoder decoder;
            REQUIRE(decoder.open(f.model) == Status::Ok);
            int garbage = 0, real_taken = 0, garbage_taken = 0;
            for (std::size_t i = 0; i < packets.size(); ++i) {
                while (garbage < 100 && next() % 2 == 0) {
                    Packet p(6 + next() % 40);
                    for (auto& b : p)
                        b = std::uint8_t(next() >> 13);
                    p[0] = std::uint8_t(0xA0 | (next() % 16));  // a stream packet's kind: delta or key, 1..8 frames
                    repairCrc(p, id);
                    ++garbage;
                    garbage_taken += decoder.decodePacket(p.data(), p.size(), nullptr) == Status::Ok ? 1 : 0;
                }
                if (int(i) == dropped)
                    continue;
                StreamPacketResult r;
                real_taken += decoder.decodePacket(packets[i].data(), packets[i].size(), &r) == Status::Ok ? 1 : 0;
            }
            INFO("version " << version << ", dropped " << dropped << ": " << garbage << " garbage packets, "
                            << garbage_taken << " of them taken");
            REQUIRE(garbage == 100);
            CHECK(garbage_taken == 0);
            CHECK(decoder.refused() == std::uint64_t(100 + (dropped < 0 ? 0 : 9)));  // and 41..49 wait for key 50
            CHECK(decoder.framesLost() == (dropped < 0 ? 0u : 10u));                 // 40..49
            CHECK(real_taken == (dropped < 0 ? 122 : 122 - 10));
            CHECK(decoder.restarts() == 0);
        }
    }
}

// A packet that comes late (reordered behind the next) is still taken: a delta out of sequence
// is refused without moving the decoder's place, and the lost count is the frames not shown.
TEST_CASE("avatar stream: a delta packet after a gap leaves the decoder waiting for the one it expects",
          "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq");
    const auto frames = photoSequence(f.model.modeCount(), 2);  // 43 frames
    const auto packets = encode(f, settingsFor(f, 0.05f, 1, 25), frames);
    const Decoded whole = decodeAll(f, packets);
    StreamDecoder decoder;
    REQUIRE(decoder.open(f.model) == Status::Ok);
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < packets.size(); ++i)
        order.push_back(i);
    std::swap(order[10], order[11]);  // 11 arrives before 10
    std::vector<std::size_t> refused;
    for (std::size_t i : order) {
        StreamPacketResult r;
        if (decoder.decodePacket(packets[i].data(), packets[i].size(), &r) != Status::Ok) {
            refused.push_back(i);
            CHECK(r.reason == StreamRefusal::NoKeyFrame);
            CHECK(r.lost_frames == 0);
            continue;
        }
        CHECK(r.lost_frames == (i == 25 ? 14 : 0));
        const float* c = nullptr;
        REQUIRE(decoder.frame(0, &c, nullptr));
        CHECK(std::vector<float>(c, c + f.model.modeCount()) == whole.c[i]);
    }
    // 10 was taken when it came; 11 (refused, as it came first) and 12..24 wait for the key
    // frame at 25, which counts them: 14 frames the receiver did not show.
    std::vector<std::size_t> expected;
    for (std::size_t i = 11; i < 25; ++i)
        expected.push_back(i);
    CHECK(refused == expected);
    CHECK(decoder.framesLost() == 14);
}

// Version 4's delta packets are bare: no kind byte, and no sequence number (the CRC covers the
// number the receiver expects). Each is about two bytes shorter (at 25 packets a second, 0.3-0.4
// kbit/s of a call's 2; the mark that keeps its first byte below the kinds costs 0.68 bits) and
// decodes to the same values as version 3's.
TEST_CASE("avatar stream: version 4 delta packets are bare, their number in the CRC only, two bytes shorter",
          "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq");
    const auto frames = photoSequence(f.model.modeCount(), 2);  // 43 frames
    for (int bundle : {1, 3}) {
        INFO(bundle << " frames a packet");
        StreamSettings s3 = settingsFor(f, 0.05f, bundle, 12), s4 = s3;
        s3.packet_version = 3;
        s4.packet_version = 4;
        const auto v3 = encode(f, s3, frames), v4 = encode(f, s4, frames);
        REQUIRE(v3.size() == v4.size());
        int keys = 0;
        std::size_t saved = 0;
        for (std::size_t i = 0; i < v3.size(); ++i) {
            INFO("packet " << i);
            REQUIRE(isKey(v3[i]) == isKey(v4[i]));
            keys += isKey(v4[i]) ? 1 : 0;
            // A key packet keeps its kind and number and gains the flags byte; a delta packet
            // loses both; its values may take a byte more or less for the mark (and the bundle's end).
            if (isKey(v4[i])) {
                CHECK(v4[i].size() == v3[i].size() + 1);
            } else {
                CHECK(v4[i][0] < 0xA0);
                CHECK(v3[i].size() - v4[i].size() >= 1);
                CHECK(v3[i].size() - v4[i].size() <= 3);  // the coded part too may end a byte sooner
                saved += v3[i].size() - v4[i].size();
            }
        }
        CHECK(keys == 4);  // frames 0, 12, 24, 36
        const std::size_t deltas = v3.size() - std::size_t(keys);
        INFO(saved << " bytes saved over " << deltas << " delta packets");
        CHECK(saved * 10 >= deltas * 15);  // 1.5 bytes a packet at least
        const Decoded a = decodeAll(f, v3), b = decodeAll(f, v4);
        CHECK(a.c == b.c);
        REQUIRE(a.pose.size() == b.pose.size());
        for (std::size_t i = 0; i < a.pose.size(); ++i)
            CHECK(std::memcmp(&a.pose[i], &b.pose[i], sizeof(Pose)) == 0);
    }

    // Out of sequence, without a number to read: a duplicate is refused as one, a packet after
    // a loss waits for the key frame, which counts the loss; the number expected moves on only
    // with a packet taken.
    const auto packets = encode(f, settingsFor(f, 0.05f, 1, 12), frames);
    StreamDecoder decoder;
    REQUIRE(decoder.open(f.model) == Status::Ok);
    StreamPacketResult r;
    Diagnostic why;
    for (int i = 0; i < 5; ++i)
        REQUIRE(decoder.decodePacket(packets[std::size_t(i)].data(), packets[std::size_t(i)].size(), &r) == Status::Ok);
    CHECK(decoder.expectedSequence() == 5);
    CHECK(decoder.decodePacket(packets[4].data(), packets[4].size(), &r, &why) == Status::BadContent);
    CHECK(r.reason == StreamRefusal::Stale);
    CHECK(std::string(why.message) == "packet 4 is older than the expected 5");
    // Packet 5 lost: 6..11 follow a loss and are refused, untaken.
    for (int i = 6; i < 12; ++i) {
        CHECK(decoder.decodePacket(packets[std::size_t(i)].data(), packets[std::size_t(i)].size(), &r, &why) ==
              Status::BadContent);
        CHECK(r.reason == StreamRefusal::NoKeyFrame);
        CHECK(std::string(why.message) == "packet " + std::to_string(i) + " follows a loss: waiting for a key frame");
    }
    CHECK(decoder.expectedSequence() == 5);
    REQUIRE(decoder.decodePacket(packets[12].data(), packets[12].size(), &r) == Status::Ok);
    CHECK(r.key);
    CHECK(r.lost_frames == 7);  // 5..11
    CHECK(decoder.expectedSequence() == 13);
    REQUIRE(decoder.decodePacket(packets[13].data(), packets[13].size(), &r) == Status::Ok);
    CHECK(r.sequence == 13);
}

// Version 5 leaves a key packet's usual settings out (12 bytes instead of 24 with aam-track's
// defaults) and starts the coder's bits where real calls take them (what that saves is
// measured on real calls: tests/track/track_pose3d_test.sh, docs/avatar-stream.md). Every
// setting still travels, each optional field when it differs from its usual value, and the
// frames decode to version 4's values exactly.
TEST_CASE("avatar stream: version 5 keeps the settings short and decodes version 4's values", "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq");
    const auto frames = photoSequence(f.model.modeCount(), 2);  // 43 frames
    StreamSettings usual = settingsFor(f, 0.2f, 1, 50);
    usual.translation_step = 0.2f, usual.rotation_step = 0.002f, usual.log_scale_step = 0.002f;
    // The usual settings, then each optional field away from its usual value, then all of them.
    std::vector<StreamSettings> cases{usual};
    for (int field = 0; field <= 8; ++field) {
        StreamSettings s = usual;
        if (field == 0 || field == 8)
            s.frame_rate = 30;
        if (field == 1 || field == 8)
            s.translation_step = 0.05f;
        if (field == 2 || field == 8)
            s.rotation_step = 0.0005f;
        if (field == 3 || field == 8)
            s.log_scale_step = 0.0005f;
        if (field == 4 || field == 8)
            s.key_interval = 12;
        if (field == 5 || field == 8)
            s.frames_per_packet = 3;
        if (field == 6 || field == 8)
            s.step_exponent = 0.5f;
        if (field == 7 || field == 8)
            s.expression_apart = true;
        cases.push_back(s);
    }
    for (std::size_t k = 0; k < cases.size(); ++k) {
        INFO("case " << k);
        StreamSettings s4 = cases[k], s5 = cases[k];
        s4.packet_version = 4;
        s5.packet_version = 5;
        const auto v4 = encode(f, s4, frames), v5 = encode(f, s5, frames);
        REQUIRE(v4.size() == v5.size());
        REQUIRE(isKey(v5[0]));
        CHECK(v5[0][2] == 5);
        // The presence byte names exactly the fields away from their usual values.
        const int expected = k == 0 ? 0 : k == cases.size() - 1 ? 0xFF : 1 << (k - 1);
        CHECK(int(v5[0][kPresenceAt]) == expected);
        std::size_t optional = 0;
        for (int i = 0; i < 8; ++i)
            optional += (expected >> i & 1) ? std::size_t(kOptionalBytes[i]) : 0;
        // The coded values start right after the settings: their first byte is no longer the
        // header's (the same coder state would give the same byte: checked by decoding).
        const Decoded a = decodeAll(f, v4), b = decodeAll(f, v5);
        CHECK(a.c == b.c);
        REQUIRE(a.pose.size() == b.pose.size());
        for (std::size_t i = 0; i < a.pose.size(); ++i)
            CHECK(std::memcmp(&a.pose[i], &b.pose[i], sizeof(Pose)) == 0);
        // Every setting arrives as the encoder rounded it.
        StreamEncoder encoder;
        REQUIRE(encoder.open(s5, f.sd.data()) == Status::Ok);
        StreamDecoder decoder;
        REQUIRE(decoder.open(f.model) == Status::Ok);
        REQUIRE(decoder.decodePacket(v5[0].data(), v5[0].size(), nullptr) == Status::Ok);
        const StreamSettings& sent = encoder.settings();
        const StreamSettings& got = decoder.settings();
        CHECK(got.frame_rate == sent.frame_rate);
        CHECK(got.frame_width == sent.frame_width);
        CHECK(got.frame_height == sent.frame_height);
        CHECK(got.q == sent.q);
        CHECK(got.translation_step == sent.translation_step);
        CHECK(got.rotation_step == sent.rotation_step);
        CHECK(got.log_scale_step == sent.log_scale_step);
        CHECK(got.key_interval == sent.key_interval);
        CHECK(got.frames_per_packet == sent.frames_per_packet);
        CHECK(got.step_exponent == sent.step_exponent);
        CHECK(got.expression_apart == sent.expression_apart);
        CHECK(decoder.packetVersion() == 5);

        // Cut anywhere inside its optional fields (the CRC repaired): refused as too short.
        // (Cut after them, it is a shorter key frame whose values fail or run out: not taken
        // for the settings it lacks.)
        const std::uint32_t id = modelFingerprint(f.model);
        for (std::size_t cut = 0; cut < optional; ++cut) {
            Packet p(v5[0].begin(), v5[0].begin() + std::ptrdiff_t(kPresenceAt + 1 + cut));
            p.resize(p.size() + 2);
            repairCrc(p, id);
            StreamDecoder d;
            REQUIRE(d.open(f.model) == Status::Ok);
            StreamPacketResult r;
            Diagnostic why;
            INFO("cut after " << cut << " of " << optional << " optional bytes");
            CHECK(d.decodePacket(p.data(), p.size(), &r, &why) == Status::BadContent);
            CHECK(r.reason == StreamRefusal::TooShort);
            CHECK(std::string(why.message).find("ends inside its settings") != std::string::npos);
        }
    }

    // An optional field out of range is refused as the header's, as in version 4.
    StreamSettings s5 = usual;
    s5.frames_per_packet = 3;
    Packet p = encode(f, s5, frames)[0];
    REQUIRE(p[kPresenceAt] == 1 << 5);
    p[kPresenceAt + 1] = 9;  // frames per packet: 1..8
    repairCrc(p, modelFingerprint(f.model));
    StreamDecoder d;
    REQUIRE(d.open(f.model) == Status::Ok);
    StreamPacketResult r;
    Diagnostic why;
    CHECK(d.decodePacket(p.data(), p.size(), &r, &why) == Status::BadContent);
    CHECK(r.reason == StreamRefusal::BadHeader);
    CHECK(std::string(why.message).find("frames per packet") != std::string::npos);
}

// Version 4's settings say whether c is the expression apart from the head's turn (aam-track
// --frontal-c): a receiver must put the turn back, and one that cannot must not draw it. Older
// versions cannot say it, so the encoder refuses it for them; flags this program does not know
// are refused, in key packets and file headers alike.
TEST_CASE("avatar stream: the expression apart from the pose is said in the settings, from version 4",
          "[runtime][stream]")
{
    const Fixture f("cootes-colour-dense.aamq");
    const auto frames = photoSequence(f.model.modeCount(), 1);
    StreamSettings s = settingsFor(f, 0.05f, 1, 10);
    s.expression_apart = true;
    const auto packets = encode(f, s, frames);
    StreamDecoder decoder;
    REQUIRE(decoder.open(f.model) == Status::Ok);
    REQUIRE(decoder.decodePacket(packets[0].data(), packets[0].size(), nullptr) == Status::Ok);
    CHECK(decoder.settings().expression_apart);
    StreamEncoder encoder;
    REQUIRE(encoder.open(s, f.sd.data()) == Status::Ok);
    CHECK(encoder.settings().expression_apart);
    std::uint8_t header[stream::kFileHeaderBytes];
    encoder.fileHeader(header);
    CHECK(header[35] == 1);
    StreamDecoder reader;
    REQUIRE(reader.open(f.model) == Status::Ok);
    REQUIRE(reader.readFileHeader(header, sizeof header) == Status::Ok);
    CHECK(reader.settings().expression_apart);
    // Without the flag: c as seen.
    StreamDecoder plain;
    REQUIRE(plain.open(f.model) == Status::Ok);
    const auto seen = encode(f, settingsFor(f, 0.05f, 1, 10), frames);
    REQUIRE(plain.decodePacket(seen[0].data(), seen[0].size(), nullptr) == Status::Ok);
    CHECK_FALSE(plain.settings().expression_apart);

    Diagnostic why;
    for (const int version : {3, 2, 1}) {
        StreamSettings old = s;
        old.packet_version = version;
        StreamEncoder e;
        CHECK(e.open(old, f.sd.data(), &why) == Status::BadOption);
        CHECK(std::string(why.message).find("the expression apart from the pose needs packet version 4") !=
              std::string::npos);
    }

    // A flag of a later version: refused, in a key packet (CRC repaired; versions 4 and 5 keep
    // the flags in different places) and in a file header.
    for (const int version : {4, 5}) {
        StreamSettings sv = s;
        sv.packet_version = version;
        Packet later = encode(f, sv, frames)[0];
        REQUIRE(later[2] == version);
        const std::size_t flags_at = flagsOffset(later);
        CHECK(later[flags_at] == 1);
        later[flags_at] |= 0x02;
        repairCrc(later, modelFingerprint(f.model));
        StreamDecoder d;
        REQUIRE(d.open(f.model) == Status::Ok);
        StreamPacketResult r;
        INFO("version " << version);
        CHECK(d.decodePacket(later.data(), later.size(), &r, &why) == Status::BadContent);
        CHECK(r.reason == StreamRefusal::BadHeader);
        CHECK(std::string(why.message).find("flags") != std::string::npos);
    }
    std::uint8_t bad_header[stream::kFileHeaderBytes];
    std::memcpy(bad_header, header, sizeof header);
    bad_header[35] = 0x03;
    const std::uint32_t crc = crc32(bad_header, 36);
    for (int i = 0; i < 4; ++i)
        bad_header[36 + i] = std::uint8_t(crc >> (8 * i));
    CHECK(reader.readFileHeader(bad_header, sizeof bad_header, &why) == Status::BadHeader);
    CHECK(std::string(why.message).find("flags") != std::string::npos);
}
