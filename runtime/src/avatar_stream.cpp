// The avatar stream codec (docs/avatar-stream.md): quantisation, an adaptive binary range coder
// (the LZMA coder's arithmetic with a shorter flush) over Exp-Golomb bins, packets with a CRC-16,
// and a decoder that checks everything before it trusts a byte.
#include "aamrt/avatar_stream.h"

#include "aamrt/crc32.h"
#include "diagnostic.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>

namespace aamrt {

namespace {

using namespace stream;

// Packet kinds: 0xA0 | key << 3 | (frames - 1), the first byte of key packets and of every
// packet before version 4; a version 4 delta packet has none (it is bare: its coded values and
// its CRC). Before version 4 any other first byte is not a packet of this format.
constexpr std::uint8_t kKindMask = 0xF0, kKindTag = 0xA0, kKeyBit = 0x08;
constexpr std::size_t kSettingsBytes = 23;             // the settings block (docs: "Settings")
constexpr std::size_t kCrcBytes = 2;
constexpr std::size_t kMinPacketBytes = kCrcBytes;  // a version 4 delta packet: (its values,) its CRC
// The settings' flags (packet version 4: a byte after the settings block in a key packet, byte
// 35 of a version 5 file's header). Bits this program does not know are refused: each changes
// what the values mean.
constexpr std::uint32_t kFlagExpressionApart = 1;  // c is the expression apart from the head's turn
constexpr std::uint32_t kKnownFlags = kFlagExpressionApart;
constexpr int kFirstFlagsVersion = 4;
// Packet version 4's delta packets are bare: no kind byte, the sequence number in the CRC only.
constexpr int kFirstBareDeltaVersion = 4;

// Version 5's key packets carry the settings in short form: the fields that vary from call to
// call always, the others only when they differ from their usual values (docs: "Settings").
constexpr int kFirstShortSettingsVersion = 5;
constexpr std::size_t kShortSettingsFixedBytes = 12;  // model id, modes, width, height, q, which others follow
// Version 5's adaptive bits start at their measured probabilities (kMeasuredStart), not at one half.
constexpr int kFirstMeasuredStartVersion = 5;

// A key packet's bytes after kind and sequence, at least: version, settings and, from version
// 4, flags (in version 5 the short settings, which may be longer).
std::size_t keyHeaderMinBytes(int version)
{
    if (version >= kFirstShortSettingsVersion)
        return 1 + kShortSettingsFixedBytes;
    return 1 + kSettingsBytes + (version >= kFirstFlagsVersion ? 1 : 0);
}

// Pose slots follow the m values of c: ln(scale), rotation, tx, ty; from packet version 2 the
// light slots follow them: ln(gain) of R, G, B, then the offsets of R, G, B; from version 3 the
// head's yaw, pitch and roll (coded only in frames that carry them).
constexpr int kPoseSlots = 4;
constexpr int kLightSlots = 6;
constexpr int kHeadSlots = 3;
// Steps measured on the bundled videos (docs, "Light"): finer ones cost bits for no PSNR.
constexpr double kLogGainStep = 1.0 / 128;  // 0.8% of gain a level
constexpr double kOffsetStep = 1.0;         // grey levels
constexpr double kLightDeadBand = 1.0;      // levels (the encoder's choice: docs, "Light")
constexpr double kHeadAngleDeadBand = 1.0;  // levels (the encoder's choice: docs, "Head angles")
constexpr double kMaxHeadAngleDegrees = 180.0;     // degrees
constexpr float kMaxSd = 8.0f;            // c beyond +-8 sd is clamped
constexpr double kMinScale = 1e-4, kMaxScale = 1e4;  // the renderer refuses |scale| > 1e4
constexpr double kMaxTranslation = 65536.0;          // pixels; frames are at most 65535 wide
constexpr double kPi = 3.14159265358979323846;

// Context layout: each coded value has 32 adaptive bits (zero flag, sign, 30 Exp-Golomb prefix
// bits). Deltas have one set per slot (modes move differently); key frames' absolute values one
// set for all c and one per pose slot.
constexpr int kBinsPerValue = 32;
constexpr int kMaxPrefix = 30;  // magnitudes below 2^30: every limit is at most 2^28, a difference 2^29
constexpr std::int32_t kMaxLevel = 1 << 28;
constexpr int kDeltaContexts = (kMaxModes + kPoseSlots + kLightSlots + kHeadSlots) * kBinsPerValue;
constexpr int kAbsoluteContexts = (1 + kPoseSlots + kLightSlots + kHeadSlots) * kBinsPerValue;
constexpr int kHeldContext = kDeltaContexts + kAbsoluteContexts;  // one bit a frame (version 2)
constexpr int kHasHeadContext = kHeldContext + 1;                 // one bit a frame (version 3)
// A bare delta packet begins with a 0 coded at this fixed probability (of 2048): its first
// byte is then below 0xA0, so it never looks like a packet kind: the first byte alone tells a
// bare packet from a key packet (only one reading's CRC is checked, so every single-bit error
// is still caught). It costs 0.68 bits. (A bare packet of no values is its CRC alone.)
constexpr std::uint16_t kBareMarkProbability = 1280;
// Version 4's bare delta packets with frames_per_packet > 1: after each frame but the last a
// bundle may hold, whether another follows (the last packet of a stream may be short).
constexpr int kMoreFramesContext = kHasHeadContext + 1;
constexpr int kContexts = kMoreFramesContext + 1;
static_assert(kContexts <= kContextCount, "kContextCount in the header is too small");
static_assert(kMaxSlots == kMaxModes + kPoseSlots + kLightSlots + kHeadSlots, "kMaxSlots in the header disagrees");

// Level slots a frame of a packet of this version may carry (version 3: the head's angles last,
// coded only when the frame has them).
int slotsOf(int version, int modes)
{
    return modes + kPoseSlots + (version >= 2 ? kLightSlots : 0) + (version >= 3 ? kHeadSlots : 0);
}
// The first head angle slot.
int headSlot(int modes) { return modes + kPoseSlots + kLightSlots; }
// The packets a stream file of this version holds, and the newest file that holds them.
int packetVersionOfFile(int file_version) { return file_version >= 3 ? file_version - 1 : 1; }
int fileVersionOfPackets(int packet_version) { return packet_version + 1; }

constexpr int kProbabilityBits = 11;
constexpr std::uint16_t kProbabilityHalf = 1u << (kProbabilityBits - 1);
constexpr int kAdaptShift = 4;  // fast adaptation: a key interval is only tens of frames
constexpr std::uint32_t kTopValue = 1u << 24;

void putU16(std::uint8_t* p, std::uint32_t v)
{
    p[0] = std::uint8_t(v);
    p[1] = std::uint8_t(v >> 8);
}

void putU32(std::uint8_t* p, std::uint32_t v)
{
    for (int i = 0; i < 4; ++i)
        p[i] = std::uint8_t(v >> (8 * i));
}

std::uint32_t getU16(const std::uint8_t* p) { return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8; }

std::uint32_t getU32(const std::uint8_t* p)
{
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

// CRC-16/CCITT-FALSE (polynomial 0x1021, initial 0xFFFF), bitwise: packets are tens of bytes.
std::uint16_t crc16(const std::uint8_t* data, std::size_t size, std::uint16_t crc)
{
    for (std::size_t i = 0; i < size; ++i) {
        crc = std::uint16_t(crc ^ (std::uint16_t(data[i]) << 8));
        for (int bit = 0; bit < 8; ++bit)
            crc = std::uint16_t(crc & 0x8000 ? (crc << 1) ^ 0x1021 : crc << 1);
    }
    return crc;
}

// Whether a packet that failed as a bare delta packet looks like OSC (an address pattern, '/'
// and a 4-byte-aligned length, or a "#bundle"): only to name the refusal.
bool looksLikeOsc(const std::uint8_t* data, std::size_t size)
{
    return size % 4 == 0 && (data[0] == '/' || (size >= 8 && std::memcmp(data, "#bundle", 8) == 0));
}

// A packet's CRC covers the receiver's model fingerprint too: a delta packet of another model's
// stream never passes, though it names no model. A version 4 delta packet's CRC covers its
// sequence number too, which it does not carry (implicit_sequence, else -1): the receiver
// checks it against the number it expects, so a packet out of sequence never passes either.
std::uint16_t packetCrc(std::uint32_t model_id, const std::uint8_t* data, std::size_t size, int implicit_sequence = -1)
{
    std::uint8_t id[5];
    putU32(id, model_id);
    id[4] = std::uint8_t(implicit_sequence);
    return crc16(data, size, crc16(id, implicit_sequence < 0 ? 4 : 5, 0xFFFF));
}

}  // namespace

// The settings as stored: steps in integer units (docs: "Settings").
struct StoredStreamSettings {
    std::uint32_t model_id, modes, centi_fps, width, height;
    std::uint32_t q_milli, translation_milli, rotation_e5, log_scale_e5, key_interval, frames_per_packet;
    std::uint32_t step_exponent_centi;
    std::uint32_t flags;  // packet version 4 (0 before)
};

namespace {

StoredStreamSettings toStored(const StreamSettings& s)
{
    auto units = [](float value, double unit) { return std::uint32_t(std::lround(double(value) / unit)); };
    return {s.model_id,
            std::uint32_t(s.mode_count),
            units(s.frame_rate, 0.01),
            std::uint32_t(s.frame_width),
            std::uint32_t(s.frame_height),
            units(s.q, 1e-3),
            units(s.translation_step, 1e-3),
            units(s.rotation_step, 1e-5),
            units(s.log_scale_step, 1e-5),
            std::uint32_t(s.key_interval),
            std::uint32_t(s.frames_per_packet),
            units(s.step_exponent, 0.01),
            s.expression_apart ? kFlagExpressionApart : 0};
}

StreamSettings fromStored(const StoredStreamSettings& t)
{
    StreamSettings s;
    s.model_id = t.model_id;
    s.mode_count = int(t.modes);
    s.frame_rate = float(t.centi_fps * 0.01);
    s.frame_width = int(t.width);
    s.frame_height = int(t.height);
    s.q = float(t.q_milli * 1e-3);
    s.translation_step = float(t.translation_milli * 1e-3);
    s.rotation_step = float(t.rotation_e5 * 1e-5);
    s.log_scale_step = float(t.log_scale_e5 * 1e-5);
    s.key_interval = int(t.key_interval);
    s.frames_per_packet = int(t.frames_per_packet);
    s.step_exponent = float(t.step_exponent_centi * 0.01);
    s.expression_apart = (t.flags & kFlagExpressionApart) != 0;
    return s;
}

// Null when the stored settings are valid, else the name of the first bad field and its range.
const char* checkStored(const StoredStreamSettings& t)
{
    if (t.modes < 1 || t.modes > std::uint32_t(kMaxModes))
        return "mode count (1..128)";
    if (t.centi_fps < 1 || t.centi_fps > 65535)
        return "frame rate (0.01..655.35)";
    if (t.width < 1 || t.width > 65535 || t.height < 1 || t.height > 65535)
        return "frame size (1..65535 pixels a side)";
    if (t.q_milli < 1 || t.q_milli > 8000)
        return "q (0.001..8)";
    if (t.translation_milli < 1 || t.translation_milli > 65535)
        return "translation step (0.001..65.535 pixels)";
    if (t.rotation_e5 < 1 || t.rotation_e5 > 65535)
        return "rotation step (0.00001..0.65535 radians)";
    if (t.log_scale_e5 < 1 || t.log_scale_e5 > 65535)
        return "log-scale step (0.00001..0.65535)";
    if (t.key_interval < 1 || t.key_interval > 65535)
        return "key interval (1..65535 frames)";
    if (t.frames_per_packet < 1 || t.frames_per_packet > std::uint32_t(kMaxFramesPerPacket))
        return "frames per packet (1..8)";
    if (t.step_exponent_centi > 100)
        return "step exponent (0..1)";
    if (t.flags & ~kKnownFlags)
        return "flags (this program knows bit 0, the expression apart from the pose)";
    return nullptr;
}

void writeSettings(std::uint8_t* p, const StoredStreamSettings& t)
{
    putU32(p, t.model_id);
    p[4] = std::uint8_t(t.modes);
    putU16(p + 5, t.centi_fps);
    putU16(p + 7, t.width);
    putU16(p + 9, t.height);
    putU16(p + 11, t.q_milli);
    putU16(p + 13, t.translation_milli);
    putU16(p + 15, t.rotation_e5);
    putU16(p + 17, t.log_scale_e5);
    putU16(p + 19, t.key_interval);
    p[21] = std::uint8_t(t.frames_per_packet);
    p[22] = std::uint8_t(t.step_exponent_centi);
}

// The settings block and the flags stored apart from it (0 before version 4).
StoredStreamSettings readSettings(const std::uint8_t* p, std::uint32_t flags)
{
    return {getU32(p),      p[4],           getU16(p + 5),  getU16(p + 7),  getU16(p + 9), getU16(p + 11),
            getU16(p + 13), getU16(p + 15), getU16(p + 17), getU16(p + 19), p[21],          p[22], flags};
}

bool sameStored(const StoredStreamSettings& a, const StoredStreamSettings& b)
{
    return std::memcmp(&a, &b, sizeof a) == 0;
}

// The short settings' optional fields, in order: bit i of the presence byte says field i
// follows; a field left out has its usual value (aam-track's defaults).
struct OptionalField {
    std::uint32_t StoredStreamSettings::*field;
    int bytes;
    std::uint32_t usual;
};
constexpr OptionalField kOptionalFields[8] = {
    {&StoredStreamSettings::centi_fps, 2, 2500},       {&StoredStreamSettings::translation_milli, 2, 200},
    {&StoredStreamSettings::rotation_e5, 2, 200},      {&StoredStreamSettings::log_scale_e5, 2, 200},
    {&StoredStreamSettings::key_interval, 2, 50},      {&StoredStreamSettings::frames_per_packet, 1, 1},
    {&StoredStreamSettings::step_exponent_centi, 1, 0}, {&StoredStreamSettings::flags, 1, 0},
};

// Version 5's settings: model id, modes, width, height, q, the presence byte, then the fields it
// names. Returns the bytes written (at most kShortSettingsFixedBytes + 13).
std::size_t writeShortSettings(std::uint8_t* p, const StoredStreamSettings& t)
{
    putU32(p, t.model_id);
    p[4] = std::uint8_t(t.modes);
    putU16(p + 5, t.width);
    putU16(p + 7, t.height);
    putU16(p + 9, t.q_milli);
    std::uint8_t present = 0;
    std::size_t at = kShortSettingsFixedBytes;
    for (int i = 0; i < 8; ++i) {
        const OptionalField& f = kOptionalFields[i];
        if (t.*f.field == f.usual)
            continue;
        present = std::uint8_t(present | 1u << i);
        if (f.bytes == 2)
            putU16(p + at, t.*f.field);
        else
            p[at] = std::uint8_t(t.*f.field);
        at += std::size_t(f.bytes);
    }
    p[11] = present;
    return at;
}

// Reads version 5's settings from the `size` bytes at p; false when they end first.
bool readShortSettings(const std::uint8_t* p, std::size_t size, StoredStreamSettings* t, std::size_t* used)
{
    if (size < kShortSettingsFixedBytes)
        return false;
    *t = StoredStreamSettings{getU32(p), p[4], 0, getU16(p + 5), getU16(p + 7), getU16(p + 9), 0, 0, 0, 0, 0, 0, 0};
    const std::uint8_t present = p[11];
    std::size_t at = kShortSettingsFixedBytes;
    for (int i = 0; i < 8; ++i) {
        const OptionalField& f = kOptionalFields[i];
        if (!(present >> i & 1)) {
            t->*f.field = f.usual;
            continue;
        }
        if (size < at + std::size_t(f.bytes))
            return false;
        t->*f.field = f.bytes == 2 ? getU16(p + at) : p[at];
        at += std::size_t(f.bytes);
    }
    *used = at;
    return true;
}

// A key packet's settings after its version byte, as `version` stores them: from version 5
// short, before it the block and, from version 4, the flags byte. Returns the bytes written.
std::size_t writeKeySettings(std::uint8_t* p, int version, const StoredStreamSettings& t)
{
    if (version >= kFirstShortSettingsVersion)
        return writeShortSettings(p, t);
    writeSettings(p, t);
    if (version < kFirstFlagsVersion)
        return kSettingsBytes;
    p[kSettingsBytes] = std::uint8_t(t.flags);
    return kSettingsBytes + 1;
}

// Reads them from the `size` bytes at p; false when they end first.
bool readKeySettings(const std::uint8_t* p, std::size_t size, int version, StoredStreamSettings* t, std::size_t* used)
{
    if (version >= kFirstShortSettingsVersion)
        return readShortSettings(p, size, t, used);
    *used = keyHeaderMinBytes(version) - 1;
    if (size < *used)
        return false;
    *t = readSettings(p, version >= kFirstFlagsVersion ? p[kSettingsBytes] : 0);
    return true;
}

std::int32_t levelLimit(double value) { return value < kMaxLevel ? std::int32_t(value) : kMaxLevel; }

// Steps and level limits of every slot, computed the same way by encoder and decoder so that
// both dequantise to the same floats. step_i = q g (sd_i / g)^a, g the geometric mean of the sds:
// a = 1 is q sd_i, a = 0 one step for every mode (docs: "Quantisation" says why that is better).
void deriveSteps(const StreamSettings& s, const float* sd, float* step, std::int32_t* limit)
{
    const int m = s.mode_count;
    double log_mean = 0;
    for (int i = 0; i < m; ++i)
        log_mean += std::log(double(sd[i])) / m;
    const double g = std::exp(log_mean), a = double(s.step_exponent);
    for (int i = 0; i < m; ++i) {
        step[i] = a == 1.0 ? s.q * sd[i] : float(double(s.q) * g * std::pow(double(sd[i]) / g, a));
        limit[i] = levelLimit(std::floor(double(kMaxSd) * sd[i] / step[i]));  // so that |c| <= 8 sd
    }
    limit[m] = levelLimit(std::floor(std::log(kMaxScale) / double(s.log_scale_step)));
    limit[m + 1] = levelLimit(std::ceil(kPi / double(s.rotation_step)));
    limit[m + 2] = limit[m + 3] = levelLimit(std::floor(kMaxTranslation / double(s.translation_step)));
    for (int ch = 0; ch < 3; ++ch) {
        limit[m + kPoseSlots + ch] = levelLimit(std::floor(std::log(double(kMaxLightGain)) / kLogGainStep));
        limit[m + kPoseSlots + 3 + ch] = levelLimit(std::floor(double(kMaxLightOffset) / kOffsetStep));
    }
    for (int a = 0; a < kHeadSlots; ++a)
        limit[headSlot(m) + a] = levelLimit(std::floor(kMaxHeadAngleDegrees / double(kHeadAngleStep)));
}

void dequantise(const StreamSettings& s, const float* step, const std::int32_t* level, float* c, Pose* pose)
{
    const int m = s.mode_count;
    for (int i = 0; i < m; ++i)
        c[i] = float(level[i]) * step[i];
    pose->scale = float(std::exp(double(level[m]) * double(s.log_scale_step)));
    pose->rotation = float(double(level[m + 1]) * double(s.rotation_step));
    pose->tx = float(double(level[m + 2]) * double(s.translation_step));
    pose->ty = float(double(level[m + 3]) * double(s.translation_step));
}

void dequantiseLight(int modes, const std::int32_t* level, Light* light)
{
    for (int ch = 0; ch < 3; ++ch) {
        light->gain[ch] = float(std::exp(double(level[modes + kPoseSlots + ch]) * kLogGainStep));
        light->offset[ch] = float(double(level[modes + kPoseSlots + 3 + ch]) * kOffsetStep);
    }
}

void dequantiseHead(int modes, const std::int32_t* level, HeadAngles* head)
{
    const std::int32_t* at = level + headSlot(modes);
    head->yaw = float(double(at[0]) * double(kHeadAngleStep));
    head->pitch = float(double(at[1]) * double(kHeadAngleStep));
    head->roll = float(double(at[2]) * double(kHeadAngleStep));
}

std::int32_t clampLevel(double value, std::int32_t limit)
{
    if (!(value == value))
        return 0;
    const double r = std::nearbyint(value);
    return std::int32_t(r > limit ? limit : r < -limit ? -limit : r);
}

// Version 5's adaptive bits start where real calls take them: the contexts start afresh at
// every key frame, and learning each from one half cost about 3.5 bits a frame (docs, "Version
// 5"). The probabilities of a 0 (in 2048ths) were measured by aam-stream-contexts
// (tools/stream) on both bundled videos' calls. Rows of kStartBins (zero, sign, Exp-Golomb
// prefix bits 0..7; later prefix bits start at one half): the deltas of c modes 0..11 (later
// modes start as mode 11), of the pose, light and head slots, then the key frames' absolute
// values (c, pose, light, head), then the held, has-head and more-frames bits.
constexpr int kStartModes = 12;
constexpr int kStartBins = 10;
constexpr int kDeltaStartRows = kStartModes + kPoseSlots + kLightSlots + kHeadSlots;
constexpr int kAbsoluteStartRows = 1 + kPoseSlots + kLightSlots + kHeadSlots;
static_assert(kStartEntries == (kDeltaStartRows + kAbsoluteStartRows) * kStartBins + 3,
              "kStartEntries in the header disagrees");
constexpr std::uint16_t kMeasuredStart[kStartEntries] = {
#include "avatar_stream_start.inc"
};
// Every entry given, and a probability the coder can use (0 or 2048 would stall it).
constexpr bool everyStartUsable()
{
    for (const std::uint16_t p : kMeasuredStart)
        if (p < 1 || p >= (1u << kProbabilityBits))
            return false;
    return true;
}
static_assert(everyStartUsable(), "avatar_stream_start.inc: an entry is missing or out of 1..2047");

// The entry of kMeasuredStart that context `context` starts at (kStartEntries of them), -1
// for one half.
int startEntry(int context, int modes)
{
    if (context >= kHeldContext)
        return (kDeltaStartRows + kAbsoluteStartRows) * kStartBins + (context - kHeldContext);
    const bool absolute = context >= kDeltaContexts;
    const int group = (absolute ? context - kDeltaContexts : context) / kBinsPerValue;
    const int bin = context % kBinsPerValue;
    // (Delta slots past this model's m + 13 are never coded.)
    if (bin >= kStartBins || (!absolute && group >= modes + kPoseSlots + kLightSlots + kHeadSlots))
        return -1;
    int row;
    if (absolute)
        row = kDeltaStartRows + group;
    else
        row = group < modes ? (group < kStartModes ? group : kStartModes - 1) : kStartModes + (group - modes);
    return row * kStartBins + bin;
}

// The contexts at a key frame: one half each before version 5, measured from it.
void startContexts(std::uint16_t* contexts, int version, int modes)
{
    for (int i = 0; i < kContexts; ++i) {
        const int entry = version >= kFirstMeasuredStartVersion ? startEntry(i, modes) : -1;
        contexts[i] = entry < 0 ? kProbabilityHalf : kMeasuredStart[entry];
    }
}

// The range coder: LZMA's arithmetic (11-bit probabilities, 32-bit range, carry through a cached
// byte), with a flush that writes only the bytes that decide the final interval; the decoder
// reads zeros past the end, so trailing zero bytes are dropped too.
class RangeEncoder {
public:
    RangeEncoder(std::uint8_t* out, std::size_t capacity) : out_(out), capacity_(capacity) {}

