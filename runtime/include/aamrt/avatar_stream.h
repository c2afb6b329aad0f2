// The avatar stream codec (docs/avatar-stream.md is the specification): a face's appearance
// parameters c and its pose, a few bytes a frame, in packets that a receiver validates fully.
//
//   sender                                            receiver
//   StreamSettings s; s.model_id = modelFingerprint(sd, m); ...
//   StreamEncoder enc; enc.open(s, sd, &why);         StreamDecoder dec; dec.open(model, &why);
//   per frame: enc.addFrame(c, m, pose, &p, &n);      per packet: dec.decodePacket(p, n, &res);
//              if (n) send(p, n);                     per frame:  dec.frame(i, &c, &pose);
//
// Values are quantised with per-mode steps (step_i = q * sd_i), coded as differences from the
// previous frame with an adaptive binary range coder; every key_interval frames (and on
// requestKeyFrame()) a key frame codes absolute values and repeats the stream's header, so a
// receiver that lost a packet (or joined late) heals at the next one. Every packet carries a
// CRC-16 that also covers the model's fingerprint (and, in a version 4 delta packet, the
// sequence number it no longer spells out), so packets of another model's stream are never
// decoded into this one's state.
//
// Runtime rules: C++ standard library only, no exceptions, no heap allocation (the state is
// fixed-size arrays inside the objects), every function that can fail returns a Status and
// writes a sentence into a Diagnostic.
#pragma once

#include "aamrt/model.h"
#include "aamrt/renderer.h"
#include "aamrt/status.h"

#include <cstddef>
#include <cstdint>

