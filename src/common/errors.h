// The failure contract of every `areq` command (DESIGN §8; docs/training.md "Exit codes"): the
// exceptions that carry a failure to main() and the exit code each one ends the process with.
#pragma once

#include <exception>
#include <stdexcept>
#include <string>

namespace areq {

enum ExitCode : int {
  kExitSuccess = 0,
  kExitBadInput = 2,    // a bad value, file or argument (ConfigError and any other error)
  kExitDiverged = 3,    // a non-finite loss or gradient norm stopped training (DivergedError)
  kExitIoFailure = 74,  // a file could not be written: full disk, unwritable path (IoError)
  kExitStopped = 75,    // stopped by SIGTERM / SIGINT / SIGUSR1 after a checkpoint: resumable
};

// A file that could not be written, read back or synced (ENOSPC, EACCES, EIO, ...): the message
// names the file and the system's reason.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Training diverged: a non-finite loss or gradient norm, caught before the optimizer step.
class DivergedError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A stop signal was honoured: what was saved is intact and the command can be run again.
class StoppedBySignal : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The exit code for an exception that reached main().
int exit_code_for(const std::exception& e);

// The first line of an exception text, without LibTorch's appended backtrace ("Exception raised
// from ..." and the frames after it).
std::string first_line(const std::string& text);

}  // namespace areq
