#include "avatar_stream_io.h"

#include "udp_socket.h"

#include <arpa/inet.h>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

namespace aamrt::host {

namespace {

std::int64_t monotonicNs()
{
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return std::int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// "HOST:PORT" split at the last ':'; false when there is no port 1..65535.
bool splitHostPort(const char* text, char* host, std::size_t hostSize, char* port, std::size_t portSize)
{
    const char* colon = std::strrchr(text, ':');
    if (!colon || colon == text)
        return false;
    const std::size_t hostLength = std::size_t(colon - text);
    const char* p = colon + 1;
    if (hostLength >= hostSize || std::strlen(p) >= portSize || !*p)
        return false;
    long value = 0;
    for (const char* q = p; *q; ++q) {
        if (*q < '0' || *q > '9')
            return false;
        value = value * 10 + (*q - '0');
        if (value > 65535)
            return false;
    }
    if (value < 1)
        return false;
    std::memcpy(host, text, hostLength);
    host[hostLength] = 0;
    std::snprintf(port, portSize, "%s", p);
    return true;
}

}  // namespace

aamrt::Pose mapPoseToDisplay(const aamrt::Pose& pose, int senderWidth, int senderHeight, int width, int height)
{
    const double kx = double(width) / senderWidth, ky = double(height) / senderHeight;
    const double k = kx < ky ? kx : ky;
    const double ox = (width - senderWidth * k) / 2, oy = (height - senderHeight * k) / 2;
    // Pixel centres are at integer coordinates (defaultPose centres at (W - 1) / 2).
    return {float(pose.scale * k), pose.rotation, float((pose.tx + 0.5) * k - 0.5 + ox),
            float((pose.ty + 0.5) * k - 0.5 + oy)};
}

// ---------------------------------------------------------------------------------------------
// AvatarStreamSink

AvatarStreamSink::~AvatarStreamSink()
{
    if (fd_ >= 0)
        ::close(fd_);
    if (file_.isOpen())
        file_.abandon();
}

bool AvatarStreamSink::fail(const char* format, ...)
{
    char text[768];
    std::va_list args;
    va_start(args, format);
    std::vsnprintf(text, sizeof text, format, args);
    va_end(args);
    std::snprintf(error_, sizeof error_, "%s: %s", target_, text);
    return false;
}

bool AvatarStreamSink::openEncoder(const char* target, const aamrt::StreamSettings& settings, const float* mode_sd)
{
    std::snprintf(target_, sizeof target_, "%s", target ? target : "(null)");
    error_[0] = 0;
    sent_ = send_failures_ = 0;
    aamrt::Diagnostic why;
    if (aamrt::Status st = encoder_.open(settings, mode_sd, &why); st != aamrt::Status::Ok)
        return fail("%s", why.message);
    return true;
}

bool AvatarStreamSink::openUdp(const char* hostPort, const aamrt::StreamSettings& settings, const float* mode_sd)
{
    if (!openEncoder(hostPort, settings, mode_sd))
        return false;
    char host[256], port[8];
    if (!hostPort || !splitHostPort(hostPort, host, sizeof host, port, sizeof port))
        return fail("not HOST:PORT (port 1..65535)");
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* found = nullptr;
    if (int rc = getaddrinfo(host, port, &hints, &found); rc != 0)
        return fail("cannot resolve %s: %s", host, gai_strerror(rc));
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    // connect(): send() needs no address, and a receiver's ICMP "port unreachable" comes back
    // as ECONNREFUSED on a later send, which is counted.
    const bool ok = fd_ >= 0 && ::connect(fd_, found->ai_addr, found->ai_addrlen) == 0;
    const int err = errno;
    freeaddrinfo(found);
    if (!ok)
        return fail("cannot open a UDP socket to it: %s", std::strerror(err));
    isFile_ = false;
    return true;
}

bool AvatarStreamSink::openFile(const char* path, const aamrt::StreamSettings& settings, const float* mode_sd)
{
    if (!openEncoder(path, settings, mode_sd))
        return false;
    if (!file_.open(path)) {
        std::snprintf(error_, sizeof error_, "%s", file_.error());
        return false;
    }
    isFile_ = true;
    std::uint8_t header[aamrt::stream::kFileHeaderBytes];
    encoder_.fileHeader(header);
    if (!file_.write(header, sizeof header)) {
        std::snprintf(error_, sizeof error_, "%s", file_.error());
        file_.abandon();
        return false;
    }
    return true;
}

bool AvatarStreamSink::emit(const std::uint8_t* packet, std::size_t size)
{
    if (size == 0)
        return true;
    if (isFile_) {
        const std::uint8_t length[2] = {std::uint8_t(size), std::uint8_t(size >> 8)};
        if (!file_.write(length, 2) || !file_.write(packet, size)) {
            std::snprintf(error_, sizeof error_, "%s", file_.error());
            return false;
        }
        ++sent_;
        return true;
    }
    for (;;) {
        const ssize_t n = ::send(fd_, packet, size, MSG_NOSIGNAL);
        if (n == ssize_t(size)) {
            ++sent_;
            return true;
        }
        if (n < 0 && errno == EINTR)
            continue;
        // No receiver yet, a full queue, a network down for a moment: the receiver heals at the
        // next key frame. Anything else (a bad address) is an error.
        if (n < 0 && errno != ECONNREFUSED && errno != ENOBUFS && errno != EAGAIN && errno != ENETUNREACH &&
            errno != EHOSTUNREACH)
            return fail("send: %s", std::strerror(errno));
        ++send_failures_;
        return true;
    }
}

bool AvatarStreamSink::send(const float* c, int count, const aamrt::Pose& pose, const aamrt::Light* light,
                            const aamrt::HeadAngles* head)
{
    if (!encoder_.isOpen() || (fd_ < 0 && !file_.isOpen()))
        return fail("stream not open");
    const std::uint8_t* packet = nullptr;
    std::size_t size = 0;
    if (aamrt::Status st = encoder_.addFrame(c, count, pose, light ? *light : aamrt::Light{}, head, &packet, &size);
        st != aamrt::Status::Ok)
        return fail("frame %llu: %s", (unsigned long long)encoder_.framesAdded(), aamrt::statusText(st));
    return emit(packet, size);
}

bool AvatarStreamSink::sendHeld()
{
    if (!encoder_.isOpen() || (fd_ < 0 && !file_.isOpen()))
        return fail("stream not open");
    const std::uint8_t* packet = nullptr;
    std::size_t size = 0;
    if (aamrt::Status st = encoder_.addHeldFrame(&packet, &size); st != aamrt::Status::Ok)
        return fail("frame %llu: %s", (unsigned long long)encoder_.framesAdded(), aamrt::statusText(st));
    return emit(packet, size);
}

bool AvatarStreamSink::close()
{
    bool ok = true;
    if (encoder_.isOpen() && (fd_ >= 0 || file_.isOpen())) {
        const std::uint8_t* packet = nullptr;
        std::size_t size = 0;
        ok = encoder_.flush(&packet, &size) == aamrt::Status::Ok && emit(packet, size);
    }
    if (fd_ >= 0) {
        ::close(fd_);
        fd_ = -1;
    }
    if (file_.isOpen()) {
        // The end record says the file is complete: a reader refuses a file without it.
        std::uint8_t end[aamrt::stream::kEndRecordBytes];
        encoder_.fileEndRecord(end);
        if (ok && !file_.write(end, sizeof end)) {
            std::snprintf(error_, sizeof error_, "%s", file_.error());
            ok = false;
        }
        if (!ok) {
            file_.abandon();
        } else if (!file_.commit()) {
            std::snprintf(error_, sizeof error_, "%s", file_.error());
            ok = false;
        }
    }
    return ok;
}

// ---------------------------------------------------------------------------------------------
// AvatarStreamSource

AvatarStreamSource::~AvatarStreamSource() { close(); }

void AvatarStreamSource::close()
{
    if (fd_ >= 0)
        ::close(fd_);
    fd_ = -1;
}

int AvatarStreamSource::open(const aamrt::Model& model, const char* bindAddress, int port, char* error,
                             std::size_t errorSize)
{
    close();
    aamrt::Diagnostic why;
    if (decoder_.open(model, &why) != aamrt::Status::Ok) {
        std::snprintf(error, errorSize, "avatar stream: %s", why.message);
        return -EINVAL;
    }
    fd_ = bindUdpSocket(bindAddress, port, "the avatar stream", &port_, error, errorSize);
    if (fd_ < 0) {
        const int err = fd_;
        fd_ = -1;
        return err;
    }
    queue_head_ = queue_size_ = 0;
    has_frame_ = seen_face_ = false;
    received_ = dropped_ = 0;
    senders_refused_ = 0;
    last_packet_ns_ = monotonicNs();
    return 0;
}

void AvatarStreamSource::push(const aamrt::StreamFrame& frame)
{
    if (queue_size_ == kQueueFrames) {
        queue_head_ = (queue_head_ + 1) % kQueueFrames;
        --queue_size_;
        ++dropped_;
    }
    const int slot = (queue_head_ + queue_size_) % kQueueFrames;
    std::memcpy(queue_c_[slot], frame.c, sizeof(float) * std::size_t(decoder_.modeCount()));
    queue_pose_[slot] = frame.pose;
    queue_light_[slot] = frame.light;
    queue_head_angles_[slot] = frame.head;
    queue_has_head_[slot] = frame.has_head_angles;
    ++queue_size_;
    ++received_;
}

bool AvatarStreamSource::takeFrame(const float** c, aamrt::Pose* pose, aamrt::Light* light)
{
    if (queue_size_ == 0)
        return false;
    std::memcpy(held_c_, queue_c_[queue_head_], sizeof(float) * std::size_t(decoder_.modeCount()));
    held_pose_ = queue_pose_[queue_head_];
    held_light_ = queue_light_[queue_head_];
    held_head_ = queue_head_angles_[queue_head_];
    held_has_head_ = queue_has_head_[queue_head_];
    queue_head_ = (queue_head_ + 1) % kQueueFrames;
    --queue_size_;
    has_frame_ = true;
    if (c)
        *c = held_c_;
    if (pose)
        *pose = held_pose_;
    if (light)
        *light = held_light_;
    return true;
}

int AvatarStreamSource::handlePacket(const std::uint8_t* data, std::size_t size, std::FILE* log)
{
    aamrt::StreamPacketResult result;
    aamrt::Diagnostic why;
    if (decoder_.decodePacket(data, size, &result, &why) != aamrt::Status::Ok) {
        if (result.refused && log && !logged_[int(result.reason)]) {
            logged_[int(result.reason)] = true;
            std::fprintf(log, "aam-play: avatar stream: packet refused (%s): %s (each reason is logged once)\n",
                         aamrt::refusalText(result.reason), why.message);
        }
        return 0;
    }
    for (int i = 0; i < result.frames; ++i) {
        aamrt::StreamFrame frame;
        // A held frame before any face was seen has no face to show again: the player goes on
        // showing what it shows before the first frame.
        if (decoder_.frame(i, &frame) && (!frame.held || seen_face_)) {
            push(frame);
            seen_face_ = seen_face_ || !frame.held;
        }
    }
    return result.frames;
}

int AvatarStreamSource::poll(std::FILE* log)
{
    if (fd_ < 0)
        return -EBADF;
    int frames = 0;
    const std::int64_t now = monotonicNs();
    for (int i = 0; i < 256; ++i) {
        sockaddr_in from{};
        socklen_t from_length = sizeof from;
        const ssize_t n = ::recvfrom(fd_, buffer_, sizeof buffer_, MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from),
                                     &from_length);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            if (errno == EAGAIN || errno == EWOULDBLOCK)
                break;
            return -errno;
        }
        // A sender not allowed is not heard at all: not decoded, and not a sign of life either.
        if (sender_check_ && from.sin_family == AF_INET && !sender_check_(sender_context_, from.sin_addr.s_addr)) {
            if (senders_refused_++ == 0 && log) {
                char address[INET_ADDRSTRLEN] = "?";
                inet_ntop(AF_INET, &from.sin_addr, address, sizeof address);
                std::fprintf(log,
                             "aam-play: avatar stream: packet from %s:%d ignored: not an allowed sender (%s); further "
                             "ones are only counted\n",
                             address, int(ntohs(from.sin_port)), sender_describe_);
            }
            continue;
        }
        if (now - last_packet_ns_ > silence_resync_ns_)
            decoder_.resync();
        last_packet_ns_ = now;
        // A datagram longer than any packet arrives cut to the buffer: refused as too long.
        frames += handlePacket(buffer_, std::size_t(n), log);
    }
    return frames;
}

