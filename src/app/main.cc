// Entry point of the `areq` command-line tool: one binary, one subcommand per job.
#include <iostream>
#include <map>
#include <stdexcept>

#include "app/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"areq: attention-based randomized ensemble multi-agent Q-learning on GAP"};
  app.require_subcommand(1);
  std::map<std::string, areq::Command> commands;
  commands["rollout"] = areq::add_rollout_command(app);
  commands["bench"] = areq::add_bench_command(app);
  commands["train"] = areq::add_train_command(app);
  commands["eval"] = areq::add_eval_command(app);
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
