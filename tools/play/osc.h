// OSC 1.0 packets (messages and bundles), parsed in place without allocation, and the player's
// OSC input: UDP datagrams carrying
//   /aam/c    f f f ...   a c vector (int32, float32, float64 or int64 arguments)
//   /aam/expr s [f]       a named expression and its weight (1 when left out)
//
// Why not liblo's server: it allocates an lo_message (and copies every argument) for each
// packet received and dispatches from its own thread or a blocking recv; the player's frame loop
// must not allocate and polls its inputs once a frame. The parser below is small, checks every
// length against the datagram and is fuzzed. Tests send their packets with liblo (when found),
// so the parser is checked against an independent implementation.
#pragma once

#include "player_diagnostic.h"
#include "input_faults.h"
#include "live_target.h"
#include "sender_allow.h"

#include <cstddef>
#include <cstdint>

namespace aam::player {

struct OscMessage {
    const char* address = nullptr;  // NUL-terminated, inside the packet
    const char* types = nullptr;    // type tags after the ',', NUL-terminated
    const uint8_t* arguments = nullptr;
    size_t argumentsSize = 0;
};

// Reads the arguments of a checked message in order.
class OscArguments {
public:
    explicit OscArguments(const OscMessage& message);
    bool atEnd() const { return *tag_ == '\0'; }
    char nextType() const { return *tag_; }
    // Takes an i, f, d or h argument as float; false (and nothing taken) for other types.
    bool takeNumber(float* value);
    // Takes an s or S argument; false for other types.
    bool takeString(const char** value);
    // Skips any argument.
    void skip();

private:
    const char* tag_;
    const uint8_t* data_;
    size_t left_;
};

using OscVisitor = void (*)(void* context, const OscMessage& message);

// Calls visit for every message of the packet (bundle elements in order, nested bundles up to a
// depth of 8) after checking the whole packet. Returns 0, or -EBADMSG with *reason set, in which
// case no message was visited.
int parseOscPacket(const uint8_t* data, size_t size, OscVisitor visit, void* context, const char** reason);

class OscInput {
public:
    OscInput(LiveTarget& target, FaultCounter& faults) : target_(target), faults_(faults) {}
    ~OscInput();
    OscInput(const OscInput&) = delete;
    OscInput& operator=(const OscInput&) = delete;

    // Binds a non-blocking UDP socket (bindAddress "127.0.0.1" by default; "0.0.0.0" for all
    // interfaces). port 0 picks a free port (see port()).
    int open(const char* bindAddress, int port, Diagnostic& diag);
    // Whose datagrams are parsed (default: `local`, see sender_allow.h); the others are counted
    // as Fault::OscSenderNotAllowed and dropped unread.
    void setAllow(const SenderAllow& allow) { allow_ = allow; }
    void close();
    int port() const { return port_; }

    // Handles every datagram waiting (at most 256 a call, so a flood cannot stall a frame).
    // Returns the number of targets taken or a negative errno. No allocation.
    int poll();
    // Handles one packet as if received; returns the targets taken.
    int handlePacket(const uint8_t* data, size_t size);
    uint64_t packets() const { return packets_; }

private:
    static void visit(void* self, const OscMessage& message);
    void handleMessage(const OscMessage& message);
    // The head's values of c (ParameterSpace::headValues) from the current target: /aam/c and
    // /aam/expr change the expression, /aam/head the head.
    void keepHead(float* c) const;

    LiveTarget& target_;
    FaultCounter& faults_;
    int fd_ = -1;
    int port_ = 0;
    int taken_ = 0;
    uint64_t packets_ = 0;
    SenderAllow allow_;
    alignas(8) uint8_t buffer_[4096];
};

}  // namespace aam::player
