// Runs an external program and collects what it prints (gnuplot is driven as a subprocess for
// the curves). Uses posix_spawnp, which is safe in a multi-threaded process (the trainer).
#pragma once

#include <string>
#include <vector>

namespace areq {

struct ProcessResult {
  int exit_code = 0;   // the exit status, or 128 + signal number when killed by a signal
  std::string output;  // stdout and stderr together
};

// Runs argv[0] (looked up on PATH) with argv. Throws std::runtime_error naming the program when
// it cannot be started (e.g. not installed).
ProcessResult run_process(const std::vector<std::string>& argv);

}  // namespace areq
