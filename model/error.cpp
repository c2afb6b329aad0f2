#include "error.h"

namespace aam {

void failAt(const std::string& file, int line, const std::string& what)
{
    if (line > 0)
        throw Error(file + ":" + std::to_string(line) + ": " + what);
    throw Error(file + ": " + what);
}

void fail(const std::string& what)
{
    throw Error(what);
}

}  // namespace aam