namespace aamrt {

namespace stream {
// Packet versions: 5 starts every adaptive bit of the range coder at its probability measured
// on real calls instead of one half, and shortens a key packet's settings (the usual values left
// out); 4 makes delta packets bare, without kind byte or sequence number (the CRC
// covers the number the receiver expects), and adds the settings' flags (StreamSettings::expression_apart);
// 3 adds the head's angles (HeadAngles, optional frame by frame); 2 adds the light (Light: a gain
// and an offset per colour channel) and a held flag to every frame; 1 (c and pose only), 2 and 3
// are still decoded, 1 as the model's own light, 1 and 2 without angles.
inline constexpr int kVersion = 5;
inline constexpr int kOldestVersion = 1;
inline constexpr int kMaxModes = 128;
inline constexpr int kMaxSlots = kMaxModes + 4 + 6 + 3;  // c, pose, light, head angles: the levels of one frame
inline constexpr int kContextCount = 5000;                // the range coder's adaptive bits
inline constexpr int kStartEntries = 393;  // version 5's measured starting probabilities (StreamDecoder::countBits)
// The head angles' quantisation (degrees a level) and dead band (levels): docs/avatar-stream.md.
inline constexpr float kHeadAngleStep = 0.5f;
inline constexpr int kMaxFramesPerPacket = 8;
// Upper bound of one packet's bytes (a key frame of 8 frames of 128 modes at the finest steps);
// far below a 1,500-byte Ethernet MTU in practice (tens of bytes).
inline constexpr std::size_t kMaxPacketBytes = 8192;
inline constexpr std::size_t kFileHeaderBytes = 40;
// Stream files: version 2 ends with an end record (below), version 3 holds version 2 packets,
// version 4 version 3 packets, version 5 version 4 packets (and the settings' flags in header
// byte 35), version 6 version 5 packets; version 1 files, written before the end record existed, are still read
// (docs/avatar-stream.md says how). Files of versions 1 and 2 hold version 1 packets.
inline constexpr int kFileVersion = 6;
inline constexpr int kOldestFileVersion = 1;
// The end record: a u16 length of 0 (no packet is that short), the file's packet count and
// frame count (u32 each) and a CRC-32 of those 10 bytes. A file that lacks it was cut short.
inline constexpr std::size_t kEndRecordBytes = 14;
// "\x89AAMS\r\n\x1a", as .aamq files begin (format.h) but with S.
inline constexpr std::uint8_t kFileMagic[8] = {0x89, 'A', 'A', 'M', 'S', '\r', '\n', 0x1a};
}  // namespace stream

// The model a stream belongs to: CRC-32 over the mode count (u32, little-endian) and the mode
// standard deviations as float32 (little-endian). The same for a trained .aam model (its
// appearance sd converted to float, as `aam export` stores them) and for every .aamq exported
// from it, whatever the bit depths; different for any other training.
std::uint32_t modelFingerprint(const float* mode_sd, int mode_count);
std::uint32_t modelFingerprint(const Model& model);

// The head's rotation seen from the camera, in degrees (docs/pose3d.md's convention, as
// `aam fit --json` and aam-track give it): yaw positive = the head turned to the image's right,
// pitch positive = the chin down, roll positive = counter-clockwise on screen; all 0 = the face
// straight at the camera (its model's frontal 3D frame). Packet version 3 carries it.
struct HeadAngles {
    float yaw = 0, pitch = 0, roll = 0;
};

// One decoded frame (StreamDecoder::frame).
struct StreamFrame {
    const float* c = nullptr;    // modeCount() values, valid until the next decodePacket
    Pose pose{};                 // in the sender's frame pixels
    Light light{};               // the identity from a version 1 stream
    bool held = false;           // the sender did not see the face: the values are the frame before's
    bool has_head_angles = false;  // the sender sent the head's angles (packet version 3, a 3D model)
    HeadAngles head{};           // degrees; all 0 when has_head_angles is false
};

struct StreamSettings {
    std::uint32_t model_id = 0;     // modelFingerprint() of the sender's model
    int mode_count = 0;             // 1..stream::kMaxModes values of c a frame
    float frame_rate = 25.0f;       // frames a second (0.01..655), informational for receivers
    int frame_width = 0;            // the sender's frame, in pixels (1..65535): the pose is in
    int frame_height = 0;           //   these pixels, a receiver scales it to its display
    float q = 0.08f;                // quantiser (0.001..8, stored in 1/1000): the step of c_i is
                                    //   q * g * (sd_i / g)^step_exponent, g = geometric mean of the sds
    float step_exponent = 0.0f;     // 0..1 (1/100): 1 is q * sd_i; 0 (default) one step q * g for all
                                    //   modes, which the PSNR prefers (docs/avatar-stream.md)
    float translation_step = 0.05f; // pose tx, ty step in sender pixels (0.001..65, 1/1000 px)
    float rotation_step = 0.0005f;  // pose rotation step in radians (1e-5..0.65, 1e-5 rad)
    float log_scale_step = 0.0005f; // step of ln(pose scale) (1e-5..0.65, 1e-5)
    int key_interval = 50;          // a key frame every this many frames (1..65535): a lost
                                    //   packet heals within 2 s at 25 fps; each key frame costs
                                    //   about 35 bytes (its header and absolute values)
    int frames_per_packet = 1;      // frames bundled into one packet (1..8): fewer bytes of
                                    //   overhead a frame, (n - 1) frame times more latency
    int packet_version = stream::kVersion;  // 4 for a player older than version 5 (about 5 bits
                                            //   a frame more), 3 for one older than version 4 (each
                                            //   delta packet two bytes longer), 2 for one older than the
                                            //   head angles (none is sent), 1 for one older than
                                            //   the light (no light; a held frame repeats the one before)
    bool expression_apart = false;  // packet version 4: c is the expression apart from the head's
                                    //   turn (aam-track --frontal-c), which a receiver puts back
                                    //   from the sent angles (aamrt::cAtHead) before drawing
};

class StreamEncoder {
public:
    // Checks the settings (Status::BadOption with a message naming the field) and rounds the
    // steps to their stored resolution (settings() returns what is used). mode_sd: mode_count
    // positive finite values, copied.
    Status open(const StreamSettings& settings, const float* mode_sd, Diagnostic* why = nullptr);
    bool isOpen() const { return open_; }
    const StreamSettings& settings() const { return settings_; }
    // The quantisation step of c_i (docs/avatar-stream.md, "Quantisation").
    float step(int mode) const { return open_ && mode >= 0 && mode < settings_.mode_count ? step_[mode] : 0.0f; }

