// A checkpoint's trainer_state.json (DESIGN §5, §8): the trainer's counters, its acting RNG and
// what it has accumulated since the last metrics row (the training episodes and the learner
// statistics), so that a run resumed from any checkpoint logs exactly the rows of the same run
// uninterrupted. Plain C++ (no LibTorch): the parser is fuzzed (tests/fuzz/).
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run/episode_stats.h"

namespace areq {

// Sums of the learner's per-update statistics since the last row, and how many updates.
struct LearnerTally {
  double loss = 0, td_error_abs = 0, q_taken_mean = 0, target_mean = 0, grad_norm = 0;
  int64_t count = 0;
};

struct TrainerState {
  int64_t t_env = 0, episodes = 0, rounds = 0;
  int64_t last_test_t = -1, last_log_t = 0, last_save_t = 0;
  int64_t skipped_updates = 0;  // updates dropped by nan_policy: skip_update
  double time_collect_s = 0, time_env_s = 0, time_update_s = 0, time_eval_s = 0;
  bool buffer_saved = false;
  std::array<uint64_t, 4> act_rng = {};
  std::vector<EpisodeStats> pending_episodes;  // since the last metrics row
  LearnerTally pending_learner;

  nlohmann::json to_json() const;
  // Parses and checks trainer_state.json text; a ConfigError naming `path` and the bad key.
  // Keys added after the first format (time_env_s, skipped_updates, pending_*) may be absent.
  static TrainerState parse(const std::string& text, const std::string& path);
};

}  // namespace areq