// ---------------------------------------------------------------------------------------------
// StreamFileReader

bool StreamFileReader::fail(const char* format, ...)
{
    std::va_list args;
    va_start(args, format);
    std::vsnprintf(error_, sizeof error_, format, args);
    va_end(args);
    return false;
}

namespace {

// Reads up to `size` bytes (fewer only at the end of the file or on an error).
std::size_t readUpTo(std::FILE* f, std::uint8_t* data, std::size_t size)
{
    std::size_t got = 0;
    while (got < size) {
        const std::size_t n = std::fread(data + got, 1, size - got, f);
        if (n == 0)
            break;
        got += n;
    }
    return got;
}

}  // namespace

bool StreamFileReader::open(const char* path, const aamrt::Model& model)
{
    packets_.clear();
    frames_ = 0;
    model_ = &model;
    error_[0] = warning_[0] = 0;
    aamrt::Diagnostic why;
    if (decoder_.open(model, &why) != aamrt::Status::Ok)
        return fail("%s: %s", path, why.message);
    const bool standardInput = std::strcmp(path, "-") == 0;
    std::FILE* f = standardInput ? stdin : std::fopen(path, "rb");
    if (!f)
        return fail("%s: cannot open: %s", path, std::strerror(errno));
    const bool ok = readPackets(f, path);
    const bool readError = std::ferror(f) != 0;
    if (!standardInput)
        std::fclose(f);
    if (ok && readError)
        return fail("%s: read error", path);
    if (ok)
        rewind();
    return ok;
}