    void bit(std::uint16_t* probability, int value)
    {
        const std::uint32_t bound = (range_ >> kProbabilityBits) * *probability;
        if (value == 0) {
            range_ = bound;
            *probability = std::uint16_t(*probability + (((1u << kProbabilityBits) - *probability) >> kAdaptShift));
        } else {
            low_ += bound;
            range_ -= bound;
            *probability = std::uint16_t(*probability - (*probability >> kAdaptShift));
        }
        normalise();
    }

    void equiprobable(int value)
    {
        range_ >>= 1;
        if (value)
            low_ += range_;
        normalise();
    }

    // Ends the code; returns the bytes written, or 0 with overflowed() when out of room.
    std::size_t finish()
    {
        // The value in [low, low + range) with the most trailing zero bytes.
        const std::uint64_t end = low_ + range_;
        for (int shift = 32; shift >= 0; shift -= 8) {
            const std::uint64_t mask = (std::uint64_t(1) << shift) - 1;
            const std::uint64_t value = (low_ + mask) & ~mask;
            if (value < end) {
                low_ = value;
                break;
            }
        }
        for (int i = 0; i < 5; ++i)
            shiftLow();
        while (size_ > 0 && out_[size_ - 1] == 0)
            --size_;
        return size_;
    }
    bool overflowed() const { return overflow_; }

private:
    void normalise()
    {
        while (range_ < kTopValue) {
            range_ <<= 8;
            shiftLow();
        }
    }

