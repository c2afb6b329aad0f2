#include "osc.h"

#include "udp_socket.h"

#include <arpa/inet.h>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

namespace aam::player {

namespace {

uint32_t readBigEndian32(const uint8_t* p)
{
    return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3];
}

uint64_t readBigEndian64(const uint8_t* p)
{
    return uint64_t(readBigEndian32(p)) << 32 | readBigEndian32(p + 4);
}

// The padded size of the OSC string at data (NUL within size, zero padding to a multiple of 4),
// or 0 when it is not a valid string.
size_t oscStringSize(const uint8_t* data, size_t size)
{
    const void* nul = std::memchr(data, 0, size);
    if (!nul)
        return 0;
    size_t length = size_t(static_cast<const uint8_t*>(nul) - data);
    size_t padded = (length + 4) & ~size_t(3);
    if (padded > size)
        return 0;
    for (size_t i = length; i < padded; ++i)
        if (data[i] != 0)
            return 0;
    return padded;
}

// The size of one argument of type tag at data, or SIZE_MAX when it does not fit or is unknown.
size_t argumentSize(char tag, const uint8_t* data, size_t size)
{
    constexpr size_t bad = SIZE_MAX;
    switch (tag) {
    case 'i': case 'f': case 'c': case 'r': case 'm':
        return size >= 4 ? 4 : bad;
    case 'h': case 'd': case 't':
        return size >= 8 ? 8 : bad;
    case 's': case 'S': {
        size_t n = oscStringSize(data, size);
        return n ? n : bad;
    }
    case 'b': {
        if (size < 4)
            return bad;
        uint32_t length = readBigEndian32(data);
        if (length > size - 4)
            return bad;
        size_t padded = 4 + ((size_t(length) + 3) & ~size_t(3));
        return padded <= size ? padded : bad;
    }
    case 'T': case 'F': case 'N': case 'I':
        return 0;
    default:
        return bad;
    }
}

int checkMessage(const uint8_t* data, size_t size, OscMessage* message, const char** reason)
{
    size_t addressSize = oscStringSize(data, size);
    if (addressSize == 0 || data[0] != '/') {
        *reason = "address is not a NUL-terminated, padded string starting with '/'";
        return -EBADMSG;
    }
    const uint8_t* p = data + addressSize;
    size_t left = size - addressSize;
    size_t typesSize = left ? oscStringSize(p, left) : 0;
    if (typesSize == 0 || p[0] != ',') {
        *reason = "no type tag string";
        return -EBADMSG;
    }
    message->address = reinterpret_cast<const char*>(data);
    message->types = reinterpret_cast<const char*>(p + 1);
    p += typesSize;
    left -= typesSize;
    message->arguments = p;
    for (const char* tag = message->types; *tag; ++tag) {
        size_t n = argumentSize(*tag, p, left);
        if (n == SIZE_MAX) {
            *reason = "argument truncated or of an unknown type";
            return -EBADMSG;
        }
        p += n;
        left -= n;
    }
    if (left != 0) {
        *reason = "bytes after the last argument";
        return -EBADMSG;
    }
    message->argumentsSize = size_t(p - message->arguments);
    return 0;
}

constexpr char kBundleTag[8] = {'#', 'b', 'u', 'n', 'd', 'l', 'e', '\0'};
constexpr int kMaxBundleDepth = 8;

// Checks (visit == nullptr) or visits the packet.
int walkPacket(const uint8_t* data, size_t size, int depth, OscVisitor visit, void* context,
               const char** reason)
{
    if (size == 0 || size % 4 != 0) {
        *reason = "size is not a positive multiple of 4";
        return -EBADMSG;
    }
    if (size >= 16 && std::memcmp(data, kBundleTag, 8) == 0) {
        if (depth >= kMaxBundleDepth) {
            *reason = "bundles nested too deep";
            return -EBADMSG;
        }
        size_t pos = 16;  // tag and time tag
        while (pos < size) {
            if (size - pos < 4) {
                *reason = "bundle element size truncated";
                return -EBADMSG;
            }
            uint32_t elementSize = readBigEndian32(data + pos);
            pos += 4;
            if (elementSize > size - pos) {
                *reason = "bundle element larger than the packet";
                return -EBADMSG;
            }
            if (int r = walkPacket(data + pos, elementSize, depth + 1, visit, context, reason); r < 0)
                return r;
            pos += elementSize;
        }
        return 0;
    }
    if (data[0] == '#') {
        *reason = "unknown '#' packet";
        return -EBADMSG;
    }
    OscMessage message;
    if (int r = checkMessage(data, size, &message, reason); r < 0)
        return r;
    if (visit)
        visit(context, message);
    return 0;
}

}  // namespace

