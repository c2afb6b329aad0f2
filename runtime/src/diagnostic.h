// The loaders' and the stream's way to say why they refused: a sentence into the caller's
// Diagnostic (when given), and the status returned as it is.
#pragma once

#include "aamrt/status.h"

namespace aamrt {

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
Status report(Diagnostic* diagnostic, Status status, const char* format, ...);

}  // namespace aamrt