    void shiftLow()
    {
        if (std::uint32_t(low_) < 0xFF000000u || (low_ >> 32) != 0) {
            const std::uint8_t carry = std::uint8_t(low_ >> 32);
            std::uint8_t byte = cache_;
            do {
                put(std::uint8_t(byte + carry));
                byte = 0xFF;
            } while (--pending_ != 0);
            cache_ = std::uint8_t(low_ >> 24);
        }
        ++pending_;
        low_ = (low_ & 0x00FFFFFFu) << 8;
    }

    void put(std::uint8_t byte)
    {
        if (first_) {  // the coder's first byte is always 0 (the code lies in [0, 1)): not stored
            first_ = false;
            return;
        }
        if (size_ >= capacity_) {
            overflow_ = true;
            return;
        }
        out_[size_++] = byte;
    }

    std::uint8_t* out_;
    std::size_t capacity_, size_ = 0;
    std::uint64_t low_ = 0;
    std::uint32_t range_ = 0xFFFFFFFFu;
    std::uint8_t cache_ = 0;
    std::uint64_t pending_ = 1;
    bool first_ = true, overflow_ = false;
};

class RangeDecoder {
public:
    RangeDecoder(const std::uint8_t* in, std::size_t size) : in_(in), size_(size)
    {
        for (int i = 0; i < 4; ++i)
            code_ = code_ << 8 | next();
    }

