// Avatar streams on the wire and on disk, around the runtime's codec (aamrt/avatar_stream.h,
// docs/avatar-stream.md):
//
//   AvatarStreamSink    the sender: UDP datagrams to HOST:PORT, or a stream file (.aams) written
//                       through the output writer (atomically; "-" is stdout)
//   AvatarStreamSource  the receiver: a non-blocking UDP socket polled once a frame (aam-play
//                       --input stream:PORT), no allocation after open
//   StreamFileReader    a whole stream file, checked packet by packet (aam-play --stream-file)
//
// Sender, e.g. in a tracker (mode_sd: the model's appearance sd as float, which is what the
// .aamq stores, so modelFingerprint() agrees with the receiver's):
//
//   aamrt::StreamSettings s;
//   s.model_id = aamrt::modelFingerprint(sd.data(), m);
//   s.mode_count = m;  s.frame_rate = 25;  s.frame_width = W;  s.frame_height = H;
//   aamrt::host::AvatarStreamSink sink;
//   if (!sink.openUdp("127.0.0.1:9100", s, sd.data()))  // or sink.openFile("talk.aams", s, sd)
//       die(sink.error());
//   per frame: if (!sink.send(c, m, pose)) die(sink.error());
//   at the end: if (!sink.close()) die(sink.error());      // a file is renamed into place here
//
// Nothing here throws; failures return false (or a negative errno) with a message naming the
// target and the problem.
#pragma once

#include "aamrt/avatar_stream.h"
#include "output_file.h"

#include <cstddef>
#include <cstdio>
#include <cstdint>
#include <vector>

namespace aamrt::host {

class AvatarStreamSink {
public:
    AvatarStreamSink() = default;
    ~AvatarStreamSink();  // an unclosed file is abandoned (an earlier file of its name stays)
    AvatarStreamSink(const AvatarStreamSink&) = delete;
    AvatarStreamSink& operator=(const AvatarStreamSink&) = delete;

    // "HOST:PORT" (an IPv4 address or a name resolved once, here), e.g. "127.0.0.1:9100".
    bool openUdp(const char* hostPort, const aamrt::StreamSettings& settings, const float* mode_sd);
    // A stream file: the file header, then each packet as u16 little-endian length + bytes, and
    // at close() the end record (what tells a reader the file is complete).
    bool openFile(const char* path, const aamrt::StreamSettings& settings, const float* mode_sd);

    // Codes one frame; sends (or writes) a packet when one is complete. A UDP send that the
    // network refuses (ECONNREFUSED: no receiver yet, ENOBUFS) is counted, not an error: the
    // receiver heals at the next key frame.
    // `light`: the light the face was seen in (null: the model's own); `head`: the head's angles
    // (null: none; sent in packet version 3 only).
    bool send(const float* c, int count, const aamrt::Pose& pose, const aamrt::Light* light = nullptr,
              const aamrt::HeadAngles* head = nullptr);
    // A frame whose face was not seen: its slot is kept, flagged held (the receiver shows the
    // frame before it again), so a recorded call stays as long as its source.
    bool sendHeld();
    void requestKeyFrame() { encoder_.requestKeyFrame(); }
    // Sends a partly filled packet, then closes the socket or commits the file.
    bool close();

    const char* error() const { return error_; }
    const aamrt::StreamEncoder& encoder() const { return encoder_; }
    std::uint64_t packetsSent() const { return sent_; }
    std::uint64_t sendFailures() const { return send_failures_; }

private:
    bool openEncoder(const char* target, const aamrt::StreamSettings& settings, const float* mode_sd);
    bool emit(const std::uint8_t* packet, std::size_t size);
    bool fail(const char* format, ...);

    aamrt::StreamEncoder encoder_;
    aam::output::OutputFile file_;
    int fd_ = -1;
    bool isFile_ = false;
    std::uint64_t sent_ = 0, send_failures_ = 0;
    char target_[512] = {};
    char error_[9216] = {};
};

// The receiving end of UDP: a non-blocking socket bound to bindAddress:port, polled once a
// frame; the latest decoded frame (c and the sender's pose) is kept. No allocation after open.
class AvatarStreamSource {
public:
    AvatarStreamSource() = default;
    ~AvatarStreamSource();
    AvatarStreamSource(const AvatarStreamSource&) = delete;
    AvatarStreamSource& operator=(const AvatarStreamSource&) = delete;

    // port 0 picks a free port (port()). The decoder takes streams for `model` only.
    int open(const aamrt::Model& model, const char* bindAddress, int port, char* error, std::size_t errorSize);
    void close();
    // Which senders are heard: called with each datagram's IPv4 source address (network byte
    // order); a datagram it refuses is dropped before decoding, counted (sendersRefused()) and,
    // the first time, logged with the address and `describe` (what would allow it). None set:
    // every sender is heard. aam-play passes aam::player::SenderAllow (--stream-allow).
    using SenderCheck = bool (*)(const void* context, std::uint32_t networkOrderAddress);
    void setSenderCheck(SenderCheck check, const void* context, const char* describe)
    {
        sender_check_ = check;
        sender_context_ = context;
        sender_describe_ = describe ? describe : "";
    }
    std::uint64_t sendersRefused() const { return senders_refused_; }
    int port() const { return port_; }

    // Reads every datagram waiting (at most 256 a call) and decodes it. Returns the number of
    // frames decoded (the latest is what latest() gives), or a negative errno. Refused packets
    // are counted by the decoder; the first of each reason is logged to `log` (when given).
    int poll(std::FILE* log = nullptr);
    // Handles one datagram as if received (tests, fuzzing).
    int handlePacket(const std::uint8_t* data, std::size_t size, std::FILE* log = nullptr);

