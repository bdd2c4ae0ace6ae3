// The episode runner (run/episode_runner.h; DESIGN §4): what a training round writes into the
// replay buffer is the episode the env played, step for step. Each buffered episode is checked
// against a fresh env that replays the round's episode record: the observations and the state
// at every step 0..L (the last one too, which a truncated episode's target bootstraps from), the
// actions, the rewards, `terminated` only on the step that collected the last goal, and `filled`
// on exactly the L real steps.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <string>
#include <vector>

#include "config/run_config.h"
#include "env/episode_record.h"
#include "env/gap_env.h"
#include "env/grid.h"
#include "learn/episode_buffer.h"
#include "learn/obs_tensors.h"
#include "learn/q_learner.h"
#include "run/episode_runner.h"

namespace areq {
namespace {

RunConfig small_config() {
  ConfigRequest r;
  r.preset = "areq";
  r.scenario = "small";
  // One goal, so that random teams finish some episodes and run out of steps in others.
  r.overrides = {"env.n_goals=1", "embed_dim=16", "rnn_hidden_dim=16", "mixing_embed_dim=8",
                 "hypernet_embed=16"};
  return load_run_config(r);
}

// The tensor `got` (one buffer row) holds exactly the values `want` (what the env wrote).
template <typename T>
void expect_row(const torch::Tensor& got, const std::vector<T>& want, const std::string& what) {
  const torch::Tensor g = got.contiguous().to(torch::kFloat64).flatten();
  ASSERT_EQ(g.numel(), static_cast<int64_t>(want.size())) << what;
  const double* p = g.data_ptr<double>();
  for (size_t k = 0; k < want.size(); ++k)
    ASSERT_EQ(p[k], static_cast<double>(want[k])) << what << ", element " << k;
}

TEST(EpisodeRunner, BufferHoldsEachEpisodeAsTheEnvPlayedIt) {
  const RunConfig config = small_config();
  const EnvSpec spec = make_spec(config.env);
  QLearner learner(config, spec, torch::kCPU, 0);
  constexpr int kEnvs = 4;
  EpisodeRunner runner(config.env, kEnvs, /*num_threads=*/2, /*seed=*/7);
  EpisodeBuffer buffer(spec, 64);
  Rng rng(3);
  int terminated_episodes = 0, truncated_episodes = 0;
  int64_t slot = 0;  // the ring hands out slots 0, 1, 2, ... in the order the envs reserve them
  for (int round = 0; round < 6; ++round) {
    std::vector<EpisodeRecord> records;
    const double epsilon = round % 2 == 0 ? 1.0 : 0.3;  // random, and mostly greedy
    const std::vector<EpisodeStats> stats =
        runner.run_round(learner, epsilon, rng, &buffer, &records);
    ASSERT_EQ(records.size(), static_cast<size_t>(kEnvs));
    for (int j = 0; j < kEnvs; ++j, ++slot) {
      const EpisodeRecord& rec = records[j];
      const int64_t L = static_cast<int64_t>(rec.steps.size());
      ASSERT_EQ(L, stats[j].length);
      const EpisodeBatch e = buffer.gather({slot});
      ASSERT_EQ(e.steps(), L) << "the batch is cut to the episode's length";

      GapEnv env(config.env);
      env.reset_to(grid_from_strings(rec.grid, "record"), rec.agents, rec.goals);
      ObsBuffers want(spec);
      auto expect_observation = [&](int64_t t) {
        env.write_observations(want.view());
        const std::string at = "round " + std::to_string(round) + " env " + std::to_string(j) +
                               " step " + std::to_string(t);
        expect_row(e.local_map[0][t], want.local_map, "local_map, " + at);
        expect_row(e.local_goals[0][t], want.local_goals, "local_goals, " + at);
        expect_row(e.goal_count[0][t], want.local_goals_count, "goal_count, " + at);
        expect_row(e.goal_dist[0][t], want.goal_dist, "goal_dist, " + at);
        expect_row(e.state[0][t], want.state, "state, " + at);
      };
      expect_observation(0);
      for (int64_t t = 0; t < L; ++t) {
        const std::vector<int32_t>& actions = rec.steps[t].actions;
        const StepResult r = env.step(actions.data());
        expect_row(e.actions[0][t], actions, "actions at step " + std::to_string(t));
        EXPECT_EQ(e.reward[0][t].item<float>(), static_cast<float>(r.reward)) << t;
        EXPECT_EQ(e.terminated[0][t].item<float>(), r.terminated ? 1.f : 0.f) << t;
        EXPECT_EQ(e.filled[0][t].item<float>(), 1.f) << t;
        expect_observation(t + 1);
      }
      ASSERT_TRUE(env.done());
      EXPECT_EQ(rec.terminated, stats[j].success);
      if (rec.terminated) {
        ++terminated_episodes;
      } else {
        ++truncated_episodes;
        EXPECT_EQ(L, spec.episode_limit);
      }
    }
  }
  EXPECT_EQ(buffer.size(), slot);
  // The rounds cover both endings.
  EXPECT_GT(terminated_episodes, 0);
  EXPECT_GT(truncated_episodes, 0);
}

// Each recorded step carries every agent's Q-values (the ensemble mean) that its action was
// chosen from: they match the agent network run over the whole buffered episode at once, and in
// a greedy round each agent's action is the argmax of its row.
TEST(EpisodeRunner, RecordsTheQValuesEachActionWasChosenFrom) {
  const RunConfig config = small_config();
  const EnvSpec spec = make_spec(config.env);
  QLearner learner(config, spec, torch::kCPU, 0);
  constexpr int kEnvs = 3;
  EpisodeRunner runner(config.env, kEnvs, /*num_threads=*/1, /*seed=*/11);
  EpisodeBuffer buffer(spec, 16);
  Rng rng(5);
  std::vector<EpisodeRecord> records;
  runner.run_round(learner, /*epsilon=*/0.0, rng, &buffer, &records);
  ASSERT_EQ(records.size(), static_cast<size_t>(kEnvs));
  const int n = spec.n_agents, A = spec.n_actions;
  torch::NoGradGuard no_grad;
  int checked = 0;
  for (int j = 0; j < kEnvs; ++j) {
    const EpisodeRecord& rec = records[j];
    const int64_t L = static_cast<int64_t>(rec.steps.size());
    const EpisodeBatch e = buffer.gather({j});
    const ObsBatch obs = obs_from_batch(e, learner.features());  // rows (L+1, 1, n)
    torch::Tensor h = learner.agent()->initial_hidden(n);
    const torch::Tensor q = learner.agent()->forward(obs, L + 1, h).mean(0);  // [(L+1)*n, A]
    for (int64_t t = 0; t < L; ++t) {
      ASSERT_EQ(rec.steps[t].q.size(), static_cast<size_t>(n)) << "step " << t;
      for (int i = 0; i < n; ++i) {
        const std::vector<double>& row = rec.steps[t].q[i];
        ASSERT_EQ(row.size(), static_cast<size_t>(A));
        for (int a = 0; a < A; ++a)
          EXPECT_NEAR(row[a], q[t * n + i][a].item<double>(), 1e-4)
              << "env " << j << " step " << t << " agent " << i << " action " << a;
        const int chosen = rec.steps[t].actions[i];
        for (int a = 0; a < A; ++a) EXPECT_GE(row[chosen], row[a]) << "step " << t;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace areq
