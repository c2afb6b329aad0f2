#include "keyframe_script.h"

#include "target_text.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

namespace aam::player {

namespace {

constexpr long kMaxScriptBytes = 16L << 20;

bool isBlank(char ch) { return ch == ' ' || ch == '\t' || ch == '\r'; }

const char* skipBlanks(const char* p, const char* end)
{
    while (p < end && isBlank(*p))
        ++p;
    return p;
}

const char* tokenEnd(const char* p, const char* end)
{
    while (p < end && !isBlank(*p) && *p != ',')
        ++p;
    return p;
}

bool tokenIs(const char* begin, const char* end, const char* word)
{
    size_t n = std::strlen(word);
    return size_t(end - begin) == n && std::memcmp(begin, word, n) == 0;
}

// Removes trailing blanks; returns the new end.
const char* trimEnd(const char* begin, const char* end)
{
    while (end > begin && (isBlank(end[-1]) || end[-1] == ','))
        --end;
    return end;
}

}  // namespace

bool parseInterpolation(const char* name, Interpolation* mode)
{
    if (std::strcmp(name, "linear") == 0)
        *mode = Interpolation::Linear;
    else if (std::strcmp(name, "smooth") == 0)
        *mode = Interpolation::Smooth;
    else
        return false;
    return true;
}

int KeyframeScript::load(const char* path, const ParameterSpace& space, Interpolation defaultMode,
                         Diagnostic& diag)
{
    std::FILE* file = std::fopen(path, "rb");
    if (!file)
        return diag.failAt(-errno, path, 0, "cannot open script: %s", std::strerror(errno));
    std::string text;
    char chunk[4096];
    size_t got;
    while ((got = std::fread(chunk, 1, sizeof chunk, file)) > 0) {
        text.append(chunk, got);
        if (long(text.size()) > kMaxScriptBytes) {
            std::fclose(file);
            return diag.failAt(-EFBIG, path, 0, "script larger than %ld bytes", kMaxScriptBytes);
        }
    }
    bool readError = std::ferror(file);
    std::fclose(file);
    if (readError)
        return diag.failAt(-EIO, path, 0, "read error");
    return parse(text.data(), text.size(), path, space, defaultMode, diag);
}

int KeyframeScript::parse(const char* text, size_t size, const char* name, const ParameterSpace& space,
                          Interpolation defaultMode, Diagnostic& diag)
{
    dimension_ = space.dimension();
    loop_ = false;
    times_.clear();
    modes_.clear();
    values_.clear();
    if (dimension_ < 1 || dimension_ > kMaxParams)
        return diag.failAt(-EINVAL, name, 0, "model has %d parameters (1..%d supported)", dimension_, kMaxParams);

    Interpolation mode = defaultMode;
    NumberUnit unit = NumberUnit::C;
    float c[kMaxParams];
    const char* end = text + size;
    int lineNumber = 0;
    for (const char* line = text; line < end;) {
        ++lineNumber;
        const char* newline = static_cast<const char*>(std::memchr(line, '\n', size_t(end - line)));
        const char* lineEnd = newline ? newline : end;
        const char* next = newline ? newline + 1 : end;
        if (std::memchr(line, '\0', size_t(lineEnd - line)))
            return diag.failAt(-EINVAL, name, lineNumber, "NUL byte in script");
        if (const void* hash = std::memchr(line, '#', size_t(lineEnd - line)))
            lineEnd = static_cast<const char*>(hash);
        const char* p = skipBlanks(line, lineEnd);
        lineEnd = trimEnd(p, lineEnd);
        line = next;
        if (p == lineEnd)
            continue;

        const char* te = tokenEnd(p, lineEnd);
        if (tokenIs(p, te, "loop")) {
            if (skipBlanks(te, lineEnd) != lineEnd)
                return diag.failAt(-EINVAL, name, lineNumber, "'loop' takes no arguments");
            loop_ = true;
            continue;
        }
        if (tokenIs(p, te, "units")) {
            const std::string word(skipBlanks(te, lineEnd), lineEnd);
            if (word != "sd" && word != "c")
                return diag.failAt(-EINVAL, name, lineNumber, "units '%s' is not sd or c", word.c_str());
            unit = word == "sd" ? NumberUnit::Sd : NumberUnit::C;
            continue;
        }
        if (tokenIs(p, te, "interpolation")) {
            const char* arg = skipBlanks(te, lineEnd);
            std::string word(arg, lineEnd);
            if (!parseInterpolation(word.c_str(), &mode))
                return diag.failAt(-EINVAL, name, lineNumber, "interpolation '%s' is not linear or smooth",
                                   word.c_str());
            continue;
        }

        float time;
        if (!parseNumber(p, te, &time))
            return diag.failAt(-EINVAL, name, lineNumber, "expected 'TIME TARGET', '%.*s' is not a time",
                               int(std::min<ptrdiff_t>(te - p, 40)), p);
        if (!std::isfinite(time) || time < 0)
            return diag.failAt(-EINVAL, name, lineNumber, "time %g must be finite and not negative", time);
        if (!times_.empty() && time <= times_.back())
            return diag.failAt(-EINVAL, name, lineNumber, "time %g is not after the previous keyframe (%g)",
                               time, times_.back());

        const char* target = skipBlanks(te, lineEnd);
        if (target == lineEnd)
            return diag.failAt(-EINVAL, name, lineNumber, "keyframe at %g has no target", time);
        // A trailing `linear` or `smooth` picks this segment's interpolation (only after at least
        // one other token, so an expression may still be called "smooth").
        Interpolation segment = mode;
        const char* lastToken = lineEnd;
        while (lastToken > target && !isBlank(lastToken[-1]) && lastToken[-1] != ',')
            --lastToken;
        if (lastToken > target) {
            std::string word(lastToken, lineEnd);
            if (parseInterpolation(word.c_str(), &segment))
                lineEnd = trimEnd(target, lastToken);
        }
        TextParse parsed = parseTargetText(target, lineEnd, space, c, unit);
        if (parsed.result == TextResult::Fault) {
            const char* hint = parsed.fault == Fault::UnknownExpression ? space.unknownExpressionHint() : "";
            return diag.failAt(-EINVAL, name, lineNumber, "%s %s%s%s", faultName(parsed.fault), parsed.detail,
                               *hint ? ": " : "", hint);
        }
        times_.push_back(time);
        modes_.push_back(segment);
        values_.insert(values_.end(), c, c + dimension_);
    }
    if (times_.empty())
        return diag.failAt(-EINVAL, name, 0, "script has no keyframes");
    if (loop_ && times_.back() <= 0)
        return diag.failAt(-EINVAL, name, 0, "'loop' needs a last keyframe after time 0");
    return 0;
}

bool KeyframeScript::setLoop(bool loop)
{
    if (loop && !(duration() > 0))
        return false;
    loop_ = loop;
    return true;
}

void KeyframeScript::evaluate(double t, float* c) const
{
    const size_t count = times_.size();
    const size_t n = size_t(dimension_);
    if (count == 0) {
        std::fill(c, c + n, 0.0f);
        return;
    }
    if (loop_ && t > times_.back())
        t = std::fmod(t, times_.back());
    if (!(t > times_.front())) {  // also catches NaN
        std::copy_n(values_.data(), n, c);
        return;
    }
    if (t >= times_.back()) {
        std::copy_n(values_.data() + (count - 1) * n, n, c);
        return;
    }
    // The segment [times_[k], times_[k + 1]) holding t.
    size_t k = size_t(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()) - 1;
    double u = (t - times_[k]) / (times_[k + 1] - times_[k]);
    if (modes_[k] == Interpolation::Smooth)
        u = u * u * (3.0 - 2.0 * u);
    const float* a = values_.data() + k * n;
    const float* b = a + n;
    for (size_t i = 0; i < n; ++i)
        c[i] = float(a[i] + (b[i] - a[i]) * u);
}

}  // namespace aam::player
