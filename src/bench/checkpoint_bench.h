// `areq bench checkpoint` (DESIGN §8; docs/training.md "Checkpoint sizes"): the size and the
// save and load times of a run's checkpoint files — the networks with their targets and
// optimizer, and buffer.bin — for a replay buffer filled with N episodes of the preset's scenario
// played by its untrained learner at epsilon 1 (uniform random actions: on `default` nearly
// every episode runs to the episode limit, so this is the largest buffer of N episodes), beside
// the size the whole ring would take as raw tensors. One JSON line per N.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace areq {

struct CheckpointBenchOptions {
  std::string config = "areq";
  std::string scenario;
  std::vector<std::string> overrides;
  std::vector<int> episodes = {2500, 5000};
  std::string dir;  // where the files are written (default: a folder under the system's temp)
};

int run_checkpoint_bench(const CheckpointBenchOptions& options, std::ostream& out);

}  // namespace areq