    // Counts each adaptive bit of `contexts` by its starting entry (StreamDecoder::countBits).
    void countInto(std::uint32_t* counts, const std::uint16_t* contexts, int modes)
    {
        counts_ = counts;
        contexts_ = contexts;
        modes_ = modes;
    }

    int bit(std::uint16_t* probability)
    {
        const std::uint32_t bound = (range_ >> kProbabilityBits) * *probability;
        int value;
        if (code_ < bound) {
            range_ = bound;
            *probability = std::uint16_t(*probability + (((1u << kProbabilityBits) - *probability) >> kAdaptShift));
            value = 0;
        } else {
            code_ -= bound;
            range_ -= bound;
            *probability = std::uint16_t(*probability - (*probability >> kAdaptShift));
            value = 1;
        }
        normalise();
        if (counts_ && probability >= contexts_ && probability < contexts_ + kContexts) {
            const int entry = startEntry(int(probability - contexts_), modes_);
            if (entry >= 0)
                ++counts_[2 * entry + value];
        }
        return value;
    }

    int equiprobable()
    {
        range_ >>= 1;
        int value = 0;
        if (code_ >= range_) {
            code_ -= range_;
            value = 1;
        }
        normalise();
        return value;
    }

private:
    std::uint8_t next() { return position_ < size_ ? in_[position_++] : (++position_, std::uint8_t(0)); }

    void normalise()
    {
        while (range_ < kTopValue) {
            range_ <<= 8;
            code_ = code_ << 8 | next();
        }
    }

