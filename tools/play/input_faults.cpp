#include "input_faults.h"

namespace aam::player {

const char* faultName(Fault fault)
{
    switch (fault) {
    case Fault::BadNumber: return "not a number";
    case Fault::NonFinite: return "NaN or infinite value";
    case Fault::TooManyValues: return "more values than the model has parameters";
    case Fault::UnknownExpression: return "unknown expression";
    case Fault::BadWeight: return "expression weight is not a number";
    case Fault::ExtraTokens: return "text after 'name weight'";
    case Fault::LineTooLong: return "line too long";
    case Fault::EmptyValue: return "empty value between commas (it would shift the values after it)";
    case Fault::OscMalformed: return "malformed OSC packet";
    case Fault::OscUnknownAddress: return "unknown OSC address";
    case Fault::OscBadArguments: return "OSC arguments of the wrong type";
    case Fault::OscTooLarge: return "OSC packet too large";
    case Fault::OscSenderNotAllowed: return "OSC packet from a sender not allowed";
    case Fault::NoHeadPose: return "a head pose for a model without a 3D shape (export one trained with --3d)";
    case Fault::BadHeadPose: return "'head' takes yaw [pitch [roll]] in degrees";
    case Fault::Count: break;
    }
    return "?";
}

void FaultCounter::record(Fault fault, const char* source, const char* detail)
{
    uint64_t& n = counts_[int(fault)];
    const char* hint = fault == Fault::UnknownExpression ? unknown_expression_hint_ : "";
    if (n++ == 0 && log_)
        std::fprintf(log_, "aam-play: %s: %s (%s)%s%s; skipped, further ones are only counted\n", source,
                     faultName(fault), detail, *hint ? ": " : "", hint);
}

uint64_t FaultCounter::total() const
{
    uint64_t sum = 0;
    for (uint64_t n : counts_)
        sum += n;
    return sum;
}

}  // namespace aam::player