int parseOscPacket(const uint8_t* data, size_t size, OscVisitor visit, void* context, const char** reason)
{
    // Check everything first, so a bad element late in a bundle rejects the whole packet.
    if (int r = walkPacket(data, size, 0, nullptr, nullptr, reason); r < 0)
        return r;
    return walkPacket(data, size, 0, visit, context, reason);
}

OscArguments::OscArguments(const OscMessage& message)
    : tag_(message.types), data_(message.arguments), left_(message.argumentsSize)
{
}

void OscArguments::skip()
{
    if (atEnd())
        return;
    size_t n = argumentSize(*tag_, data_, left_);
    if (n == SIZE_MAX) {  // cannot happen for a checked message; stop rather than overrun
        tag_ = "";
        return;
    }
    data_ += n;
    left_ -= n;
    ++tag_;
}

bool OscArguments::takeNumber(float* value)
{
    switch (*tag_) {
    case 'i': *value = float(int32_t(readBigEndian32(data_))); break;
    case 'f': {
        uint32_t bits = readBigEndian32(data_);
        std::memcpy(value, &bits, 4);
        break;
    }
    case 'h': *value = float(int64_t(readBigEndian64(data_))); break;
    case 'd': {
        uint64_t bits = readBigEndian64(data_);
        double d;
        std::memcpy(&d, &bits, 8);
        // Out-of-range doubles become infinity, which the caller rejects.
        *value = std::isfinite(d) && std::fabs(d) > 3.0e38 ? (d > 0 ? INFINITY : -INFINITY) : float(d);
        break;
    }
    default: return false;
    }
    skip();
    return true;
}

bool OscArguments::takeString(const char** value)
{
    if (*tag_ != 's' && *tag_ != 'S')
        return false;
    *value = reinterpret_cast<const char*>(data_);
    skip();
    return true;
}

OscInput::~OscInput() { close(); }

void OscInput::close()
{
    if (fd_ >= 0)
        ::close(fd_);
    fd_ = -1;
}

int OscInput::open(const char* bindAddress, int port, Diagnostic& diag)
{
    close();
    const int fd = aamrt::host::bindUdpSocket(bindAddress, port, "OSC", &port_, diag.text, sizeof diag.text);
    if (fd < 0)
        return fd;
    fd_ = fd;
    return 0;
}

int OscInput::poll()
{
    if (fd_ < 0)
        return 0;
    int taken = 0;
    for (int i = 0; i < 256; ++i) {
        sockaddr_in from{};
        socklen_t fromLength = sizeof from;
        ssize_t got = ::recvfrom(fd_, buffer_, sizeof buffer_, MSG_TRUNC | MSG_DONTWAIT,
                                 reinterpret_cast<sockaddr*>(&from), &fromLength);
        if (got < 0) {
            if (errno == EINTR)
                continue;
            if (errno == EAGAIN || errno == EWOULDBLOCK)
                break;
            return -errno;
        }
        if (from.sin_family == AF_INET && !allow_.allows(from.sin_addr.s_addr)) {
            ++packets_;
            char address[16], detail[320];
            formatIpv4(from.sin_addr.s_addr, address, sizeof address);
            std::snprintf(detail, sizeof detail, "%s; --osc-allow %s", address, allow_.text());
            faults_.record(Fault::OscSenderNotAllowed, "OSC", detail);
            continue;
        }
        if (size_t(got) > sizeof buffer_) {
            ++packets_;
            faults_.record(Fault::OscTooLarge, "OSC", "larger than 4096 bytes");
            continue;
        }
        taken += handlePacket(buffer_, size_t(got));
    }
    return taken;
}

int OscInput::handlePacket(const uint8_t* data, size_t size)
{
    ++packets_;
    taken_ = 0;
    const char* reason = "";
    if (parseOscPacket(data, size, &OscInput::visit, this, &reason) < 0)
        faults_.record(Fault::OscMalformed, "OSC", reason);
    return taken_;
}

