// `areq export`: a run's policy as a small folder that `areq eval --run` loads (models/,
// docs/training.md "Shipped policies"): config.yaml, one checkpoint's agent.pt and
// trainer_state.json (its t_env; what marks a checkpoint complete), the run's final_eval.json,
// and model.json, the folder's own figure on the first N test episodes, which tests/scripts/
// models_test.sh checks that the folder reproduces.
#include <filesystem>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "common/errors.h"
#include "common/file_io.h"
#include "config/run_config.h"
#include "learn/q_learner.h"
#include "run/trainer.h"

namespace areq {

namespace {

namespace fs = std::filesystem;

struct ExportOptions {
  std::string run;
  std::string out;
  long long checkpoint = -1;  // -1: the newest
  int episodes = 512;
};

void copy_durably(const fs::path& from, const fs::path& to) {
  if (!fs::exists(from)) throw ConfigError("export: " + from.string() + " is missing");
  write_file_synced(to.string(), read_file(from.string()));
}

int run_export(const ExportOptions& opt) {
  if (opt.episodes < 1)
    throw ConfigError("--episodes " + std::to_string(opt.episodes) +
                      " is invalid: expected an integer >= 1");
  const RunConfig config = load_run_folder_config(opt.run);
  const std::string ckpt = checkpoint_folder(opt.run, opt.checkpoint);
  if (fs::exists(opt.out) && !fs::is_empty(opt.out))
    throw ConfigError("--out " + opt.out + " exists and is not empty (export writes a new folder)");
  const std::string t = fs::path(ckpt).filename().string();
  const fs::path tmp = fs::path(opt.out).string() + ".tmp";
  fs::remove_all(tmp);
  fs::create_directories(tmp / "checkpoints" / t);
  copy_durably(fs::path(opt.run) / "config.yaml", tmp / "config.yaml");
  copy_durably(fs::path(ckpt) / "agent.pt", tmp / "checkpoints" / t / "agent.pt");
  copy_durably(fs::path(ckpt) / "trainer_state.json",
               tmp / "checkpoints" / t / "trainer_state.json");
  if (fs::exists(fs::path(opt.run) / "final_eval.json"))
    copy_durably(fs::path(opt.run) / "final_eval.json", tmp / "final_eval.json");

  // The exported folder's own figure, through the same loading path as `eval --run`.
  apply_thread_settings(config);
  QLearner learner(config, make_spec(config.env), torch::Device(torch::kCPU), 0);
  learner.load_policy((tmp / "checkpoints" / t).string());
  const RoundSummary s = evaluate(learner, config, opt.episodes, nullptr);
  nlohmann::json model = test_metrics_json(s);
  model["source_run"] = opt.run;
  model["checkpoint"] = t;
  model["config"] = config.name;
  model["scenario"] = config.env.name;
  write_file_atomically((tmp / "model.json").string(), model.dump(2) + "\n");
  fsync_path(tmp.string());
  fs::remove_all(opt.out);
  rename_durably(tmp.string(), opt.out);
  std::cout << model.dump() << std::endl;
  return 0;
}

}  // namespace

Command add_export_command(CLI::App& app) {
  auto opt = std::make_shared<ExportOptions>();
  CLI::App* sub = app.add_subcommand(
      "export", "A run's policy as a small folder for eval and replay (e.g. models/NAME)");
  sub->add_option("--run", opt->run, "Run folder")->required();
  sub->add_option("--out", opt->out, "The new folder")->required();
  sub->add_option("--checkpoint", opt->checkpoint, "t_env of the checkpoint (default: the last)")
      ->check(CLI::Range(0LL, std::numeric_limits<long long>::max()));
  sub->add_option("--episodes", opt->episodes, "Test episodes of the figure recorded in model.json")
      ->capture_default_str();
  return [opt] { return run_export(*opt); };
}

}  // namespace areq