void StreamFileReader::rewind()
{
    cursor_ = 0;
    packet_frames_ = packet_next_ = 0;
    if (model_) {
        playback_.open(*model_);
        playback_.readFileHeader(header_, sizeof header_);
    }
}

bool StreamFileReader::next(aamrt::StreamFrame* out)
{
    if (packet_next_ == packet_frames_) {
        if (cursor_ + 2 > packets_.size())
            return false;
        const std::size_t length = std::size_t(packets_[cursor_]) | std::size_t(packets_[cursor_ + 1]) << 8;
        aamrt::StreamPacketResult result;
        // Checked when the file was read: the same decoder state decodes the same frames.
        if (playback_.decodePacket(packets_.data() + cursor_ + 2, length, &result) != aamrt::Status::Ok)
            return false;
        cursor_ += 2 + length;
        packet_frames_ = result.frames;
        packet_next_ = 0;
    }
    return playback_.frame(packet_next_++, out);
}

// The header first (a file that is not a stream is refused after its first 40 bytes, however
// long it is), then one packet at a time, each kept as it is once checked (so memory never
// holds more than the file; decoded, a frame of a few coded bits takes (modes + 4) floats).
bool StreamFileReader::readPackets(std::FILE* f, const char* path)
{
    aamrt::Diagnostic why;
    const std::size_t headerBytes = readUpTo(f, header_, sizeof header_);
    if (decoder_.readFileHeader(header_, headerBytes, &why) != aamrt::Status::Ok)
        return fail("%s: offset 0: %s", path, why.message);
    const bool hasEndRecord = decoder_.fileVersion() >= 2;
    std::size_t at = aamrt::stream::kFileHeaderBytes;
    std::uint8_t packet[65535];
    std::uint8_t first_sequence = 0;
    for (std::uint64_t index = 0;; ++index) {
        std::uint8_t length_bytes[2];
        const std::size_t got = readUpTo(f, length_bytes, 2);
        if (got == 0) {
            if (hasEndRecord)
                return fail("%s: ends at offset %zu after packet %llu without its end record: the file was cut short "
                            "(or its writer did not finish)",
                            path, at, (unsigned long long)index);
            std::snprintf(warning_, sizeof warning_,
                          "%s: warning: a format version 1 file, written before stream files had an end record: "
                          "whether it is complete cannot be checked",
                          path);
            break;
        }
        if (got < 2)
            return fail("%s: truncated at offset %zu: a packet length needs 2 bytes, 1 left", path, at);
        const std::size_t length = std::size_t(length_bytes[0]) | std::size_t(length_bytes[1]) << 8;
        if (length == 0 && hasEndRecord)
            return readEndRecord(f, path, at, index);
        const std::size_t body = readUpTo(f, packet, length);
        if (body < length)
            return fail("%s: truncated at offset %zu: packet %llu of %zu bytes, %zu left", path, at,
                        (unsigned long long)index, length, body);
        aamrt::StreamPacketResult result;
        if (decoder_.decodePacket(packet, length, &result, &why) != aamrt::Status::Ok)
            return fail("%s: offset %zu: packet %llu refused (%s): %s", path, at, (unsigned long long)index,
                        aamrt::refusalText(result.reason), why.message);
        // A file has no losses: the decoder takes a key frame whatever its number (a UDP sender
        // may restart), so a packet missing before one, or a key packet twice, shows only here.
        // (A version 4 delta packet carries its number in its CRC only: the decoder has already
        // refused one out of sequence.)
        if (index == 0)
            first_sequence = result.sequence;
        const std::uint8_t expected = std::uint8_t(first_sequence + index);
        if (result.sequence != expected || result.lost_frames > 0)
            return fail("%s: offset %zu: packet %llu has sequence number %u, expected %u: a packet is %s", path, at,
                        (unsigned long long)index, unsigned(result.sequence), unsigned(expected),
                        std::uint8_t(result.sequence - expected) < 128 ? "missing before it" : "duplicated or out of order");
        packets_.insert(packets_.end(), length_bytes, length_bytes + 2);
        packets_.insert(packets_.end(), packet, packet + length);
        frames_ += result.frames;
        at += 2 + length;
    }
    return checkComplete(path);
}