void OscInput::visit(void* self, const OscMessage& message)
{
    static_cast<OscInput*>(self)->handleMessage(message);
}

void OscInput::keepHead(float* c) const
{
    const ParameterSpace& space = target_.space();
    for (int i = space.modeCount(); i < space.dimension(); ++i)
        c[i] = target_.values()[i];
}

void OscInput::handleMessage(const OscMessage& message)
{
    const ParameterSpace& space = target_.space();
    float c[kMaxParams];
    OscArguments args(message);
    char detail[64];
    if (std::strcmp(message.address, "/aam/c") == 0) {
        int count = 0;
        while (!args.atEnd()) {
            float v;
            if (!args.takeNumber(&v)) {
                std::snprintf(detail, sizeof detail, "/aam/c type tags ',%.32s'", message.types);
                faults_.record(Fault::OscBadArguments, "OSC", detail);
                return;
            }
            if (!std::isfinite(v)) {
                faults_.record(Fault::NonFinite, "OSC", "/aam/c");
                return;
            }
            if (count == space.dimension()) {
                faults_.record(Fault::TooManyValues, "OSC", "/aam/c");
                return;
            }
            c[count++] = v;
        }
        if (count == 0) {
            faults_.record(Fault::OscBadArguments, "OSC", "/aam/c without values");
            return;
        }
        if (count > space.modeCount()) {
            faults_.record(Fault::TooManyValues, "OSC", "/aam/c");
            return;
        }
        for (int i = count; i < space.modeCount(); ++i)
            c[i] = 0.0f;
        keepHead(c);
    } else if (std::strcmp(message.address, "/aam/expr") == 0) {
        const char* name;
        float weight = 1.0f;
        bool ok = args.takeString(&name) && (args.atEnd() || args.takeNumber(&weight)) && args.atEnd();
        if (!ok) {
            std::snprintf(detail, sizeof detail, "/aam/expr type tags ',%.32s'", message.types);
            faults_.record(Fault::OscBadArguments, "OSC", detail);
            return;
        }
        if (!std::isfinite(weight)) {
            faults_.record(Fault::NonFinite, "OSC", "/aam/expr weight");
            return;
        }
        if (!weightedExpression(space, name, weight, c)) {
            std::snprintf(detail, sizeof detail, "'%.40s'", name);
            faults_.record(Fault::UnknownExpression, "OSC", detail);
            return;
        }
        keepHead(c);
    } else if (std::strcmp(message.address, "/aam/head") == 0) {
        // yaw [pitch [roll]] in degrees; the expression stays as it is.
        if (space.headValues() != 3) {
            faults_.record(Fault::NoHeadPose, "OSC", "/aam/head");
            return;
        }
        float head[3] = {};
        int count = 0;
        while (!args.atEnd()) {
            if (count == 3 || !args.takeNumber(&head[count])) {
                std::snprintf(detail, sizeof detail, "/aam/head type tags ',%.32s'", message.types);
                faults_.record(Fault::OscBadArguments, "OSC", detail);
                return;
            }
            if (!std::isfinite(head[count])) {
                faults_.record(Fault::NonFinite, "OSC", "/aam/head");
                return;
            }
            ++count;
        }
        if (count == 0) {
            faults_.record(Fault::OscBadArguments, "OSC", "/aam/head without values");
            return;
        }
        for (int i = 0; i < space.dimension(); ++i)
            c[i] = target_.values()[i];
        for (int i = 0; i < 3; ++i)
            c[space.modeCount() + i] = head[i];
    } else if (std::strcmp(message.address, "/aam/pose") == 0 || std::strcmp(message.address, "/aam/angles") == 0) {
        // aam-track sends where the face was in its frame, and (a 3D model) the head's angles as
        // it saw them; the player places the face itself, and the tracked c already holds the
        // turn, so drawing those angles too would turn the face twice.
        return;
    } else {
        std::snprintf(detail, sizeof detail, "'%.40s'", message.address);
        faults_.record(Fault::OscUnknownAddress, "OSC", detail);
        return;
    }
    target_.set(c);
    ++taken_;
}

}  // namespace aam::player
