// `areq train` and `areq eval` (DESIGN §4-5): train a preset, resume a run, evaluate a run's
// checkpoint on its fixed test episodes.
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "common/stop_signal.h"
#include "config/run_config.h"
#include "env/episode_record.h"
#include "env/strings.h"
#include "run/metrics_log.h"
#include "run/trainer.h"

namespace areq {

namespace fs = std::filesystem;

namespace {

// `eval --csv`: t_env, the number of test episodes (`test_episodes`: metrics.csv's `episodes`
// counts training episodes), then metrics.csv's test columns, so that `areq plot` and `areq
// summary` read it with --metrics-file. The test columns are keys of the JSON line.
const std::vector<std::string>& eval_csv_columns() {
  static const std::vector<std::string> columns = {"t_env",
                                                   "test_episodes",
                                                   "test_goals_found_mean",
                                                   "test_success_rate",
                                                   "test_return_mean",
                                                   "test_ep_length_mean",
                                                   "test_collisions_mean"};
  return columns;
}

std::string eval_csv_row(long long t_env, const nlohmann::json& metrics) {
  std::string row = std::to_string(t_env) + "," + std::to_string(metrics.at("episodes").get<int>());
  for (size_t i = 2; i < eval_csv_columns().size(); ++i)
    row += "," + format_metric_value(metrics.at(eval_csv_columns()[i]).get<double>());
  return row;
}

struct TrainOptions {
  std::string config = "areq";
  std::string scenario;
  std::vector<std::string> overrides;
  long long seed = -1;
  std::string out;
  std::string resume;
  std::string device;  // --device: the same as --set device=...
  bool quiet = false;
};

// Trains to t_max and prints the final test metrics as one JSON line.
int train_and_report(Trainer& trainer) {
  if (trainer.complete()) {
    std::cerr << "areq train: " << trainer.run_dir() << " is complete (t_env " << trainer.t_env()
              << " >= t_max, DONE); nothing to do (--set t_max=N trains it on)\n";
    return 0;
  }
  const RoundSummary s = trainer.run();
  std::cout << nlohmann::json({{"run", trainer.run_dir()},
                               {"test_success_rate", s.success_rate},
                               {"test_goals_found_mean", s.goals_found_mean}})
                   .dump()
            << "\n";
  return 0;
}

int run_train(const TrainOptions& opt) {
  install_stop_handlers();
  if (!opt.resume.empty()) {
    if (!opt.scenario.empty() || opt.seed >= 0 || !opt.out.empty())
      throw ConfigError(
          "--resume continues a run with its saved config.yaml; drop --scenario, --seed and "
          "--out (--set may change only t_max, to extend the run, the device and the thread "
          "settings)");
    if (!fs::exists(fs::path(opt.resume) / "config.yaml"))
      throw ConfigError("--resume " + opt.resume +
                        ": no config.yaml in it (not a run folder, or a run stopped before it "
                        "wrote one: start it again with its train --config ... --out command)");
    RunConfig config = load_run_folder_config(opt.resume);
    std::vector<std::string> overrides = opt.overrides;
    if (!opt.device.empty()) overrides.push_back("device=" + opt.device);
    apply_resume_overrides(overrides, config);
    Trainer trainer(config, opt.resume, /*resume=*/true, TrainerOptions{!opt.quiet});
    return train_and_report(trainer);
  }
  ConfigRequest request;
  request.preset = opt.config;
  request.scenario = opt.scenario;
  request.overrides = opt.overrides;
  if (opt.seed >= 0) request.overrides.push_back("seed=" + std::to_string(opt.seed));
  if (!opt.device.empty()) request.overrides.push_back("device=" + opt.device);
  const RunConfig config = load_run_config(request);
  const std::string run_dir = opt.out.empty() ? default_run_dir(config) : opt.out;
  // The Trainer refuses a folder that already holds a run (it claims config.yaml atomically).
  Trainer trainer(config, run_dir, /*resume=*/false, TrainerOptions{!opt.quiet});
  return train_and_report(trainer);
}

struct EvalOptions {
  std::string run;
  static constexpr long long kUnset = std::numeric_limits<long long>::min();
  long long checkpoint = kUnset;  // unset: the newest
  long long episodes = kUnset;    // unset: the run's test_nepisode
  std::string record;
  std::string csv;  // also write the test metrics as CSV rows, one per checkpoint
  double epsilon = 0.0;
  bool all_checkpoints = false;
  std::string device;  // overrides the run's device (e.g. evaluate a CPU run on a GPU)
};

int run_eval(const EvalOptions& opt) {
  if (opt.checkpoint != EvalOptions::kUnset && opt.checkpoint < 0)
    throw ConfigError("--checkpoint " + std::to_string(opt.checkpoint) +
                      " is invalid: expected the t_env of one of the run's checkpoints (>= 0), "
                      "or no --checkpoint for the newest");
  if (opt.episodes != EvalOptions::kUnset && (opt.episodes < 1 || opt.episodes > 100000000))
    throw ConfigError("--episodes " + std::to_string(opt.episodes) +
                      " is invalid: expected an integer in [1, 100000000]");
  RunConfig config = load_run_folder_config(opt.run);
  if (!opt.device.empty()) apply_resume_overrides({"device=" + opt.device}, config);
  if (opt.all_checkpoints && (opt.checkpoint != EvalOptions::kUnset || !opt.record.empty()))
    throw ConfigError(
        "--all-checkpoints evaluates every checkpoint; drop --checkpoint and --record (record "
        "one checkpoint at a time)");
  std::vector<std::string> checkpoints;
  if (opt.all_checkpoints) {
    checkpoints = complete_checkpoints(opt.run);
    if (checkpoints.empty()) throw ConfigError("--run " + opt.run + ": no checkpoint in it");
  } else {
    checkpoints = {
        checkpoint_folder(opt.run, opt.checkpoint == EvalOptions::kUnset ? -1 : opt.checkpoint)};
  }
  apply_thread_settings(config);
  QLearner learner(config, make_spec(config.env), run_device(config), 0);
  const int episodes =
      opt.episodes != EvalOptions::kUnset ? static_cast<int>(opt.episodes) : config.test_nepisode;
  // The output files are opened first, so that an unwritable path fails before any evaluation.
  std::unique_ptr<JsonlWriter> record, csv;
  if (!opt.record.empty()) record = std::make_unique<JsonlWriter>(opt.record);
  if (!opt.csv.empty()) csv = std::make_unique<JsonlWriter>(opt.csv);
  install_stop_handlers();
  std::vector<std::string> csv_lines = {join(eval_csv_columns(), ",")};
  for (size_t i = 0; i < checkpoints.size(); ++i) {
    const std::string& ckpt = checkpoints[i];
    if (QLearner::is_policy_only(ckpt))  // an exported policy folder (areq export)
      learner.load_policy(ckpt);
    else
      learner.load(ckpt, /*for_training=*/false);
    std::vector<EpisodeRecord> records;
    const RoundSummary s =
        evaluate(learner, config, episodes, record ? &records : nullptr, opt.epsilon);
    throw_if_stop_requested("after " + std::to_string(i) + " of " +
                            std::to_string(checkpoints.size()) +
                            " checkpoints; no file written (run eval again)");
    if (record) {
      for (const auto& r : records) record->write_line(to_json_line(r));
      record->close();
    }
    nlohmann::json line = test_metrics_json(s);
    line["run"] = opt.run;
    line["checkpoint"] = fs::path(ckpt).filename().string();
    if (opt.epsilon > 0.0) line["epsilon"] = opt.epsilon;
    std::cout << line.dump() << std::endl;  // one line per checkpoint, as soon as it is known
    csv_lines.push_back(eval_csv_row(std::stoll(line["checkpoint"].get<std::string>()), line));
  }
  if (csv) {  // written whole at the end (temporary file, then rename)
    for (const std::string& l : csv_lines) csv->write_line(l);
    csv->close();
  }
  return 0;
}

}  // namespace

Command add_train_command(CLI::App& app) {
  auto opt = std::make_shared<TrainOptions>();
  CLI::App* sub = app.add_subcommand("train", "Train a preset (AREQ, baselines, ablations)");
  sub->add_option("--config", opt->config, "Preset name (configs/NAME.yaml) or YAML file")
      ->capture_default_str();
  sub->add_option("--scenario", opt->scenario, "Scenario name or YAML file (overrides the preset)");
  sub->add_option("--set", opt->overrides,
                  "Override a key: key=value, env.KEY=VALUE for scenario keys (repeatable)");
  sub->add_option("--seed", opt->seed, "Run seed (overrides the config)")
      ->check(CLI::Range(0LL, std::numeric_limits<long long>::max()));
  sub->add_option("--out", opt->out, "Run folder (default results/<name>__seed<k>__<time>)");
  sub->add_option("--resume", opt->resume,
                  "Continue the run in this folder from its last checkpoint (with --set t_max=N: "
                  "to a new budget; --device and the thread settings may also change)");
  sub->add_option("--device", opt->device,
                  "cpu or cuda (the same as --set device=...; with --resume, the device the run "
                  "goes on on)");
  sub->add_flag("--quiet", opt->quiet, "No progress lines");
  return [opt] { return run_train(*opt); };
}

Command add_eval_command(CLI::App& app) {
  auto opt = std::make_shared<EvalOptions>();
  CLI::App* sub = app.add_subcommand("eval", "Greedy evaluation of a run's checkpoint");
  sub->add_option("--run", opt->run, "Run folder")->required();
  sub->add_option("--checkpoint", opt->checkpoint, "t_env of the checkpoint (default: the last)");
  sub->add_option("--episodes", opt->episodes, "Test episodes (default: the run's test_nepisode)");
  sub->add_option("--record", opt->record, "Write the episodes as episode records (.jsonl)");
  sub->add_option("--csv", opt->csv,
                  "Also write the test metrics as CSV, one row per checkpoint evaluated (t_env and "
                  "metrics.csv's test columns; e.g. RUN/eval_512.csv for `areq plot "
                  "--metrics-file eval_512.csv`)");
  sub->add_option("--device", opt->device, "cpu or cuda (default: the run's device)");
  sub->add_flag("--all-checkpoints", opt->all_checkpoints,
                "Evaluate every checkpoint, oldest first: one JSON line each (a test curve on "
                "--episodes episodes)");
  sub->add_option("--epsilon", opt->epsilon,
                  "Random-action probability per agent and step (default 0: greedy, the "
                  "protocol; > 0 is a diagnostic)");
  return [opt] { return run_eval(*opt); };
}

}  // namespace areq