    const std::uint8_t* in_;
    std::size_t size_, position_ = 0;
    std::uint32_t code_ = 0, range_ = 0xFFFFFFFFu;
    std::uint32_t* counts_ = nullptr;
    const std::uint16_t* contexts_ = nullptr;
    int modes_ = 0;
};

// A signed integer as bins: zero?, sign, then |v| - 1 in Exp-Golomb order 0 (adaptive prefix,
// equiprobable suffix). Small values (the usual deltas) cost a fraction of a bit to a few bits.
void encodeValue(RangeEncoder& coder, std::uint16_t* bins, std::int64_t value)
{
    coder.bit(&bins[0], value != 0);
    if (value == 0)
        return;
    coder.bit(&bins[1], value < 0);
    const std::uint64_t a = std::uint64_t(value < 0 ? -value : value);  // >= 1
    int prefix = 0;
    while ((a >> (prefix + 1)) != 0)
        ++prefix;  // a in [2^prefix, 2^(prefix+1))
    for (int i = 0; i < prefix; ++i)
        coder.bit(&bins[2 + i], 1);
    if (prefix < kMaxPrefix)
        coder.bit(&bins[2 + prefix], 0);
    for (int i = prefix - 1; i >= 0; --i)
        coder.equiprobable(int(a >> i) & 1);
}

// False when the prefix exceeds kMaxPrefix (not from our encoder: limits are far below).
bool decodeValue(RangeDecoder& coder, std::uint16_t* bins, std::int64_t* value)
{
    if (!coder.bit(&bins[0])) {
        *value = 0;
        return true;
    }
    const bool negative = coder.bit(&bins[1]) != 0;
    int prefix = 0;
    while (prefix < kMaxPrefix && coder.bit(&bins[2 + prefix]))
        ++prefix;
    if (prefix == kMaxPrefix)
        return false;
    std::uint64_t a = 1;
    for (int i = 0; i < prefix; ++i)
        a = a << 1 | std::uint64_t(coder.equiprobable());
    *value = negative ? -std::int64_t(a) : std::int64_t(a);
    return true;
}

std::uint16_t* absoluteBins(std::uint16_t* contexts, int slot, int modes)
{
    const int group = slot < modes ? 0 : 1 + (slot - modes);
    return contexts + kDeltaContexts + group * kBinsPerValue;
}

std::uint16_t* deltaBins(std::uint16_t* contexts, int slot) { return contexts + slot * kBinsPerValue; }

}  // namespace

std::uint32_t modelFingerprint(const float* mode_sd, int mode_count)
{
    std::uint8_t bytes[4];
    putU32(bytes, std::uint32_t(mode_count));
    std::uint32_t crc = crc32(bytes, 4);
    for (int i = 0; i < mode_count; ++i) {
        std::uint32_t bits;
        std::memcpy(&bits, &mode_sd[i], 4);
        putU32(bytes, bits);
        crc = crc32(bytes, 4, crc);
    }
    return crc;
}

std::uint32_t modelFingerprint(const Model& model)
{
    float sd[kMaxModes];
    const int m = model.modeCount() < kMaxModes ? model.modeCount() : kMaxModes;
    for (int i = 0; i < m; ++i)
        sd[i] = model.modeSd(i);
    return model.modeCount() > kMaxModes ? 0 : modelFingerprint(sd, m);
}

const char* refusalText(StreamRefusal refusal)
{
    switch (refusal) {
    case StreamRefusal::TooShort: return "too short";
    case StreamRefusal::TooLong: return "too long";
    case StreamRefusal::NotAStream: return "not an avatar stream packet";
    case StreamRefusal::BadCrc: return "CRC mismatch (corrupted, or another model's stream)";
    case StreamRefusal::ForeignModel: return "stream for another model";
    case StreamRefusal::BadHeader: return "bad key frame header";
    case StreamRefusal::HeaderChanged: return "settings differ from the stream file's header";
    case StreamRefusal::BadPayload: return "coded values out of range";
    case StreamRefusal::Stale: return "duplicate or out-of-order packet";
    case StreamRefusal::NoKeyFrame: return "delta packet while waiting for a key frame";
    case StreamRefusal::Count: break;
    }
    return "unknown";
}

// ---------------------------------------------------------------------------------------------
// Encoder

Status StreamEncoder::open(const StreamSettings& settings, const float* mode_sd, Diagnostic* why)
{
    open_ = false;
    if (!mode_sd)
        return report(why, Status::BadParams, "avatar stream: no mode standard deviations");
    const StoredStreamSettings stored = toStored(settings);
    if (settings.mode_count < 1 || settings.mode_count > kMaxModes)
        return report(why, Status::BadOption, "avatar stream: mode count %d out of range (1..128)", settings.mode_count);
    if (!(settings.frame_rate > 0 && settings.q > 0 && settings.translation_step > 0 && settings.rotation_step > 0 &&
          settings.log_scale_step > 0 && settings.frame_rate < 1e6f && settings.q < 1e6f &&
          settings.translation_step < 1e6f && settings.rotation_step < 1e6f && settings.log_scale_step < 1e6f) ||
        settings.frame_width < 1 || settings.frame_height < 1 || settings.key_interval < 1)
        return report(why, Status::BadOption, "avatar stream: frame rate, frame size, steps and key interval must be positive");
    if (const char* bad = checkStored(stored))
        return report(why, Status::BadOption, "avatar stream: %s out of range", bad);
    if (settings.packet_version < kOldestVersion || settings.packet_version > kVersion)
        return report(why, Status::BadOption, "avatar stream: packet version %d (this program writes %d..%d)",
                      settings.packet_version, kOldestVersion, kVersion);
    if (settings.expression_apart && settings.packet_version < kFirstFlagsVersion)
        return report(why, Status::BadOption,
                      "avatar stream: the expression apart from the pose needs packet version %d (version %d cannot "
                      "say so, and its player would draw the face straight on)",
                      kFirstFlagsVersion, settings.packet_version);
    for (int i = 0; i < settings.mode_count; ++i)
        if (!(mode_sd[i] > 1e-30f && mode_sd[i] < 1e30f))
            return report(why, Status::BadOption, "avatar stream: standard deviation of mode %d is %g", i,
                          double(mode_sd[i]));
    if (modelFingerprint(mode_sd, settings.mode_count) != settings.model_id)
        return report(why, Status::BadOption,
                      "avatar stream: model id %08x is not the fingerprint of these %d standard deviations (%08x)",
                      unsigned(settings.model_id), settings.mode_count,
                      unsigned(modelFingerprint(mode_sd, settings.mode_count)));
    settings_ = fromStored(stored);
    settings_.packet_version = settings.packet_version;
    deriveSteps(settings_, mode_sd, step_, limit_);
    std::memset(previous_, 0, sizeof previous_);
    previous_has_head_ = last_has_head_ = false;
    pending_frames_ = 0;
    frame_in_key_ = 0;
    sequence_ = 0;
    key_requested_ = true;  // the first frame is a key frame
    frames_ = packets_ = bytes_ = held_ = 0;
    open_ = true;
    return Status::Ok;
}

Status StreamEncoder::addFrame(const float* c, int count, const Pose& pose, const std::uint8_t** packet,
                               std::size_t* size)
{
    return addFrame(c, count, pose, Light{}, packet, size);
}

// What every call that may give a packet does first: no packet yet, and the encoder open.
Status StreamEncoder::beginCall(const std::uint8_t** packet, std::size_t* size) const
{
    if (packet)
        *packet = packet_;
    if (size)
        *size = 0;
    if (!open_)
        return Status::NotLoaded;
    return packet && size ? Status::Ok : Status::BadParams;
}

const std::int32_t* StreamEncoder::levelsBefore() const
{
    return pending_frames_ > 0 ? pending_[pending_frames_ - 1] : previous_;
}

Status StreamEncoder::addFrame(const float* c, int count, const Pose& pose, const Light& light,
                               const std::uint8_t** packet, std::size_t* size)
{
    return addFrame(c, count, pose, light, nullptr, packet, size);
}

Status StreamEncoder::addFrame(const float* c, int count, const Pose& pose, const Light& light, const HeadAngles* head,
                               const std::uint8_t** packet, std::size_t* size)
{
    if (Status s = beginCall(packet, size); s != Status::Ok)
        return s;
    const int m = settings_.mode_count;
    if (count < 0 || count > m || (count > 0 && !c))
        return Status::BadParams;
    if (!std::isfinite(pose.scale) || !std::isfinite(pose.rotation) || !std::isfinite(pose.tx) ||
        !std::isfinite(pose.ty) || std::fabs(pose.scale) > float(kMaxScale) || pose.scale == 0.0f ||
        std::fabs(pose.tx) > 1e6f || std::fabs(pose.ty) > 1e6f)
        return Status::BadPose;

    startFrame();
    pending_held_[pending_frames_] = false;
    std::int32_t* level = pending_[pending_frames_];
    for (int i = 0; i < m; ++i) {
        const float value = i < count && std::isfinite(c[i]) ? c[i] : 0.0f;
        level[i] = clampLevel(double(value) / double(step_[i]), limit_[i]);
    }
    // A negative scale is the same placement turned by pi.
    double rotation = double(pose.rotation) + (pose.scale < 0 ? kPi : 0.0);
    rotation = std::remainder(rotation, 2.0 * kPi);
    const double scale = std::fabs(double(pose.scale)) < kMinScale ? kMinScale : std::fabs(double(pose.scale));
    level[m] = clampLevel(std::log(scale) / double(settings_.log_scale_step), limit_[m]);
    level[m + 1] = clampLevel(rotation / double(settings_.rotation_step), limit_[m + 1]);
    level[m + 2] = clampLevel(double(pose.tx) / double(settings_.translation_step), limit_[m + 2]);
    level[m + 3] = clampLevel(double(pose.ty) / double(settings_.translation_step), limit_[m + 3]);
    // The light changes slowly and its measure jitters: a level stays where it was until the
    // value moves a whole step past it (a dead band the decoder need not know of), so that a
    // steady light costs no bits.
    const std::int32_t* before = levelsBefore();
    auto sticky = [&](double units, int slot) {
        const std::int32_t was = before[slot];
        return frames_ > 0 && std::fabs(units - double(was)) < kLightDeadBand ? was : clampLevel(units, limit_[slot]);
    };
    for (int ch = 0; ch < 3; ++ch) {
        // Out of range or not a number: the nearest the format holds, or the model's own light.
        const double gain = std::isfinite(light.gain[ch]) && light.gain[ch] > 0 ? double(light.gain[ch]) : 1.0;
        const double offset = std::isfinite(light.offset[ch]) ? double(light.offset[ch]) : 0.0;
        level[m + kPoseSlots + ch] = sticky(std::log(gain) / kLogGainStep, m + kPoseSlots + ch);
        level[m + kPoseSlots + 3 + ch] = sticky(offset / kOffsetStep, m + kPoseSlots + 3 + ch);
    }
    // The head's angles jitter with the fit by a fraction of a degree from frame to frame: the
    // same dead band keeps a steady head's levels, from the last frame that had angles.
    const bool has_head = settings_.packet_version >= 3 && head && std::isfinite(head->yaw) &&
                          std::isfinite(head->pitch) && std::isfinite(head->roll);
    const bool had_head = pending_frames_ > 0 ? pending_has_head_[pending_frames_ - 1] : previous_has_head_;
    pending_has_head_[pending_frames_] = has_head;
    for (int a = 0; a < kHeadSlots; ++a)  // without angles: not coded, kept for the next frame with them
        level[headSlot(m) + a] = before[headSlot(m) + a];
    if (has_head) {
        const float angles[kHeadSlots] = {head->yaw, head->pitch, head->roll};
        for (int a = 0; a < kHeadSlots; ++a) {
            const int slot = headSlot(m) + a;
            const double units = std::remainder(double(angles[a]), 2.0 * kMaxHeadAngleDegrees) / double(kHeadAngleStep);
            const bool within_band = had_head && std::fabs(units - double(before[slot])) < kHeadAngleDeadBand;
            level[slot] = within_band ? before[slot] : clampLevel(units, limit_[slot]);
        }
    }
    return endFrame(packet, size);
}

void StreamEncoder::startFrame()
{
    if (pending_frames_ == 0) {
        pending_key_ = key_requested_ || frame_in_key_ >= std::uint32_t(settings_.key_interval);
        if (pending_key_) {
            key_requested_ = false;
            frame_in_key_ = 0;
        }
    }
}

Status StreamEncoder::addHeldFrame(const std::uint8_t** packet, std::size_t* size)
{
    if (Status s = beginCall(packet, size); s != Status::Ok)
        return s;
    startFrame();
    pending_held_[pending_frames_] = true;
    // The values of the frame before (a key frame codes them again, absolutely), its angles too.
    pending_has_head_[pending_frames_] = pending_frames_ > 0 ? pending_has_head_[pending_frames_ - 1] : previous_has_head_;
    std::memcpy(pending_[pending_frames_], levelsBefore(), sizeof(std::int32_t) * std::size_t(kMaxSlots));
    ++held_;
    return endFrame(packet, size);
}

Status StreamEncoder::endFrame(const std::uint8_t** packet, std::size_t* size)
{
    std::int32_t* level = pending_[pending_frames_];
    // A key frame without angles holds 0 in their slots, as its decoder does: the decoder may
    // have missed what came before.
    if (pending_frames_ == 0 && pending_key_ && !pending_has_head_[0])
        for (int a = 0; a < kHeadSlots; ++a)
            level[headSlot(settings_.mode_count) + a] = 0;
    dequantise(settings_, step_, level, last_c_, &last_pose_);
    if (settings_.packet_version >= 2)
        dequantiseLight(settings_.mode_count, level, &last_light_);
    else
        last_light_ = Light{};  // version 1 carries no light
    last_has_head_ = pending_has_head_[pending_frames_];
    last_head_ = HeadAngles{};
    if (last_has_head_)
        dequantiseHead(settings_.mode_count, level, &last_head_);
    ++pending_frames_;
    ++frame_in_key_;
    ++frames_;
    if (pending_frames_ < settings_.frames_per_packet)
        return Status::Ok;
    return finishPacket(packet, size);
}

Status StreamEncoder::flush(const std::uint8_t** packet, std::size_t* size)
{
    if (Status s = beginCall(packet, size); s != Status::Ok)
        return s;
    return pending_frames_ > 0 ? finishPacket(packet, size) : Status::Ok;
}

Status StreamEncoder::finishPacket(const std::uint8_t** packet, std::size_t* size)
{
    const int version = settings_.packet_version, m = settings_.mode_count, slots = slotsOf(version, m);
    const int frames = pending_frames_;
    pending_frames_ = 0;
    std::size_t at = 0;
    // From version 4 a delta packet is bare: no kind, its sequence number only in its CRC (below).
    const bool bare = !pending_key_ && version >= kFirstBareDeltaVersion;
    if (!bare) {
        packet_[at++] = std::uint8_t(kKindTag | (pending_key_ ? kKeyBit : 0) | (frames - 1));
        packet_[at++] = sequence_;
    }
    if (pending_key_) {
        packet_[at++] = std::uint8_t(version);
        at += writeKeySettings(packet_ + at, version, toStored(settings_));
    }
    RangeEncoder coder(packet_ + at, sizeof packet_ - at - kCrcBytes);
    if (bare) {
        std::uint16_t mark = kBareMarkProbability;  // fixed: a copy the coder may adapt
        coder.bit(&mark, 0);
    }
    for (int f = 0; f < frames; ++f) {
        const std::int32_t* level = pending_[f];
        const bool absolute = f == 0 && pending_key_;
        if (absolute)
            startContexts(contexts_, version, m);
        // Version 1 has no held flag: a held frame is coded as no change.
        const bool held = version >= 2 && pending_held_[f];
        if (version >= 2)
            coder.bit(&contexts_[kHeldContext], held ? 1 : 0);
        // Version 3: whether the frame has the head's angles (a held frame: as the one before).
        const bool has_head = version >= 3 && pending_has_head_[f];
        if (version >= 3 && (absolute || !held))
            coder.bit(&contexts_[kHasHeadContext], has_head ? 1 : 0);
        // Slots coded: the angles only when the frame has them (endFrame zeroed them in a key
        // frame that has none).
        const int coded = has_head ? slots : slotsOf(version < 3 ? version : 2, m);
        if (absolute) {
            for (int v = 0; v < coded; ++v)
                encodeValue(coder, absoluteBins(contexts_, v, m), level[v]);
        } else if (!held) {
            for (int v = 0; v < coded; ++v)
                encodeValue(coder, deltaBins(contexts_, v), std::int64_t(level[v]) - previous_[v]);
        }
        std::memcpy(previous_, level, sizeof(std::int32_t) * std::size_t(slots));
        previous_has_head_ = has_head;
        if (bare && f + 1 < settings_.frames_per_packet)
            coder.bit(&contexts_[kMoreFramesContext], f + 1 < frames ? 1 : 0);
    }
    at += coder.finish();
    if (coder.overflowed())
        return Status::BadParams;  // cannot happen within kMaxPacketBytes (docs: sizes)
    putU16(packet_ + at, packetCrc(settings_.model_id, packet_, at, bare ? sequence_ : -1));
    at += kCrcBytes;
    ++sequence_;
    ++packets_;
    bytes_ += at;
    *packet = packet_;
    *size = at;
    return Status::Ok;
}

void StreamEncoder::fileHeader(std::uint8_t out[kFileHeaderBytes]) const
{
    std::memset(out, 0, kFileHeaderBytes);
    std::memcpy(out, kFileMagic, 8);
    putU32(out + 8, std::uint32_t(fileVersionOfPackets(settings_.packet_version)));  // the newest file of these packets
    const StoredStreamSettings stored = toStored(settings_);
    writeSettings(out + 12, stored);
    out[35] = std::uint8_t(stored.flags);  // the flags from version 5 (0 in older files: reserved)
    putU32(out + 36, crc32(out, 36));
}

void StreamEncoder::fileEndRecord(std::uint8_t out[kEndRecordBytes]) const
{
    std::memset(out, 0, kEndRecordBytes);  // bytes 0..1: the u16 length 0 that marks it
    putU32(out + 2, std::uint32_t(packets_));
    putU32(out + 6, std::uint32_t(frames_));
    putU32(out + 10, crc32(out, 10));
}

// ---------------------------------------------------------------------------------------------
// Decoder

Status StreamDecoder::open(const Model& model, Diagnostic* why)
{
    open_ = false;
    if (!model.isLoaded())
        return report(why, Status::NotLoaded, "avatar stream: the model is not loaded");
    if (model.modeCount() > kMaxModes)
        return report(why, Status::BadDimension, "avatar stream: the model has %d modes, streams carry at most 128",
                      model.modeCount());
    float sd[kMaxModes];
    for (int i = 0; i < model.modeCount(); ++i)
        sd[i] = model.modeSd(i);
    return open(modelFingerprint(model), sd, model.modeCount(), why);
}

Status StreamDecoder::open(std::uint32_t model_id, const float* mode_sd, int mode_count, Diagnostic* why)
{
    open_ = false;
    if (!mode_sd || mode_count < 1 || mode_count > kMaxModes)
        return report(why, Status::BadParams, "avatar stream: mode count %d out of range (1..128)", mode_count);
    for (int i = 0; i < mode_count; ++i) {
        if (!(mode_sd[i] > 1e-30f && mode_sd[i] < 1e30f))
            return report(why, Status::BadParams, "avatar stream: standard deviation of mode %d is %g", i,
                          double(mode_sd[i]));
        sd_[i] = mode_sd[i];
    }
    model_id_ = model_id;
    mode_count_ = mode_count;
    synced_ = has_settings_ = settings_locked_ = seen_sequence_ = false;
    file_version_ = 0;
    frames_in_packet_ = 0;
    previous_has_head_ = false;
    frames_ = lost_ = packets_ = refused_total_ = held_total_ = restarts_ = 0;
    version_ = kVersion;
    std::memset(refusals_, 0, sizeof refusals_);
    open_ = true;
    return Status::Ok;
}

std::uint64_t StreamDecoder::refusals(StreamRefusal reason) const
{
    const int i = int(reason);
    return i >= 0 && i < int(StreamRefusal::Count) ? refusals_[i] : 0;
}

Status StreamDecoder::refuse(StreamRefusal reason, StreamPacketResult* result, Diagnostic* why, const char* format, ...)
{
    ++refusals_[int(reason)];
    ++refused_total_;
    frames_in_packet_ = 0;
    if (result) {
        result->refused = true;
        result->reason = reason;
        result->frames = 0;
    }
    if (why) {
        std::va_list args;
        va_start(args, format);
        std::vsnprintf(why->message, sizeof why->message, format, args);
        va_end(args);
    }
    return Status::BadContent;
}

Status StreamDecoder::adoptSettings(const StoredStreamSettings& stored, StreamPacketResult* result, Diagnostic* why)
{
    if (stored.model_id != model_id_ || stored.modes != std::uint32_t(mode_count_))
        return refuse(StreamRefusal::ForeignModel, result, why,
                      "stream is for model %08x with %u modes, this model is %08x with %d modes",
                      unsigned(stored.model_id), unsigned(stored.modes), unsigned(model_id_), mode_count_);
    if (const char* bad = checkStored(stored))
        return refuse(StreamRefusal::BadHeader, result, why, "key frame header: %s out of range", bad);
    if (settings_locked_ && !sameStored(stored, toStored(settings_)))
        return refuse(StreamRefusal::HeaderChanged, result, why, "key frame settings differ from the file header's");
    settings_ = fromStored(stored);
    deriveSteps(settings_, sd_, step_, limit_);
    has_settings_ = true;
    return Status::Ok;
}

Status StreamDecoder::readFileHeader(const std::uint8_t* data, std::size_t size, Diagnostic* why)
{
    if (!open_)
        return report(why, Status::NotLoaded, "avatar stream: decoder not open");
    if (!data || size < kFileHeaderBytes)
        return report(why, Status::TooSmall, "too short for an avatar stream header (%zu of %zu bytes)", size,
                      kFileHeaderBytes);
    if (std::memcmp(data, kFileMagic, 8) != 0)
        return report(why, Status::BadMagic, "not an avatar stream file (bad magic)");
    const std::uint32_t version = getU32(data + 8);
    if (version < std::uint32_t(kOldestFileVersion) || version > std::uint32_t(kFileVersion))
        return report(why, Status::UnsupportedVersion, "avatar stream file format version %u, this program reads %d..%d",
                      unsigned(version), kOldestFileVersion, kFileVersion);
    // Byte 35: the settings' flags from version 5 (version 4 packets), reserved (0) before.
    const bool has_flags = packetVersionOfFile(int(version)) >= kFirstFlagsVersion;
    if (crc32(data, 36) != getU32(data + 36) || (!has_flags && data[35] != 0))
        return report(why, Status::BadHeader, "header CRC32 %08x, stored %08x (corrupted)", unsigned(crc32(data, 36)),
                      unsigned(getU32(data + 36)));
    settings_locked_ = false;
    StreamPacketResult result;
    Diagnostic inner;
    if (adoptSettings(readSettings(data + 12, has_flags ? data[35] : 0), &result, &inner) != Status::Ok) {
        // Not a packet's refusal: undo its count.
        --refusals_[int(result.reason)];
        --refused_total_;
        return report(why, Status::BadHeader, "%s", inner.message);
    }
    settings_locked_ = true;
    synced_ = false;
    file_version_ = int(version);
    settings_.packet_version = packetVersionOfFile(file_version_);
    return Status::Ok;
}

Status StreamDecoder::readFileEndRecord(const std::uint8_t* data, std::size_t size, std::uint32_t* packets,
                                        std::uint32_t* frames, Diagnostic* why) const
{
    if (!data || size != kEndRecordBytes || getU16(data) != 0)
        return report(why, Status::BadHeader, "not an end record (%zu bytes)", size);
    if (crc32(data, 10) != getU32(data + 10))
        return report(why, Status::BadHeader, "end record CRC32 %08x, stored %08x (corrupted)", unsigned(crc32(data, 10)),
                      unsigned(getU32(data + 10)));
    if (packets)
        *packets = getU32(data + 2);
    if (frames)
        *frames = getU32(data + 6);
    return Status::Ok;
}

// A packet that spells out its sequence number (a key packet; a delta packet before version 4):
// its length and CRC. A key packet whose CRC verifies under the model it names is another
// model's stream, and says so.
Status StreamDecoder::checkSpelledPacket(const std::uint8_t* data, std::size_t size, bool key,
                                         StreamPacketResult* result, Diagnostic* why)
{
    if (size < 2 + kCrcBytes || (key && size < 3 + kCrcBytes))
        return refuse(StreamRefusal::TooShort, result, why, "%s packet of %zu bytes has no room for its header",
                      key ? "key" : "delta", size);
    const std::size_t body = size - kCrcBytes;
    const std::uint16_t stored_crc = std::uint16_t(getU16(data + body));
    if (packetCrc(model_id_, data, body) == stored_crc)
        return Status::Ok;
    if (key && data[2] >= kOldestVersion && data[2] <= kVersion && size >= 2 + keyHeaderMinBytes(data[2]) + kCrcBytes) {
        const std::uint32_t other = getU32(data + 3);
        if (other != model_id_ && packetCrc(other, data, body) == stored_crc)
            return refuse(StreamRefusal::ForeignModel, result, why,
                          "stream is for model %08x with %u modes, this model is %08x with %d modes", unsigned(other),
                          unsigned(data[7]), unsigned(model_id_), mode_count_);
    }
    return refuse(StreamRefusal::BadCrc, result, why, "packet CRC-16 %04x, stored %04x (corrupted, or not this model's stream)",
                  unsigned(packetCrc(model_id_, data, body)), unsigned(stored_crc));
}

// A version 4 delta packet whose CRC fails at the sequence number expected. Which nearby number
// it passes at says what it is, for the count of refusals only (nothing is taken from it): one
// up to 16 ahead follows a loss, one up to 16 behind is a duplicate or came late; at none, it
// is corrupted, another model's, or further off. (Trying 32 numbers, a corrupted packet passes
// at one of them by chance once in 2,048 times: it is then refused under the wrong reason, never
// taken. A few, not all 255: junk sent at the port costs the receiver 32 CRCs a packet.)
Status StreamDecoder::refuseUnexpected(const std::uint8_t* data, std::size_t size, StreamPacketResult* result,
                                       Diagnostic* why)
{
    const std::size_t body = size - kCrcBytes;
    const std::uint16_t stored_crc = std::uint16_t(getU16(data + body));
    constexpr int kLabelTries = 16;
    for (int offset = 1; offset <= 2 * kLabelTries; ++offset) {
        const int ahead = offset <= kLabelTries ? offset : kLabelTries - offset;  // 1..16, then -1..-16
        const std::uint8_t sequence = std::uint8_t(next_sequence_ + ahead);
        if (packetCrc(model_id_, data, body, sequence) != stored_crc)
            continue;
        if (ahead > 0)
            return refuse(StreamRefusal::NoKeyFrame, result, why, "packet %u follows a loss: waiting for a key frame",
                          unsigned(sequence));
        return refuse(StreamRefusal::Stale, result, why, "packet %u is older than the expected %u", unsigned(sequence),
                      unsigned(next_sequence_));
    }
    if (looksLikeOsc(data, size))
        return refuse(StreamRefusal::NotAStream, result, why, "first byte 0x%02x: an OSC packet, not an avatar stream packet",
                      unsigned(data[0]));
    return refuse(StreamRefusal::BadCrc, result, why,
                  "packet CRC-16 %04x at the expected sequence number %u, stored %04x (corrupted, or not this model's "
                  "stream)",
                  unsigned(packetCrc(model_id_, data, body, next_sequence_)), unsigned(next_sequence_),
                  unsigned(stored_crc));
}

Status StreamDecoder::decodePacket(const std::uint8_t* data, std::size_t size, StreamPacketResult* result,
                                   Diagnostic* why)
{
    StreamPacketResult local;
    if (!result)
        result = &local;
    *result = StreamPacketResult{};
    frames_in_packet_ = 0;
    if (!open_)
        return report(why, Status::NotLoaded, "avatar stream: decoder not open");
    if (!data || size < kMinPacketBytes)
        return refuse(StreamRefusal::TooShort, result, why, "packet of %zu bytes is shorter than %zu", size,
                      kMinPacketBytes);
    if (size > kMaxPacketBytes)
        return refuse(StreamRefusal::TooLong, result, why, "packet of %zu bytes is longer than %zu", size,
                      kMaxPacketBytes);
    const std::size_t body = size - kCrcBytes;
    const std::uint16_t stored_crc = std::uint16_t(getU16(data + body));
    // In a version 4 stream a delta packet is bare (no kind byte): one that has values begins
    // below 0xA0 (kBareMarkProbability), so the first byte tells a packet with a kind.
    const bool bare_deltas = version_ >= kFirstBareDeltaVersion;
    const std::uint8_t kind = data[0];
    const bool tagged = (kind & kKindMask) == kKindTag;
    const bool bare = bare_deltas && (!tagged || size == kCrcBytes);
    if (!bare && !tagged)
        return refuse(StreamRefusal::NotAStream, result, why, "first byte 0x%02x is not an avatar stream packet kind",
                      unsigned(kind));
    const bool key = !bare && (kind & kKeyBit) != 0;
    // A delta packet of an older version (a sender that restarted so, whose key frame was lost).
    if (bare_deltas && !bare && !key)
        return refuse(StreamRefusal::NoKeyFrame, result, why,
                      "a version 1..3 delta packet in a version 4 stream: waiting for its key frame");
    int frames = bare ? settings_.frames_per_packet : (kind & 7) + 1;
    std::uint8_t sequence = 0;
    if (!bare) {
        if (Status s = checkSpelledPacket(data, size, key, result, why); s != Status::Ok)
            return s;
        sequence = data[1];
    } else {
        // Its sequence number is the one the decoder expects, or its CRC fails. Waiting for a
        // key frame, no number is expected (and OSC on the stream's port is only told by its
        // look: its packets begin with '/' or "#bundle").
        if (!synced_)
            return looksLikeOsc(data, size)
                       ? refuse(StreamRefusal::NotAStream, result, why,
                                "first byte 0x%02x: an OSC packet, not an avatar stream packet", unsigned(kind))
                       : refuse(StreamRefusal::NoKeyFrame, result, why, "delta packet while waiting for a key frame");
        if (packetCrc(model_id_, data, body, next_sequence_) != stored_crc)
            return refuseUnexpected(data, size, result, why);
        sequence = next_sequence_;
    }
    // Packets since the last one taken (0: the next one), as far as the 8-bit counter tells.
    const std::uint8_t gap = std::uint8_t(sequence - next_sequence_);
    // A key frame is taken whatever its number (a sender that restarted counts from 0 again).
    if (!key && synced_ && gap >= 128)
        return refuse(StreamRefusal::Stale, result, why, "packet %u is older than the expected %u", unsigned(sequence),
                      unsigned(next_sequence_));
    std::size_t at = bare ? 0 : 2;  // past kind and sequence
    if (key) {
        if (data[2] < kOldestVersion || data[2] > kVersion)
            return refuse(StreamRefusal::BadHeader, result, why, "stream format version %u, this program reads %d..%d",
                          unsigned(data[2]), kOldestVersion, kVersion);
        if (size < 2 + keyHeaderMinBytes(data[2]) + kCrcBytes)
            return refuse(StreamRefusal::TooShort, result, why, "key packet of %zu bytes has no room for its header",
                          size);
        if (settings_locked_ && data[2] != packetVersionOfFile(file_version_))
            return refuse(StreamRefusal::HeaderChanged, result, why,
                          "a version %u packet in a file of version %d (whose packets are version %d)",
                          unsigned(data[2]), file_version_, packetVersionOfFile(file_version_));
        StoredStreamSettings stored;
        std::size_t settings_bytes = 0;
        if (!readKeySettings(data + 3, body - 3, data[2], &stored, &settings_bytes))
            return refuse(StreamRefusal::TooShort, result, why, "key packet of %zu bytes ends inside its settings", size);
        if (Status s = adoptSettings(stored, result, why); s != Status::Ok)
            return s;
        version_ = data[2];
        settings_.packet_version = version_;
        at += 1 + settings_bytes;
    }
    // A delta packet out of sequence changes nothing: its sequence number is believed only once
    // a packet is taken (a corrupted or hostile packet whose CRC passes carries any number), and
    // the packet the decoder expects may still come (reordered). What was missed is counted
    // when the stream is taken up again, at the next key frame.
    if (!key && (!synced_ || gap != 0))
        return refuse(StreamRefusal::NoKeyFrame, result, why,
                      gap != 0 ? "packet %u follows a loss: waiting for a key frame"
                               : "packet %u: waiting for a key frame",
                      unsigned(sequence));

    const int m = mode_count_, slots = slotsOf(version_, m);
    RangeDecoder coder(data + at, body - at);
    if (bit_counts_)
        coder.countInto(bit_counts_, contexts_, m);
    std::uint16_t mark = kBareMarkProbability;
    if (bare && coder.bit(&mark) != 0) {
        synced_ = false;
        return refuse(StreamRefusal::BadPayload, result, why, "packet %u does not begin as a delta packet",
                      unsigned(sequence));
    }
    for (int f = 0; f < frames; ++f) {
        std::int32_t* level = decoded_[f];
        const bool absolute = f == 0 && key;
        if (absolute)
            startContexts(contexts_, version_, m);
        held_[f] = version_ >= 2 && coder.bit(&contexts_[kHeldContext]) != 0;
        // A held frame repeats the frame before; first in a key packet it codes the values again.
        const bool repeat = held_[f] && !absolute;
        if (repeat)
            std::memcpy(level, previous_, sizeof(std::int32_t) * std::size_t(slots));
        has_head_[f] = repeat ? previous_has_head_ : version_ >= 3 && coder.bit(&contexts_[kHasHeadContext]) != 0;
        // Without angles the frame codes none: a key frame holds 0 there, any other the levels before.
        const int coded = has_head_[f] ? slots : slotsOf(version_ < 3 ? version_ : 2, m);
        if (!repeat && version_ >= 3 && !has_head_[f])
            for (int a = 0; a < kHeadSlots; ++a)
                level[headSlot(m) + a] = absolute ? 0 : previous_[headSlot(m) + a];
        for (int v = 0; v < coded && !repeat; ++v) {
            std::int64_t value;
            if (!decodeValue(coder, absolute ? absoluteBins(contexts_, v, m) : deltaBins(contexts_, v), &value))
                value = std::int64_t(1) << 40;  // refused below
            if (!absolute)
                value += previous_[v];
            if (value > limit_[v] || value < -limit_[v]) {
                synced_ = false;
                return refuse(StreamRefusal::BadPayload, result, why, "frame %d of packet %u: value %d out of range", f,
                              unsigned(sequence), v);
            }
            level[v] = std::int32_t(value);
        }
        std::memcpy(previous_, level, sizeof(std::int32_t) * std::size_t(slots));
        previous_has_head_ = has_head_[f];
        // A bare packet's bundle may end early (the last packet of a stream).
        if (bare && f + 1 < frames && coder.bit(&contexts_[kMoreFramesContext]) == 0)
            frames = f + 1;
        dequantise(settings_, step_, level, c_[f], &pose_[f]);
        if (version_ >= 2)
            dequantiseLight(m, level, &light_[f]);
        else
            light_[f] = Light{};
        head_[f] = HeadAngles{};
        if (has_head_[f])
            dequantiseHead(m, level, &head_[f]);
    }
    // Taken: now its sequence number counts. A key frame after a gap of 1..127 packets counts
    // those packets' frames as lost, unless it is a sender's new start: sequence 0 after a gap
    // (a restarted sender counts from 0), or the first key frame heard, or the first after resync() (a silence
    // longer than the counter tells, in which the sender may have restarted at any number).
    if (key && gap != 0) {
        if (!seen_sequence_ || sequence == 0) {
            result->restart = packets_ > 0;  // not the first key frame heard
            restarts_ += result->restart ? 1 : 0;
        } else if (gap < 128) {
            result->lost_frames = gap * settings_.frames_per_packet;
            lost_ += std::uint64_t(result->lost_frames);
        }
    }
    seen_sequence_ = true;
    next_sequence_ = std::uint8_t(sequence + 1);
    synced_ = true;
    frames_in_packet_ = frames;
    frames_ += std::uint64_t(frames);
    for (int f = 0; f < frames; ++f)
        held_total_ += held_[f] ? 1 : 0;
    ++packets_;
    result->frames = frames;
    result->key = key;
    result->sequence = sequence;
    return Status::Ok;
}

bool StreamDecoder::frame(int i, const float** c, Pose* pose, Light* light, bool* held) const
{
    if (i < 0 || i >= frames_in_packet_)
        return false;
    if (c)
        *c = c_[i];
    if (pose)
        *pose = pose_[i];
    if (light)
        *light = light_[i];
    if (held)
        *held = held_[i];
    return true;
}

bool StreamDecoder::frame(int i, StreamFrame* out) const
{
    if (!out || !frame(i, &out->c, &out->pose, &out->light, &out->held))
        return false;
    out->has_head_angles = has_head_[i];
    out->head = head_[i];
    return true;
}

}  // namespace aamrt