    // Adds one frame: c has `count` values (<= mode_count; missing ones are 0; NaN and
    // infinities are taken as 0, values beyond +-8 sd clamped), pose in the sender's frame
    // pixels (non-finite or absurd: Status::BadPose, nothing added; a negative scale is a turn
    // by pi). When the frame completes a packet, *packet and *size give its bytes (valid until
    // the next call); otherwise *size is 0.
    Status addFrame(const float* c, int count, const Pose& pose, const std::uint8_t** packet, std::size_t* size);
    // The same with the light the face was seen in (docs: "Light"): gains beyond [1/16, 16] and
    // offsets beyond +-512 are clamped, values that are not numbers taken as the identity.
    Status addFrame(const float* c, int count, const Pose& pose, const Light& light, const std::uint8_t** packet,
                    std::size_t* size);
    // The same with the head's angles (packet version 3; null, or a version below 3: none sent).
    // Angles that are not numbers send none; each is wrapped to +-180 degrees. A level moves only
    // when the angle leaves it by a whole step (a dead band), so a steady head costs almost nothing.
    Status addFrame(const float* c, int count, const Pose& pose, const Light& light, const HeadAngles* head,
                    const std::uint8_t** packet, std::size_t* size);
    // A frame whose face was not seen (a lost or doubtful fit): it keeps its slot in the
    // stream, flagged held, and the receiver shows the frame before it again. Costs a bit or so.
    Status addHeldFrame(const std::uint8_t** packet, std::size_t* size);
    // Ends a partly filled packet (the end of a stream with frames_per_packet > 1); *size 0
    // when there was none.
    Status flush(const std::uint8_t** packet, std::size_t* size);
    // The next frame is a key frame (a receiver asked, or the sender knows of a loss).
    void requestKeyFrame() { key_requested_ = true; }

    // The stream file's header (stream::kFileHeaderBytes bytes) for these settings.
    void fileHeader(std::uint8_t out[stream::kFileHeaderBytes]) const;
    // The stream file's end record for the packets and frames made so far (after flush()).
    void fileEndRecord(std::uint8_t out[stream::kEndRecordBytes]) const;

    // What the receiver will decode for the last frame added (the quantised values).
    const float* lastDecodedParams() const { return last_c_; }
    const Pose& lastDecodedPose() const { return last_pose_; }
    const Light& lastDecodedLight() const { return last_light_; }
    // The head angles the receiver decodes for the last frame added; null when it has none.
    const HeadAngles* lastDecodedHeadAngles() const { return last_has_head_ ? &last_head_ : nullptr; }
    std::uint64_t framesAdded() const { return frames_; }  // held ones included
    std::uint64_t framesHeld() const { return held_; }
    std::uint64_t packetsMade() const { return packets_; }
    std::uint64_t payloadBytes() const { return bytes_; }  // all packets' bytes so far

private:
    Status beginCall(const std::uint8_t** packet, std::size_t* size) const;
    const std::int32_t* levelsBefore() const;  // the levels of the frame added last
    void startFrame();
    Status endFrame(const std::uint8_t** packet, std::size_t* size);
    Status finishPacket(const std::uint8_t** packet, std::size_t* size);

