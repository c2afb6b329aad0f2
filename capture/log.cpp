#include "log.h"

#include <cstdio>

namespace aam::capture::log {

namespace {
int level = 1;
void print(int minimum, const char* prefix, const std::string& text)
{
    if (level >= minimum)
        std::fprintf(stderr, "aam-capture: %s%s\n", prefix, text.c_str());
}
}  // namespace

void setVerbosity(int value) { level = value; }
int verbosity() { return level; }
void warning(const std::string& text) { print(1, "warning: ", text); }
void summary(const std::string& text) { print(1, "", text); }
void info(const std::string& text) { print(2, "", text); }
void debug(const std::string& text) { print(3, "debug: ", text); }

}  // namespace aam::capture::log
