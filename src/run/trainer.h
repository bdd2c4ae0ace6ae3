// The training loop and evaluation protocol (paper §6; DESIGN §4-5): `batch_size_run` envs
// collect one episode each per round; then `utd` gradient updates once the buffer holds
// `batch_size` episodes; a greedy evaluation on the fixed test episodes every `test_interval`
// env steps (and at the start and the end); a metrics row per evaluation; atomic checkpoints.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "config/run_config.h"
#include "env/episode_record.h"
#include "run/episode_runner.h"
#include "run/run_lock.h"
#include "run/trainer_state.h"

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
// The folder of the run's complete checkpoint at t_env `t` (t < 0: the newest); a ConfigError
// naming --checkpoint or --run when there is none.
std::string checkpoint_folder(const std::string& run_dir, long long t);
// The newest of them ("" when none).
std::string latest_checkpoint(const std::string& run_dir);

struct TrainerOptions {
  bool progress = true;  // progress lines on stderr
};

// RUN_DIR/DONE: written (atomically) as the last act of a run that reached t_max, after its
// replays and final_eval.json; holds {"t_env", "wall_time_s"}. A sweep's "done" is this file.
std::string done_marker(const std::string& run_dir);

class Trainer {
 public:
  // A new run in `run_dir` (created; config.yaml written; a ConfigError if the folder already
  // holds a run's config.yaml, or if another run holds the folder's lock at that moment),
  // or a resumed one when `resume` (its config.yaml rewritten: `config` may carry a new t_max,
  // not below the checkpoint's t_env). Either way the folder's lock (run/run_lock.h) is held
  // until the Trainer is destroyed. Resuming a folder that has a config.yaml but no complete
  // checkpoint yet starts that run from t_env 0; leftover temporary checkpoint folders
  // (checkpoints/N.tmp) are removed.
  Trainer(const RunConfig& config, std::string run_dir, bool resume, TrainerOptions options = {});
  // Whether the run had already finished when resumed (DONE for this t_max): run() then has
  // nothing to do.
  bool complete() const { return complete_; }
  int64_t t_env() const { return state_.t_env; }
  // Trains to t_max, then plays the final policy's test episodes into replays/ and, when
  // final_test_nepisode > 0, evaluates it on that many test episodes into final_eval.json, then
  // writes DONE. Returns the last test summary of metrics.csv (test_nepisode episodes). A run
  // killed during that final phase does it again when resumed.
  //
  // Failures (DESIGN §8), each with the last good checkpoint left intact:
  //  - a stop signal (common/stop_signal.h) is honoured between collection rounds: a
  //    checkpoint of that moment is written, then StoppedBySignal;
  //  - a non-finite loss or gradient norm (nan_policy: stop): DivergedError naming t_env;
  //  - a checkpoint that cannot be written: IoError (its temporary folder removed).
  RoundSummary run();
  const std::string& run_dir() const { return run_dir_; }

 private:
  // A checkpoint of this moment; `scheduled` (save_interval or the end) moves the schedule on.
  void save_checkpoint(bool scheduled);
  void prune_checkpoints(const std::string& newest);
  void load_checkpoint(const std::string& dir);
  std::string resume_hint() const;

  RunConfig config_;
  std::string run_dir_;
  TrainerOptions options_;
  torch::Device device_;
  QLearner learner_;
  EpisodeBuffer buffer_;
  EpisodeRunner runner_;
  Rng rng_;
  std::unique_ptr<RunLock> lock_;
  TrainerState state_;
  double wall_before_ = 0;
  bool complete_ = false;
};

}  // namespace areq
