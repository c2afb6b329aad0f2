#include "params_line.h"

#include "target_text.h"

#include <cmath>
#include <cstdlib>
#include <cstring>

namespace aam::player {

namespace {

bool isSpace(char ch) { return ch == ' ' || ch == '\t' || ch == '\r' || ch == '\n'; }

// Skips spaces and commas; false for a second comma before the next value (an empty value,
// which would move every later value to an earlier parameter).
bool skipSeparators(char*& p, bool first)
{
    int commas = 0;
    while (isSpace(*p) || *p == ',')
        commas += *p++ == ',';
    return commas <= (first ? 0 : 1);  // one trailing comma is harmless
}

// "c1 c2, c3" into c. `non_finite` is set when a value is NaN or infinite (1e40 overflows).
LineKind parseNumbers(char* p, int modes, float* c, int& count, bool& non_finite, char* message,
                      std::size_t message_size)
{
    count = 0;
    for (bool first = true;; first = false) {
        char* start = p;
        if (!skipSeparators(p, first)) {
            std::snprintf(message, message_size, "empty value in '%.20s' (write 0 for a parameter left at the mean)",
                          start);
            return LineKind::Error;
        }
        if (!*p)
            return LineKind::Params;
        char* end = nullptr;
        const float v = std::strtof(p, &end);
        if (end == p || (*end && !isSpace(*end) && *end != ',')) {
            std::snprintf(message, message_size, "'%.20s' is not a number", p);
            return LineKind::Error;
        }
        if (count == modes) {
            std::snprintf(message, message_size, "more than the model's %d appearance parameters", modes);
            return LineKind::Error;
        }
        non_finite |= !std::isfinite(v);
        c[count++] = v;
        p = end;
    }
}

// What to say when a name is not among the model's expressions. The usual cause: an expression
// added to the .aam (`aam expression add`) after this .aamq was exported from it.

// Parses "c1 c2, c3" into c (count values) or an expression name. Fills `message` on error.

}  // namespace

std::string expressionHintFor(const aamrt::Model& model)
{
    std::string names;
    for (int e = 0; e < model.expressionCount(); ++e)
        names += std::string(e ? ", " : "") + model.expressionName(e);
    return (names.empty() ? std::string("the .aamq holds no expressions") : "the .aamq holds expressions " + names) +
           "; after `aam expression add`, export the model again";
}

LineKind parseLine(char* line, const aamrt::Model& model, float* c, int& count, bool& non_finite, char* message,
                   std::size_t message_size, float* head_degrees)
{
    char* p = line;
    while (*p == ' ' || *p == '\t')
        ++p;
    if (*p == 0 || *p == '\n' || *p == '\r' || *p == '#')
        return LineKind::Skip;
    if (head_degrees)
        head_degrees[0] = head_degrees[1] = head_degrees[2] = 0.0f;
    char* end_of_line = p + std::strcspn(p, "#\r\n");
    if (const char* head = findHeadClause(p, end_of_line)) {
        if (!model.hasHead3d() || !head_degrees) {
            std::snprintf(message, message_size, "'head' needs a model with a 3D shape (trained with --3d, exported "
                          "with its HEAD_3D)");
            return LineKind::Error;
        }
        const TextParse parsed = parseHeadClause(head, end_of_line, head_degrees);
        if (parsed.result != TextResult::Target) {
            std::snprintf(message, message_size, "%s: %s", faultName(parsed.fault), parsed.detail);
            non_finite |= parsed.fault == Fault::NonFinite;
            return LineKind::Error;
        }
        line[head - line] = 0;  // the rest is c or a name, or nothing (the mean face, turned)
        const char* q = p;
        while (*q == ' ' || *q == '\t')
            ++q;
        if (*q == 0) {
            for (int i = 0; i < model.modeCount(); ++i)
                c[i] = 0.0f;
            count = model.modeCount();
            return LineKind::Params;
        }
    }
    const bool numeric = (*p >= '0' && *p <= '9') || *p == '-' || *p == '+' || *p == '.' || *p == ',' ||
                         !std::strncmp(p, "nan", 3) || !std::strncmp(p, "inf", 3);
    if (numeric)
        return parseNumbers(p, model.modeCount(), c, count, non_finite, message, message_size);
    char* end = p + std::strcspn(p, " \t\r\n,");
    *end = 0;
    const int e = model.findExpression(p);
    if (e < 0) {
        std::snprintf(message, message_size, "'%.40s' is neither a number nor an expression of the model (%s)", p,
                      expressionHintFor(model).c_str());
        return LineKind::Error;
    }
    model.expressionParams(e, c);
    count = model.modeCount();
    return LineKind::Params;
}

// What is wrong with a line fgets read, or null: too long for the buffer, or holding a NUL
// byte (which ends fgets' string early, so it looks like a line without its newline).
const char* lineProblem(const char* line, std::size_t buffer_size, std::FILE* stream)
{
    if (std::strchr(line, '\n') || std::feof(stream))
        return nullptr;
    static char text[64];
    if (std::strlen(line) < buffer_size - 1)
        return "a NUL byte in the line (not a text file?)";
    std::snprintf(text, sizeof text, "line longer than %zu bytes", buffer_size - 1);
    return text;
}

}  // namespace aam::player