    // The frames decoded wait in a queue and play one a frame (a packet bundling several
    // frames then plays at the sender's pace): takeFrame() gives the oldest waiting, false when
    // none waits (hold the last one: heldParams()/heldPose()). At most kQueueFrames wait; when
    // more arrive (a sender faster than the player) the oldest are dropped and counted.
    static constexpr int kQueueFrames = 2 * aamrt::stream::kMaxFramesPerPacket;
    bool takeFrame(const float** c, aamrt::Pose* pose, aamrt::Light* light = nullptr);
    bool hasFrame() const { return has_frame_; }          // any frame taken yet
    const float* heldParams() const { return held_c_; }   // the last frame taken
    const aamrt::Pose& heldPose() const { return held_pose_; }
    const aamrt::Light& heldLight() const { return held_light_; }
    // The head's angles of the last frame taken (degrees), null when the sender sent none.
    const aamrt::HeadAngles* heldHeadAngles() const { return held_has_head_ ? &held_head_ : nullptr; }
    std::uint64_t framesReceived() const { return received_; }
    std::uint64_t framesDropped() const { return dropped_; }
    // Seconds without a packet after which the decoder waits for a key frame again (a sender
    // that restarted, or a loss longer than the 8-bit sequence number can tell).
    void setSilenceResync(double seconds) { silence_resync_ns_ = std::int64_t(seconds * 1e9); }
    const aamrt::StreamDecoder& decoder() const { return decoder_; }
    aamrt::StreamDecoder& decoder() { return decoder_; }

private:
    void push(const aamrt::StreamFrame& frame);

    aamrt::StreamDecoder decoder_;
    int fd_ = -1;
    int port_ = 0;
    bool has_frame_ = false;
    bool seen_face_ = false;  // a frame not held has been decoded
    bool logged_[int(aamrt::StreamRefusal::Count)] = {};
    float queue_c_[kQueueFrames][aamrt::stream::kMaxModes] = {};
    aamrt::Pose queue_pose_[kQueueFrames] = {};
    aamrt::Light queue_light_[kQueueFrames] = {};
    aamrt::HeadAngles queue_head_angles_[kQueueFrames] = {};
    bool queue_has_head_[kQueueFrames] = {};
    int queue_head_ = 0, queue_size_ = 0;
    float held_c_[aamrt::stream::kMaxModes] = {};
    aamrt::Pose held_pose_{};
    aamrt::Light held_light_{};
    aamrt::HeadAngles held_head_{};
    bool held_has_head_ = false;
    std::uint64_t received_ = 0, dropped_ = 0;
    SenderCheck sender_check_ = nullptr;
    const void* sender_context_ = nullptr;
    const char* sender_describe_ = "";
    std::uint64_t senders_refused_ = 0;
    std::int64_t last_packet_ns_ = 0;
    std::int64_t silence_resync_ns_ = 2000000000;
    alignas(8) std::uint8_t buffer_[aamrt::stream::kMaxPacketBytes + 1];
};

// The sender's pose (in its frame_width x frame_height pixels) on a width x height display: scaled
// by the smaller of the two size ratios and centred (the sender's whole frame fits, letterboxed).
aamrt::Pose mapPoseToDisplay(const aamrt::Pose& pose, int senderWidth, int senderHeight, int width, int height);

// A stream file read whole and checked before any frame is used: the header against the model
// (first, before anything else is read), every packet's length, contents and sequence number
// (a file has no losses or duplicates), and the end record with the file's packet and frame
// counts. A truncated, corrupted or incomplete file is refused with a message naming the file
// and the byte offset. Memory: the file's packets as they are (never more than the file) and
// two decoders; frames are decoded again, one packet at a time, as they are played.
class StreamFileReader {
public:
    // Reads and checks `path` ("-" is stdin) for `model`, which must outlive the reader.
    bool open(const char* path, const aamrt::Model& model);
    // After a successful open, a warning to print or "" (a version 1 file, which has no end
    // record: whether it is complete cannot be told).
    const char* warning() const { return warning_; }
    int frameCount() const { return frames_; }
    // The frames in order: the next frame (its c valid until the next call; its pose in the
    // sender's pixels, its light, whether the sender held it, its head's angles when sent);
    // false after the last. rewind() starts again at the first.
    bool next(aamrt::StreamFrame* frame);
    void rewind();
    const aamrt::StreamSettings& settings() const { return decoder_.settings(); }
    const aamrt::StreamDecoder& decoder() const { return decoder_; }
    // Counts the adaptive bits next() decodes (aamrt::StreamDecoder::countBits).
    void countBits(std::uint32_t* counts) { playback_.countBits(counts); }
    const char* error() const { return error_; }

private:
    bool fail(const char* format, ...);
    bool readPackets(std::FILE* f, const char* path);
    bool readEndRecord(std::FILE* f, const char* path, std::size_t at, std::uint64_t packets);
    bool checkComplete(const char* path);

    aamrt::StreamDecoder decoder_;   // checks the file
    aamrt::StreamDecoder playback_;  // decodes it again for next()
    const aamrt::Model* model_ = nullptr;
    std::uint8_t header_[aamrt::stream::kFileHeaderBytes] = {};
    std::vector<std::uint8_t> packets_;  // every packet record (u16 length + bytes) as in the file
    int frames_ = 0;
    std::size_t cursor_ = 0;               // the next packet record in packets_
    int packet_frames_ = 0, packet_next_ = 0;  // frames of the packet decoded last, the next one
    char error_[9216] = {};
    char warning_[4400] = {};
};

}  // namespace aamrt::host