    bool open_ = false;
    bool key_requested_ = false;
    StreamSettings settings_{};
    float step_[stream::kMaxModes] = {};
    std::int32_t limit_[stream::kMaxSlots] = {};
    std::int32_t previous_[stream::kMaxSlots] = {};
    std::int32_t pending_[stream::kMaxFramesPerPacket][stream::kMaxSlots] = {};
    bool pending_held_[stream::kMaxFramesPerPacket] = {};
    bool pending_has_head_[stream::kMaxFramesPerPacket] = {};
    bool previous_has_head_ = false;  // the last frame coded
    bool pending_key_ = false;
    int pending_frames_ = 0;
    std::uint32_t frame_in_key_ = 0;  // frames since the last key frame
    std::uint8_t sequence_ = 0;
    float last_c_[stream::kMaxModes] = {};
    Pose last_pose_{};
    Light last_light_{};
    HeadAngles last_head_{};
    bool last_has_head_ = false;
    std::uint64_t frames_ = 0, packets_ = 0, bytes_ = 0, held_ = 0;
    std::uint16_t contexts_[stream::kContextCount] = {};
    alignas(8) std::uint8_t packet_[stream::kMaxPacketBytes] = {};
};

// Why a packet was refused (StreamDecoder::refusals() counts each).
enum class StreamRefusal : int {
    TooShort,        // shorter than the smallest packet
    TooLong,         // longer than the largest packet (stream::kMaxPacketBytes)
    NotAStream,      // first byte is no packet kind of this format (an OSC packet, say)
    BadCrc,          // corrupted, or a delta packet of another model's stream
    ForeignModel,    // a key frame of a stream for another model
    BadHeader,       // version, mode count or a step in a key frame's header out of range
    HeaderChanged,   // a key frame whose settings differ from the stream file's header
    BadPayload,      // a coded value out of its range (only a broken or hostile sender)
    Stale,           // a packet older than the last one taken (duplicate or reordered)
    NoKeyFrame,      // a delta packet while waiting for a key frame (after a loss, or at start)
    Count,
};
const char* refusalText(StreamRefusal refusal);

struct StreamPacketResult {
    int frames = 0;          // frames decoded from this packet (0: refused or held)
    int lost_frames = 0;     // frames missing before this packet, counted when it is taken (from the sequence numbers)
    bool restart = false;    // a key frame taken as the sender's new start: no loss counted before it
    bool key = false;        // the packet began with a key frame
    std::uint8_t sequence = 0;  // its sequence number (a taken packet's; in a version 4 delta packet, the one expected)
    bool refused = false;
    StreamRefusal reason = StreamRefusal::Count;
};

struct StoredStreamSettings;  // the settings as a packet stores them (avatar_stream.cpp)

class StreamDecoder {
public:
    // The receiver's model: streams for any other fingerprint or mode count are refused.
    Status open(const Model& model, Diagnostic* why = nullptr);
    Status open(std::uint32_t model_id, const float* mode_sd, int mode_count, Diagnostic* why = nullptr);
    bool isOpen() const { return open_; }

    // Validates and decodes one packet. A refused packet changes nothing but the counters (one
    // whose values fail after its CRC passed also drops the decoder back to waiting for a key
    // frame); `why`, when given, gets a sentence naming the problem. Returns Status::Ok when
    // frames were decoded, BadContent when refused.
    Status decodePacket(const std::uint8_t* data, std::size_t size, StreamPacketResult* result,
                        Diagnostic* why = nullptr);
    // Frame i (0 <= i < result.frames) of the last packet decoded: modeCount() values of c
    // (valid until the next decodePacket), the pose in the sender's frame pixels, the light
    // (the identity from a version 1 stream) and whether the frame is held (the sender did not
    // see the face: its values are the frame before's). Any pointer may be null.
    bool frame(int i, const float** c, Pose* pose, Light* light = nullptr, bool* held = nullptr) const;
    // All of frame i at once, the head's angles included (a version 3 stream that sends them).
    bool frame(int i, StreamFrame* out) const;
    // The packet version of the stream's last key frame (kOldestVersion..kVersion).
    int packetVersion() const { return version_; }

    // Checks a stream file's header against this decoder's model; Ok or BadHeader /
    // BadMagic / UnsupportedVersion with a message. The file's packets follow it, each as a
    // u16 little-endian length and the packet's bytes.
    Status readFileHeader(const std::uint8_t* data, std::size_t size, Diagnostic* why = nullptr);
    // The file format version readFileHeader accepted (stream::kOldestFileVersion..kFileVersion).
    int fileVersion() const { return file_version_; }
    // Checks a stream file's end record (stream::kEndRecordBytes, its u16 0 included) and gives
    // the packet and frame counts it records; BadHeader with a message when it is corrupted.
    Status readFileEndRecord(const std::uint8_t* data, std::size_t size, std::uint32_t* packets,
                             std::uint32_t* frames, Diagnostic* why = nullptr) const;

