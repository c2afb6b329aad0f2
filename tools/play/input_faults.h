// Bad live input (a malformed line on stdin, a bad OSC packet) is counted by kind, logged the
// first time each kind occurs, and skipped; the face keeps its last good target.
#pragma once

#include <cstdint>
#include <cstdio>

namespace aam::player {

enum class Fault : uint8_t {
    BadNumber,          // a token that is not a number where numbers are expected
    NonFinite,          // NaN or infinity
    TooManyValues,      // more c values than the model has
    UnknownExpression,  // a name the model does not define
    BadWeight,          // `name weight` whose weight is not a number
    ExtraTokens,        // text after `name weight`
    LineTooLong,        // a stdin line longer than the line buffer
    EmptyValue,         // ",," or a leading comma: an empty value would shift the later ones
    OscMalformed,       // truncated packet, bad padding, missing type tags, bad bundle
    OscUnknownAddress,  // an address other than /aam/c, /aam/expr, /aam/head, /aam/pose and /aam/angles
    OscBadArguments,    // argument types that do not fit the address
    OscTooLarge,        // a datagram larger than the receive buffer
    OscSenderNotAllowed,  // from an address --osc-allow does not name (not parsed)
    NoHeadPose,         // a head pose (`head YAW PITCH ROLL`, /aam/head) for a model without a 3D shape
    BadHeadPose,        // `head` not followed by one to three numbers
    Count
};

const char* faultName(Fault fault);

class FaultCounter {
public:
    // Log lines go to `log` (stderr by default; nullptr silences them).
    explicit FaultCounter(std::FILE* log = stderr) : log_(log) {}
    // Counts one fault; the first of each kind is logged with the source and a detail.
    void record(Fault fault, const char* source, const char* detail);
    uint64_t count(Fault fault) const { return counts_[int(fault)]; }
    uint64_t total() const;
    // Said after the first unknown expression's line (ParameterSpace::unknownExpressionHint); kept
    // as a pointer: it must outlive the counter.
    void setUnknownExpressionHint(const char* hint) { unknown_expression_hint_ = hint ? hint : ""; }

private:
    std::FILE* log_;
    const char* unknown_expression_hint_ = "";
    uint64_t counts_[int(Fault::Count)] = {};
};

}  // namespace aam::player
