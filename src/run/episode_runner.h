// Plays one episode in each env of an EnvPool with the learner's agents (DESIGN §4): ε-greedy
// over the ensemble mean while training, greedy (ε = 0) in evaluation. Training rounds write the
// episodes into the replay buffer step by step; any round can also record episode records.
#pragma once

#include <memory>
#include <vector>

#include "env/env_pool.h"
#include "env/episode_record.h"
#include "learn/episode_buffer.h"
#include "learn/q_learner.h"
#include "run/episode_stats.h"

namespace areq {

// Means over a set of episodes, as logged (DESIGN §4 metric names without prefix).
struct RoundSummary {
  int episodes = 0;
  double return_mean = 0, goals_found_mean = 0, success_rate = 0, ep_length_mean = 0,
         collisions_mean = 0;
  static RoundSummary of(const std::vector<EpisodeStats>& episodes);
};

class EpisodeRunner {
 public:
  EpisodeRunner(const ScenarioConfig& scenario, int num_envs, int num_threads, uint64_t seed);

  // One episode per env. Returns the per-episode stats in env order.
  std::vector<EpisodeStats> run_round(QLearner& learner, double epsilon, Rng& rng,
                                      EpisodeBuffer* buffer, std::vector<EpisodeRecord>* records);

  EnvPool& pool() { return pool_; }
  int num_envs() const { return pool_.num_envs(); }
  // Seconds spent inside the env pool (reset and step) over all rounds so far; the rest of a
  // round's time is acting (the agent network) and writing to the buffer.
  double env_seconds() const { return env_seconds_; }

 private:
  EnvPool pool_;
  double env_seconds_ = 0;
};

// Linear ε schedule: start -> finish over `anneal_time` env steps, then constant.
double epsilon_at(int64_t t_env, double start, double finish, int64_t anneal_time);

}  // namespace areq
