#include "target_text.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace aam::player {

namespace {

bool isSeparator(char ch) { return ch == ' ' || ch == '\t' || ch == ',' || ch == '\r'; }

// The next token of [*pos, end): skips separators, returns false at the end.
bool nextToken(const char** pos, const char* end, const char** tokenBegin, const char** tokenEnd)
{
    const char* p = *pos;
    while (p < end && isSeparator(*p))
        ++p;
    if (p == end)
        return false;
    *tokenBegin = p;
    while (p < end && !isSeparator(*p))
        ++p;
    *tokenEnd = p;
    *pos = p;
    return true;
}

void setDetail(TextParse& parse, const char* begin, const char* end)
{
    int n = int(end - begin);
    std::snprintf(parse.detail, sizeof parse.detail, "'%.*s'", n > 40 ? 40 : n, begin);
}

TextParse failed(Fault fault, const char* begin, const char* end)
{
    TextParse parse;
    parse.result = TextResult::Fault;
    parse.fault = fault;
    setDetail(parse, begin, end);
    return parse;
}

// Commas in [begin, end): more than one between two values (or one before the first) is an
// empty value, which must not silently move the values after it to earlier parameters.
int commasIn(const char* begin, const char* end)
{
    int n = 0;
    for (const char* p = begin; p < end; ++p)
        n += *p == ',';
    return n;
}

bool looksNumeric(char ch)
{
    return (ch >= '0' && ch <= '9') || ch == '-' || ch == '+' || ch == '.';
}

// "1.5sd": a value in standard deviations of its mode.
bool endsWithSd(const char* begin, const char* end)
{
    return end - begin > 2 && end[-2] == 's' && end[-1] == 'd';
}

}  // namespace

bool parseNumber(const char* begin, const char* end, float* value)
{
    if (begin < end && *begin == '+')
        ++begin;
    if (begin == end)
        return false;
    // Through double, so a value beyond float range (1e40) becomes infinite and is reported as
    // such, and one below it (1e-50) becomes 0, instead of "not a number".
    double wide = 0;
    auto [ptr, ec] = std::from_chars(begin, end, wide);
    if (ec != std::errc() || ptr != end)
        return false;
    *value = std::fabs(wide) > double(std::numeric_limits<float>::max()) ? std::copysign(INFINITY, float(wide)) : float(wide);
    return true;
}

const char* findHeadClause(const char* begin, const char* end)
{
    const char* pos = begin;
    const char *tb, *te;
    while (nextToken(&pos, end, &tb, &te))
        if (te - tb == 4 && std::strncmp(tb, "head", 4) == 0)
            return tb;
    return nullptr;
}

TextParse parseHeadClause(const char* begin, const char* end, float* head)
{
    const char* pos = begin + 4;
    const char *tb, *te;
    int count = 0;
    while (nextToken(&pos, end, &tb, &te)) {
        float v;
        if (count == 3 || !parseNumber(tb, te, &v))
            return failed(Fault::BadHeadPose, begin, end);
        if (!std::isfinite(v))
            return failed(Fault::NonFinite, tb, te);
        head[count++] = v;
    }
    if (count == 0)
        return failed(Fault::BadHeadPose, begin, end);
    for (int i = count; i < 3; ++i)
        head[i] = 0.0f;
    TextParse ok;
    ok.result = TextResult::Target;
    return ok;
}

namespace {

// The text before any `head` clause: a c vector or `name [weight]`, into c[0..n).
TextParse parseFaceText(const char* begin, const char* end, const ParameterSpace& space, float* c, NumberUnit unit,
                        bool head_follows)
{
    const int n = space.modeCount();
    const char* pos = begin;
    const char *tb, *te;
    if (!nextToken(&pos, end, &tb, &te)) {
        if (!head_follows)
            return TextParse{};
        for (int i = 0; i < n; ++i)  // `head ...` alone: the mean face, turned
            c[i] = 0.0f;
        TextParse ok;
        ok.result = TextResult::Target;
        return ok;
    }

    TextParse ok;
    ok.result = TextResult::Target;
    if (looksNumeric(*tb) || (te - tb >= 3 && (std::strncmp(tb, "nan", 3) == 0 || std::strncmp(tb, "inf", 3) == 0))) {
        int count = 0;
        if (commasIn(begin, tb) > 0)
            return failed(Fault::EmptyValue, begin, te);
        do {
            float v;
            const bool inSd = unit == NumberUnit::Sd || endsWithSd(tb, te);
            if (!parseNumber(tb, endsWithSd(tb, te) ? te - 2 : te, &v))
                return failed(Fault::BadNumber, tb, te);
            if (!std::isfinite(v))
                return failed(Fault::NonFinite, tb, te);
            if (count == n)
                return failed(Fault::TooManyValues, tb, te);
            c[count] = inSd ? v * space.sd(count) : v;
            ++count;
            const char* previousEnd = te;
            if (!nextToken(&pos, end, &tb, &te))
                break;
            if (commasIn(previousEnd, tb) > 1)
                return failed(Fault::EmptyValue, previousEnd, tb);
        } while (true);
        for (int i = count; i < n; ++i)
            c[i] = 0.0f;
        return ok;
    }

    char name[64];
    if (te - tb >= int(sizeof name))
        return failed(Fault::UnknownExpression, tb, te);
    std::memcpy(name, tb, size_t(te - tb));
    name[te - tb] = '\0';
    float head[3] = {};  // the clause's values: looking the name up may overwrite them
    for (int i = 0; i < space.headValues(); ++i)
        head[i] = c[n + i];
    // The name first: "garbage here" is an unknown expression, not a bad weight.
    if (std::strcmp(name, "neutral") != 0 && !space.expression(name, c))
        return failed(Fault::UnknownExpression, name, name + std::strlen(name));
    float weight = 1.0f;
    if (nextToken(&pos, end, &tb, &te)) {
        if (!parseNumber(tb, te, &weight))
            return failed(Fault::BadWeight, tb, te);
        if (!std::isfinite(weight))
            return failed(Fault::NonFinite, tb, te);
        if (nextToken(&pos, end, &tb, &te))
            return failed(Fault::ExtraTokens, tb, te);
    }
    if (!weightedExpression(space, name, weight, c))
        return failed(Fault::UnknownExpression, name, name + std::strlen(name));
    for (int i = 0; i < space.headValues(); ++i)
        c[n + i] = head[i];
    return ok;
}

}  // namespace

TextParse parseTargetText(const char* begin, const char* end, const ParameterSpace& space, float* c, NumberUnit unit)
{
    if (const void* hash = std::memchr(begin, '#', size_t(end - begin)))
        end = static_cast<const char*>(hash);
    const char* head = findHeadClause(begin, end);
    const int modes = space.modeCount();
    if (head) {
        if (space.headValues() != 3)
            return failed(Fault::NoHeadPose, head, end);
        if (TextParse parsed = parseHeadClause(head, end, c + modes); parsed.result != TextResult::Target)
            return parsed;
    } else {
        for (int i = modes; i < space.dimension(); ++i)
            c[i] = 0.0f;
    }
    return parseFaceText(begin, head ? head : end, space, c, unit, head != nullptr);
}

}  // namespace aam::player
