// Messages to stderr by verbosity, so a systemd unit's journal gets them:
// 0 errors only, 1 warnings (default), 2 progress, 3 debug.
#pragma once

#include <string>

namespace aam::capture::log {

void setVerbosity(int level);
int verbosity();
void warning(const std::string& text);
// What a run produced ("saved 4 frames ..."): shown unless -q, like a warning, without its prefix.
void summary(const std::string& text);
void info(const std::string& text);
void debug(const std::string& text);

}  // namespace aam::capture::log
