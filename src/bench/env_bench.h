// `areq bench env`: full env steps (dynamics, every observation and the state,
// resets included) through an EnvPool, against the naive reference of naive_observation.h run
// on the same episodes in the same process. One JSON object per line.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace areq {

struct EnvBenchOptions {
  std::vector<std::string> scenarios = {"default"};
  std::vector<std::string> overrides;  // --set key=value, applied to every scenario
  std::vector<int> threads = {1};
  int envs = 64;         // envs in the pool
  double seconds = 2.0;  // measuring time per configuration
  bool naive = true;     // also measure the naive reference and print the ratio
  unsigned long long seed = 0;
};

// Prints one JSON line per (scenario, threads, implementation) and returns 0.
int run_env_bench(const EnvBenchOptions& options, std::ostream& out);

}  // namespace areq
