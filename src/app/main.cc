// Entry point of the `areq` command-line tool: one binary, one subcommand per job.
#include <malloc.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/commands.h"
#include "common/errors.h"
#include "config/scenario_loader.h"
#include "env/strings.h"
#ifdef AREQ_WITH_TORCH
#include "run/libtorch_runtime.h"
#endif

// LibTorch allocates and frees tensors of megabytes in every update. By default glibc serves
// those with mmap and returns them with munmap, so every update page-faults its memory in again;
// measured here, that made an AREQ update 2x slower (494 -> 240 ms). Keep freed memory in the
// heap instead (allocations up to 32 MB, no trimming below 1 GB).
void keep_freed_memory() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 64 << 20);
}

// " (did you mean 'train'?)" when a known name is at most two edits from `name`, else "".
std::string closest_name(const std::string& name,
                         const std::map<std::string, areq::Command>& known) {
  std::string best;
  size_t best_distance = 3;
  for (const auto& [candidate, command] : known) {
    std::vector<size_t> row(candidate.size() + 1);  // Levenshtein distance, one row at a time
    for (size_t j = 0; j <= candidate.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= name.size(); ++i) {
      size_t diagonal = row[0];
      row[0] = i;
      for (size_t j = 1; j <= candidate.size(); ++j) {
        const size_t above = row[j];
        row[j] = std::min(
            {row[j] + 1, row[j - 1] + 1, diagonal + (name[i - 1] == candidate[j - 1] ? 0 : 1)});
        diagonal = above;
      }
    }
    if (row.back() < best_distance) best_distance = row.back(), best = candidate;
  }
  return best.empty() ? std::string() : " (did you mean '" + best + "'?)";
}

std::string names_of(const std::map<std::string, areq::Command>& commands) {
  std::vector<std::string> names;
  for (const auto& [name, command] : commands) names.push_back(name);
  return areq::join(names);
}

// `areq --version`: the version and, in a build with LibTorch, the LibTorch it runs on.
std::string version_text() {
  std::string text = std::string("areq ") + AREQ_VERSION;
#ifdef AREQ_WITH_TORCH
  text += "\n" + areq::libtorch_text();
#else
  text += " (without LibTorch: no train, eval, export)";
#endif
  return text;
}

#ifdef AREQ_INSTALLED_CONFIG_DIR_FROM_BINARY
// A command installed by pip (cmake/trainer_install.cmake) reads the presets and scenarios
// installed with the package: BIN/../lib/python3.X/site-packages/areq/configs.
void use_installed_configs() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec)
    areq::set_installed_config_dir(
        (exe.parent_path() / AREQ_INSTALLED_CONFIG_DIR_FROM_BINARY).lexically_normal().string());
}
#endif

int main(int argc, char** argv) {
  keep_freed_memory();
#ifdef AREQ_INSTALLED_CONFIG_DIR_FROM_BINARY
  use_installed_configs();
#endif
  CLI::App app{"areq: attention-based randomized ensemble multi-agent Q-learning on GAP"};
  app.require_subcommand(1);
  app.set_version_flag("--version", version_text);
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
  commands["export"] = areq::add_export_command(app);
#endif
  if (argc > 1 && argv[1][0] != '-' && !commands.count(argv[1])) {
    std::cerr << "areq: unknown subcommand '" << argv[1] << "'" << closest_name(argv[1], commands)
              << " (subcommands: " << names_of(commands) << "; areq --help)\n";
    return areq::kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message; its own codes (105, 106, ...) become the contract's "bad input".
    return app.exit(e) == 0 ? 0 : areq::kExitBadInput;
  }
  try {
#ifdef AREQ_WITH_TORCH
    areq::check_libtorch_runtime();  // never runs on a LibTorch it was not built for
#endif
    for (const auto* sub : app.get_subcommands()) return commands.at(sub->get_name())();
  } catch (const std::exception& e) {
    // One line (DESIGN §8): LibTorch appends a backtrace to its messages, which is dropped.
    const int code = areq::exit_code_for(e);
    const char* what = code == areq::kExitStopped    ? "areq: "
                       : code == areq::kExitDiverged ? "areq: diverged: "
                                                     : "areq: error: ";
    std::cerr << what << areq::first_line(e.what()) << "\n";
    return code;
  }
  return 0;
}
