#include "capture_status.h"

#include <cstring>

namespace aam::capture {

std::string withErrno(const std::string& what, int err)
{
    return what + ": " + std::strerror(err);
}

}  // namespace aam::capture
