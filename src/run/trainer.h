// The training loop and evaluation protocol (paper §6; DESIGN §4-5): `batch_size_run` envs
// collect one episode each per round; then `utd` gradient updates once the buffer holds
// `batch_size` episodes; a greedy evaluation on the fixed test episodes every `test_interval`
// env steps (and at the start and the end); a metrics row per evaluation; atomic checkpoints.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "config/run_config.h"
#include "env/episode_record.h"
#include "run/episode_runner.h"

namespace areq {

// The config's device: CPU, or the first CUDA device; device cuda without a usable CUDA build
// and GPU is a ConfigError.
torch::Device run_device(const RunConfig& config);

// The seed of the fixed, unseen test episodes of a run (a stream apart from training's).
uint64_t test_seed(const RunConfig& config);
uint64_t train_seed(const RunConfig& config);

// Greedy evaluation on `episodes` test episodes (the first `episodes` of the run's test set).
// With epsilon > 0 (a diagnostic, not the protocol), each agent acts at random with that
// probability, from a fixed stream of the run's seed. epsilon outside [0, 1] is a ConfigError.
RoundSummary evaluate(QLearner& learner, const RunConfig& config, int episodes,
                      std::vector<EpisodeRecord>* records, double epsilon = 0.0);

// An evaluation's test metrics as JSON: `episodes` and the test_* means (what `areq eval` prints
// and RUN_DIR/final_eval.json holds, with the checkpoint added).
nlohmann::json test_metrics_json(const RoundSummary& summary);

// Applies the config's thread settings (DESIGN §6) and returns them as text for logs.
std::string apply_thread_settings(const RunConfig& config);

// The run folder name results_dir/<name>__seed<k>__<timestamp>.
std::string default_run_dir(const RunConfig& config);

// The complete checkpoint folders under run_dir/checkpoints (named by their t_env, holding
// trainer_state.json, which is written last), oldest first; empty when none.
std::vector<std::string> complete_checkpoints(const std::string& run_dir);
// The newest of them ("" when none).
std::string latest_checkpoint(const std::string& run_dir);

struct TrainerOptions {
  bool progress = true;  // progress lines on stderr
};

class Trainer {
 public:
  // A new run in `run_dir` (created; config.yaml written; a ConfigError if the folder already
  // holds a run's config.yaml, even one written a moment ago by a run started at the same time),
  // or a resumed one when `resume` (its config.yaml rewritten: `config` may carry a new t_max,
  // not below the checkpoint's t_env).
  Trainer(const RunConfig& config, std::string run_dir, bool resume, TrainerOptions options = {});
  // Trains to t_max, then plays the final policy's test episodes into replays/ and, when
  // final_test_nepisode > 0, evaluates it on that many test episodes into final_eval.json.
  // Returns the last test summary of metrics.csv (test_nepisode episodes).
  RoundSummary run();
  const std::string& run_dir() const { return run_dir_; }

 private:
  void save_checkpoint();
  void load_checkpoint(const std::string& dir);

  RunConfig config_;
  std::string run_dir_;
  TrainerOptions options_;
  torch::Device device_;
  QLearner learner_;
  EpisodeBuffer buffer_;
  EpisodeRunner runner_;
  Rng rng_;
  int64_t t_env_ = 0, episodes_ = 0, rounds_ = 0;
  int64_t last_test_t_ = -1, last_log_t_ = 0, last_save_t_ = 0;
  double time_collect_ = 0, time_env_ = 0, time_update_ = 0, time_eval_ = 0, wall_before_ = 0;
};

}  // namespace areq
