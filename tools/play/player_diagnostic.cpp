#include "player_diagnostic.h"

#include <cstdarg>
#include <cstdio>

namespace aam::player {

int Diagnostic::fail(int code, const char* format, ...)
{
    va_list args;
    va_start(args, format);
    std::vsnprintf(text, sizeof text, format, args);
    va_end(args);
    return code;
}

int Diagnostic::failAt(int code, const char* file, int line, const char* format, ...)
{
    int used = line > 0 ? std::snprintf(text, sizeof text, "%s:%d: ", file, line)
                        : std::snprintf(text, sizeof text, "%s: ", file);
    if (used < 0 || static_cast<size_t>(used) >= sizeof text)
        return code;
    va_list args;
    va_start(args, format);
    std::vsnprintf(text + used, sizeof text - used, format, args);
    va_end(args);
    return code;
}

}  // namespace aam::player