bool StreamFileReader::readEndRecord(std::FILE* f, const char* path, std::size_t at, std::uint64_t packets)
{
    aamrt::Diagnostic why;
    std::uint8_t record[aamrt::stream::kEndRecordBytes] = {};
    const std::size_t got = 2 + readUpTo(f, record + 2, sizeof record - 2);
    if (got < sizeof record)
        return fail("%s: truncated at offset %zu: the end record needs %zu bytes, %zu left", path, at, sizeof record, got);
    std::uint32_t recordedPackets = 0, recordedFrames = 0;
    if (decoder_.readFileEndRecord(record, sizeof record, &recordedPackets, &recordedFrames, &why) != aamrt::Status::Ok)
        return fail("%s: offset %zu: %s", path, at, why.message);
    if (recordedPackets != std::uint32_t(packets) || recordedFrames != std::uint32_t(frames_))
        return fail("%s: offset %zu: the end record counts %u packets and %u frames, the file holds %llu and %d", path,
                    at, unsigned(recordedPackets), unsigned(recordedFrames), (unsigned long long)packets, frames_);
    std::uint8_t extra;
    if (readUpTo(f, &extra, 1) != 0)
        return fail("%s: offset %zu: data after the end record", path, at + sizeof record);
    return checkComplete(path);
}

bool StreamFileReader::checkComplete(const char* path)
{
    if (decoder_.framesLost() > 0)
        return fail("%s: %llu frames lost (a file has no losses)", path, (unsigned long long)decoder_.framesLost());
    if (frames_ == 0)
        return fail("%s: no frames after the header", path);
    return true;
}

}  // namespace aamrt::host
