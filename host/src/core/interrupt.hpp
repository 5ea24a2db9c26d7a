// SIGINT and SIGTERM stop a command at its next safe point: the handler only
// records the signal; the writers (io/atomic_file.hpp) and the commands' frame
// loops ask stop_signal() and return Error::Interrupted, the unfinished
// result's temporary folder is removed on the way out, and main() exits with
// 128 + the signal (130 for SIGINT, 143 for SIGTERM).
#pragma once

#include "core/status.hpp"

namespace fringe {

// Installs the recording handler for SIGINT and SIGTERM (once, in main, for
// the commands that write files). A second signal ends the process at once.
void install_stop_handlers();

// The signal received (SIGINT or SIGTERM), or 0.
int stop_signal();

// Error::Interrupted naming the signal and what was being done, if a stop
// was asked for; else ok.
Status check_stop(const char *what);

} // namespace fringe