    // Forget the stream (e.g. no packet for a long time): the next packet must be a key frame.
    // Also forgets the sequence number: the key frame that takes the stream up again may be a
    // restarted sender's, and the frames in the silence are not counted as lost.
    void resync() { synced_ = seen_sequence_ = false; }
    // The sequence number the next delta packet must have (a version 4 delta packet has it only
    // in its CRC): the one after the last packet taken.
    std::uint8_t expectedSequence() const { return next_sequence_; }
    bool synced() const { return synced_; }
    // The stream's settings, from its first key frame or file header (has_settings false before).
    bool hasSettings() const { return has_settings_; }
    const StreamSettings& settings() const { return settings_; }

    int modeCount() const { return mode_count_; }
    // The quantisation step of c_i in the stream's settings (0 before it has any).
    float step(int mode) const { return has_settings_ && mode >= 0 && mode < mode_count_ ? step_[mode] : 0.0f; }
    std::uint32_t modelId() const { return model_id_; }
    std::uint64_t framesDecoded() const { return frames_; }  // held ones included
    std::uint64_t framesHeld() const { return held_total_; }
    // Frames the receiver did not get, counted from the sequence numbers of packets taken only.
    std::uint64_t framesLost() const { return lost_; }
    // Key frames taken as a sender's new start (sequence 0 after a gap, or the first after resync()).
    std::uint64_t restarts() const { return restarts_; }
    std::uint64_t packetsTaken() const { return packets_; }
    std::uint64_t refused() const { return refused_total_; }
    std::uint64_t refusals(StreamRefusal reason) const;

    // Counts the adaptive bits decoded from now on by the starting probability they share in
    // version 5: counts[2 * entry + bit], stream::kStartEntries entries (null stops). For the
    // tool that measures those probabilities (aam-stream-contexts); the bits are the same in
    // every version from 4 on, only where they start differs.
    void countBits(std::uint32_t* counts) { bit_counts_ = counts; }

private:
    Status refuse(StreamRefusal reason, StreamPacketResult* result, Diagnostic* why, const char* format, ...);
    Status adoptSettings(const StoredStreamSettings& stored, StreamPacketResult* result, Diagnostic* why);
    Status checkSpelledPacket(const std::uint8_t* data, std::size_t size, bool key, StreamPacketResult* result,
                              Diagnostic* why);
    Status refuseUnexpected(const std::uint8_t* data, std::size_t size, StreamPacketResult* result, Diagnostic* why);

    bool open_ = false;
    bool synced_ = false;
    bool has_settings_ = false;
    bool settings_locked_ = false;  // by a file header: every key frame must repeat it
    bool seen_sequence_ = false;
    int file_version_ = 0;
    int version_ = stream::kVersion;
    std::uint32_t model_id_ = 0;
    int mode_count_ = 0;
    float sd_[stream::kMaxModes] = {};
    float step_[stream::kMaxModes] = {};
    std::int32_t limit_[stream::kMaxSlots] = {};
    StreamSettings settings_{};
    std::uint8_t next_sequence_ = 0;
    std::int32_t previous_[stream::kMaxSlots] = {};
    std::int32_t decoded_[stream::kMaxFramesPerPacket][stream::kMaxSlots] = {};
    float c_[stream::kMaxFramesPerPacket][stream::kMaxModes] = {};
    Pose pose_[stream::kMaxFramesPerPacket] = {};
    Light light_[stream::kMaxFramesPerPacket] = {};
    bool held_[stream::kMaxFramesPerPacket] = {};
    bool has_head_[stream::kMaxFramesPerPacket] = {};
    HeadAngles head_[stream::kMaxFramesPerPacket] = {};
    bool previous_has_head_ = false;
    int frames_in_packet_ = 0;
    std::uint64_t frames_ = 0, lost_ = 0, packets_ = 0, refused_total_ = 0, held_total_ = 0, restarts_ = 0;
    std::uint64_t refusals_[int(StreamRefusal::Count)] = {};
    std::uint16_t contexts_[stream::kContextCount] = {};
    std::uint32_t* bit_counts_ = nullptr;
};

}  // namespace aamrt
