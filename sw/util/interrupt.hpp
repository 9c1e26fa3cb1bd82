#pragma once

namespace rheosim {

// SIGINT and SIGTERM during a run: the first asks the run to stop at the end of its current
// step (it then writes its outputs and a report saying "interrupted"); the handler is reset on
// delivery (SA_RESETHAND), so a second signal ends the process at once as it normally would.
// install_stop_handlers() arms both; stop_signal() is the first signal received, 0 for none.
void install_stop_handlers();
int stop_signal();
inline bool stop_requested() {
  return stop_signal() != 0;
}

// "SIGINT", "SIGTERM" (or "signal N").
const char* signal_name(int signal);

// The exit status of a process stopped by `signal`, as a shell reports one it killed:
// 128 + N (130 for SIGINT, 143 for SIGTERM).
inline int interrupted_exit_code(int signal) {
  return 128 + signal;
}

}  // namespace rheosim
