// The reference solvers play the learners' test episodes (plan/test_episodes.h).
#include <gtest/gtest.h>

#include "env/env_pool.h"
#include "plan/test_episodes.h"

namespace areq {
namespace {

// The seeds of the first three test episodes of a seed-0 run on `default`, as written by the
// trainer's evaluation (LibTorch build) into the replays of a 20,000-step run on `default`
// (replays/test_20000.jsonl) and of a 500k-step AREQ run: the solvers must play exactly those
// episodes.
TEST(TestEpisodes, SeedsMatchTheTrainersRecordedTestEpisodes) {
  EXPECT_EQ(test_episode_seed(0, 0), 16245439745097579964ull);
  EXPECT_EQ(test_episode_seed(0, 1), 14782857884131314100ull);
  EXPECT_EQ(test_episode_seed(0, 2), 4326596882414267301ull);
}

// Test episode j is what env j of an EnvPool seeded with test_pool_seed plays first (how the
// trainer builds its test set, run/trainer.cc evaluate).
TEST(TestEpisodes, EpisodeJIsEnvJOfTheTestPool) {
  ScenarioConfig c;
  c.n_goals = 5;
  const uint64_t run_seed = 7;
  EnvPool pool(c, 4, 1, test_pool_seed(run_seed));
  pool.reset();
  GapEnv env(c);
  for (int j = 0; j < 4; ++j) {
    env.reset(test_episode_seed(run_seed, j));
    EXPECT_EQ(env.episode_seed(), pool.env(j).episode_seed()) << "env " << j;
    EXPECT_EQ(env.grid(), pool.env(j).grid()) << "env " << j;
    EXPECT_EQ(env.goal_cells(), pool.env(j).goal_cells()) << "env " << j;
    EXPECT_EQ(env.agent_cells(), pool.env(j).agent_cells()) << "env " << j;
  }
  EXPECT_NE(test_episode_seed(0, 0), test_episode_seed(1, 0));
}

}  // namespace
}  // namespace areq
