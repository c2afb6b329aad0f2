// libFuzzer target for the avatar stream decoder (runtime/src/avatar_stream.cpp), run by
// scripts/ci/30-runtime-fuzz.sh. Each input is tried three ways:
//   1. as a stream file: the header checked, then u16-length-prefixed packets and the end record
//      (a length of 0), as aam-play --stream-file reads them;
//   2. as UDP datagrams: the same records fed to a receiver that is not bound to a file header;
//   3. as 2., with every packet's CRC repaired for the decoder's model (and a key frame's model id
//      set to it), so that mutations reach the value decoding behind the checks.
// Whatever decodes must be in range (|c| <= 8 sd, a finite positive scale <= 1e4, |t| <= 65536,
// |rotation| <= pi + a step); anything else aborts.
//
// Built with -DAAM_STREAM_MAKE_SEEDS it is instead the seed maker: real stream files from the
// bundled man's parameter sequence (tests/player/data/cootes-photos.params), several settings.
#include "aamrt/avatar_stream.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

// The mode standard deviations of tests/runtime/fixtures/cootes-colour-dense.aamq.
constexpr int kModes = 11;
constexpr float kSd[kModes] = {13.152562141418457f, 9.262845039367676f, 7.5319366455078125f, 6.77421760559082f,
                               5.626640796661377f,  4.728102207183838f, 4.523641109466553f,  3.908085346221924f,
                               3.43133544921875f,   3.2683558464050293f, 2.8723793029785156f};

// The fuzzer's alone, as repair() (the seed maker, the same file, uses neither).
[[maybe_unused]] void checkFrames(const aamrt::StreamDecoder& decoder, const aamrt::StreamPacketResult& r)
{
    for (int i = 0; i < r.frames; ++i) {
        aamrt::StreamFrame frame;
        if (!decoder.frame(i, &frame))
            std::abort();
        const float* c = frame.c;
        const aamrt::Pose& pose = frame.pose;
        const aamrt::Light& light = frame.light;
        // The head's angles: within +-180 degrees, and none at all (0) when the frame has none.
        const aamrt::HeadAngles& head = frame.head;
        if (!(std::fabs(head.yaw) <= 180.0f && std::fabs(head.pitch) <= 180.0f && std::fabs(head.roll) <= 180.0f))
            std::abort();
        if (!frame.has_head_angles && (head.yaw != 0.0f || head.pitch != 0.0f || head.roll != 0.0f))
            std::abort();
        // Whatever arrives, the renderer takes the light it decodes to.
        for (int ch = 0; ch < 3; ++ch)
            if (!(light.gain[ch] >= 1.0f / aamrt::kMaxLightGain && light.gain[ch] <= aamrt::kMaxLightGain &&
                  std::fabs(light.offset[ch]) <= aamrt::kMaxLightOffset))
                std::abort();
        for (int j = 0; j < kModes; ++j)
            if (!(std::fabs(c[j]) <= 8.0f * kSd[j] * 1.0001f))
                std::abort();
        if (!(pose.scale > 0 && pose.scale <= 1e4f && std::fabs(pose.tx) <= 65536.0f &&
              std::fabs(pose.ty) <= 65536.0f && std::fabs(pose.rotation) <= 3.15f + decoder.settings().rotation_step))
            std::abort();
    }
}

std::uint16_t crc16(const std::uint8_t* data, std::size_t size, std::uint16_t crc)
{
    for (std::size_t i = 0; i < size; ++i) {
        crc = std::uint16_t(crc ^ (data[i] << 8));
        for (int k = 0; k < 8; ++k)
            crc = std::uint16_t(crc & 0x8000 ? (crc << 1) ^ 0x1021 : crc << 1);
    }
    return crc;
}

// A version 4 delta packet's CRC covers the sequence number the decoder expects (`decoder`'s,
// when its stream is of version 4), which the packet does not carry.
[[maybe_unused]] void repair(std::uint8_t* p, std::size_t n, std::uint32_t id, const aamrt::StreamDecoder& decoder)
{
    if (n < 3)
        return;
    const bool key = (p[0] & 0xF8) == 0xA8;
    if (key && n >= 2 + 1 + 4 + 2)  // a key frame: kind, sequence, version, model id first in every version's settings, ..., CRC
        for (int i = 0; i < 4; ++i)
            p[3 + i] = std::uint8_t(id >> (8 * i));
    std::uint8_t ids[5];
    for (int i = 0; i < 4; ++i)
        ids[i] = std::uint8_t(id >> (8 * i));
    ids[4] = decoder.expectedSequence();
    const bool implicit = !key && decoder.packetVersion() >= 4;
    const std::uint16_t crc = crc16(p, n - 2, crc16(ids, implicit ? 5 : 4, 0xFFFF));
    p[n - 2] = std::uint8_t(crc);
    p[n - 1] = std::uint8_t(crc >> 8);
}

}  // namespace

