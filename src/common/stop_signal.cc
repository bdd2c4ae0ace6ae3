// Stop-signal handlers (DESIGN §8).
#include "common/stop_signal.h"

#include <unistd.h>

#include <csignal>

#include "common/errors.h"

namespace areq {

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;

void on_stop_signal(int signal) {
  if (g_stop_signal != 0) _exit(128 + signal);  // the second signal: stop now
  g_stop_signal = signal;
  static const char kMessage[] =
      "areq: stop signal received: stopping at the next safe point (send it again to stop at "
      "once)\n";
  const ssize_t ignored = ::write(STDERR_FILENO, kMessage, sizeof(kMessage) - 1);
  (void)ignored;
}

}  // namespace

void install_stop_handlers() {
  struct sigaction action = {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  for (int signal : {SIGTERM, SIGINT, SIGUSR1}) sigaction(signal, &action, nullptr);
}

int stop_signal() { return g_stop_signal; }

void clear_stop_request() { g_stop_signal = 0; }

std::string signal_name(int signal) {
  switch (signal) {
    case SIGTERM:
      return "SIGTERM";
    case SIGINT:
      return "SIGINT";
    case SIGUSR1:
      return "SIGUSR1";
    default:
      return "signal " + std::to_string(signal);
  }
}

void throw_if_stop_requested(const std::string& what) {
  if (const int s = stop_signal(); s != 0)
    throw StoppedBySignal("stopped by " + signal_name(s) + ": " + what);
}

}  // namespace areq
