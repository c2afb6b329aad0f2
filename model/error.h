// Errors of the desktop trainer and tools. The desktop code reports bad input by throwing
// aam::Error with a message that names the file (and line) and the problem; the commands
// catch it in main, print it and exit non-zero. (The device runtime in runtime/ uses no
// exceptions; it returns error codes.)
#pragma once

#include <stdexcept>
#include <string>

namespace aam {

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// "FILE:LINE: what" when line > 0, else "FILE: what".
[[noreturn]] void failAt(const std::string& file, int line, const std::string& what);
[[noreturn]] void fail(const std::string& what);

}  // namespace aam
