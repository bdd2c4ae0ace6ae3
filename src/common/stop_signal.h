// Stop signals (DESIGN §8; docs/training.md "Signals"): SIGTERM (what a scheduler sends),
// SIGINT (Ctrl-C) and SIGUSR1 (Slurm's --signal warning) ask a command to stop at its next safe
// point: `train` writes a checkpoint, flushes its metrics and exits with kExitStopped; commands
// that write files leave no partial file. A second signal while stopping exits at once
// (128 + signal): every file is written atomically, so nothing saved is corrupted.
#pragma once

#include <string>

namespace areq {

// Installs the handlers (idempotent).
void install_stop_handlers();
// The signal that asked to stop (0 while none has).
int stop_signal();
inline bool stop_requested() { return stop_signal() != 0; }
// "SIGTERM", "SIGINT", "SIGUSR1" or "signal N".
std::string signal_name(int signal);
// Throws StoppedBySignal("stopped by SIG...: " + what) when a stop was asked for.
void throw_if_stop_requested(const std::string& what);
// Tests: forget a recorded signal.
void clear_stop_request();

}  // namespace areq
