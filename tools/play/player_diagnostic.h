// Error reporting of the device player: no exceptions, no allocation. A function that can fail
// returns an int, 0 or a negative errno (-EINVAL, -ENOENT, ...), and writes what went wrong into
// the caller's Diagnostic ("FILE:LINE: problem" for parsers), which main prints.
#pragma once

#include <cstddef>

namespace aam::player {

struct Diagnostic {
    char text[320] = {};

    // printf-style; always returns `code` so a failing step can `return diag.fail(-EINVAL, ...)`.
    int fail(int code, const char* format, ...) __attribute__((format(printf, 3, 4)));
    // The same with a "FILE:LINE: " prefix (line 0: "FILE: ").
    int failAt(int code, const char* file, int line, const char* format, ...)
        __attribute__((format(printf, 5, 6)));
};

}  // namespace aam::player
