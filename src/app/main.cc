// Entry point of the `areq` command-line tool: one binary, one subcommand per job.
#include <malloc.h>

#include <iostream>
#include <map>
#include <stdexcept>

#include "app/commands.h"

// LibTorch allocates and frees tensors of megabytes in every update. By default glibc serves
// those with mmap and returns them with munmap, so every update page-faults its memory in again;
// measured here, that made an AREQ update 2x slower (494 -> 240 ms). Keep freed memory in the
// heap instead (allocations up to 32 MB, no trimming below 1 GB).
void keep_freed_memory() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 64 << 20);
}

int main(int argc, char** argv) {
  keep_freed_memory();
  CLI::App app{"areq: attention-based randomized ensemble multi-agent Q-learning on GAP"};
  app.require_subcommand(1);
  std::map<std::string, areq::Command> commands;
  commands["rollout"] = areq::add_rollout_command(app);
  commands["bench"] = areq::add_bench_command(app);
  commands["plot"] = areq::add_plot_command(app);
  commands["replay"] = areq::add_replay_command(app);
  commands["summary"] = areq::add_summary_command(app);
  commands["plan"] = areq::add_plan_command(app);
  commands["sweep"] = areq::add_sweep_command(app);
#ifdef AREQ_WITH_TORCH
  commands["train"] = areq::add_train_command(app);
  commands["eval"] = areq::add_eval_command(app);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (const auto* sub : app.get_subcommands()) return commands.at(sub->get_name())();
  } catch (const std::exception& e) {
    std::cerr << "areq: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