#ifndef AAM_STREAM_MAKE_SEEDS

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::uint32_t id = aamrt::modelFingerprint(kSd, kModes);
    static aamrt::StreamDecoder file, udp, repaired;
    file.open(id, kSd, kModes);
    udp.open(id, kSd, kModes);
    repaired.open(id, kSd, kModes);
    const bool header_ok = file.readFileHeader(data, size) == aamrt::Status::Ok;
    std::size_t at = size >= aamrt::stream::kFileHeaderBytes ? aamrt::stream::kFileHeaderBytes : 0;
    static std::uint8_t copy[aamrt::stream::kMaxPacketBytes + 2];
    while (at + 2 <= size) {
        const std::size_t n = std::size_t(data[at]) | std::size_t(data[at + 1]) << 8;
        const std::size_t take = n <= size - at - 2 ? n : size - at - 2;
        const std::uint8_t* packet = data + at + 2;
        aamrt::StreamPacketResult r;
        aamrt::Diagnostic why;
        if (header_ok && n == 0) {  // the end record: its counts are whatever it says, if its CRC holds
            std::uint32_t packets = 0, frames = 0;
            const std::size_t record = size - at < aamrt::stream::kEndRecordBytes ? size - at : aamrt::stream::kEndRecordBytes;
            file.readFileEndRecord(data + at, record, &packets, &frames, &why);
        }
        if (header_ok && file.decodePacket(packet, take, &r, &why) == aamrt::Status::Ok)
            checkFrames(file, r);
        if (udp.decodePacket(packet, take, &r) == aamrt::Status::Ok)
            checkFrames(udp, r);
        if (take <= aamrt::stream::kMaxPacketBytes) {
            std::memcpy(copy, packet, take);
            repair(copy, take, id, repaired);
            if (repaired.decodePacket(copy, take, &r) == aamrt::Status::Ok)
                checkFrames(repaired, r);
        }
        at += 2 + take;
    }
    return 0;
}

#else

// make_stream_seeds PARAMS OUTDIR: stream files of the real sequence with several settings.
int main(int argc, char** argv)
{
    if (argc != 3)
        return std::fprintf(stderr, "usage: make_stream_seeds PARAMS OUTDIR\n"), 2;
    std::FILE* in = std::fopen(argv[1], "r");
    if (!in)
        return std::perror(argv[1]), 1;
    std::vector<std::vector<float>> frames;
    char line[4096];
    while (std::fgets(line, sizeof line, in)) {
        if (char* hash = std::strchr(line, '#'))
            *hash = 0;
        std::vector<float> values;
        char* p = line;
        for (char* end; (values.size() < kModes + 4) && (std::strtof(p, &end), end != p); p = end)
            values.push_back(std::strtof(p, nullptr));
        if (values.size() == kModes + 4)
            frames.push_back(values);
    }
    std::fclose(in);
    // Half the variants carry the head's angles (packet version 3 on), every fifth frame without;
    // versions 5 and 4 with and without their flag (the expression apart from the pose), version
    // 5's short settings with all the usual values (key 50: aam-track's steps) and with unusual
    // ones, and version 3, whose delta packets spell their sequence numbers out.
    const struct {
        float q;
        int bundle, key;
        bool angles;
        int version;
        bool apart;
    } variants[] = {{0.05f, 1, 25, true, 5, true},  {0.02f, 3, 4, false, 4, false}, {0.3f, 8, 10, true, 3, false},
                    {1.0f, 2, 1, false, 5, false}, {0.2f, 1, 50, true, 5, false},  {0.08f, 1, 50, true, 4, true}};
    int written = 0;
    for (const auto& v : variants) {
        aamrt::StreamSettings s;
        s.model_id = aamrt::modelFingerprint(kSd, kModes);
        s.mode_count = kModes;
        s.frame_width = 640;
        s.frame_height = 480;
        s.q = v.q;
        s.frames_per_packet = v.bundle;
        s.key_interval = v.key;
        s.packet_version = v.version;
        s.expression_apart = v.apart;
        if (v.key == 50)
            s.translation_step = 0.2f, s.rotation_step = 0.002f, s.log_scale_step = 0.002f;
        aamrt::StreamEncoder encoder;
        if (encoder.open(s, kSd) != aamrt::Status::Ok)
            return 1;
        std::vector<std::uint8_t> file(aamrt::stream::kFileHeaderBytes);
        encoder.fileHeader(file.data());
        auto put = [&](const std::uint8_t* p, std::size_t n) {
            if (!n)
                return;
            file.push_back(std::uint8_t(n));
            file.push_back(std::uint8_t(n >> 8));
            file.insert(file.end(), p, p + n);
        };
        for (std::size_t i = 0; i < frames.size(); ++i) {
            const auto& f = frames[i];
            const std::uint8_t* p = nullptr;
            std::size_t n = 0;
            const aamrt::Pose pose{f[kModes], f[kModes + 1], f[kModes + 2], f[kModes + 3]};
            // A head turning with the face's in-plane rotation, nodding slowly.
            const aamrt::HeadAngles head{float(25.0 * std::sin(0.2 * double(i))), float(10.0 * std::cos(0.1 * double(i))),
                                         float(f[kModes + 1] * 57.29578f)};
            encoder.addFrame(f.data(), kModes, pose, aamrt::Light{}, v.angles && i % 5 != 4 ? &head : nullptr, &p, &n);
            put(p, n);
        }
        const std::uint8_t* p = nullptr;
        std::size_t n = 0;
        encoder.flush(&p, &n);
        put(p, n);
        std::uint8_t end[aamrt::stream::kEndRecordBytes];
        encoder.fileEndRecord(end);
        file.insert(file.end(), end, end + sizeof end);
        char path[4096];
        std::snprintf(path, sizeof path, "%s/stream-%d.aams", argv[2], written++);
        std::FILE* out = std::fopen(path, "wb");
        if (!out || std::fwrite(file.data(), 1, file.size(), out) != file.size() || std::fclose(out) != 0)
            return std::perror(path), 1;
    }
    std::printf("%d stream seeds from %zu frames\n", written, frames.size());
    return 0;
}

#endif
