#include "stop_signal.h"

#include <cerrno>
#include <csignal>

namespace aam::player {

namespace {
volatile std::sig_atomic_t gStop = 0;

void onStopSignal(int) { gStop = 1; }
}  // namespace

int installStopHandlers()
{
    struct sigaction action {};
    action.sa_handler = onStopSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0;  // no SA_RESTART: interrupt clock_nanosleep
    if (sigaction(SIGTERM, &action, nullptr) < 0 || sigaction(SIGINT, &action, nullptr) < 0)
        return -errno;
    return 0;
}

bool stopRequested() { return gStop != 0; }
void requestStop() { gStop = 1; }
void clearStopRequest() { gStop = 0; }

}  // namespace aam::player
