// SIGTERM and SIGINT ask the player to stop after the current frame. The handlers only set a
// flag; they are installed without SA_RESTART so the frame clock's sleep wakes up at once.
#pragma once

namespace aam::player {

int installStopHandlers();  // 0 or a negative errno
bool stopRequested();
void requestStop();         // as if a signal came (tests, and --timeout)
void clearStopRequest();

}  // namespace aam::player
