// Episode collection through the EnvPool (DESIGN §4).
#include "run/episode_runner.h"

#include <chrono>

#include <algorithm>

namespace areq {

RoundSummary RoundSummary::of(const std::vector<EpisodeStats>& eps) {
  RoundSummary s;
  s.episodes = static_cast<int>(eps.size());
  if (eps.empty()) return s;
  for (const auto& e : eps) {
    s.return_mean += e.episode_return;
    s.goals_found_mean += e.goals_found;
    s.success_rate += e.success ? 1.0 : 0.0;
    s.ep_length_mean += e.length;
    s.collisions_mean += e.collisions;
  }
  const double n = static_cast<double>(eps.size());
  s.return_mean /= n;
  s.goals_found_mean /= n;
  s.success_rate /= n;
  s.ep_length_mean /= n;
  s.collisions_mean /= n;
  return s;
}

double epsilon_at(int64_t t_env, double start, double finish, int64_t anneal_time) {
  if (anneal_time <= 0 || t_env >= anneal_time) return finish;
  return start + (finish - start) * static_cast<double>(t_env) / static_cast<double>(anneal_time);
}

EpisodeRunner::EpisodeRunner(const ScenarioConfig& scenario, int num_envs, int num_threads,
                             uint64_t seed)
    : pool_(scenario, num_envs, num_threads, seed) {}

std::vector<EpisodeStats> EpisodeRunner::run_round(QLearner& learner, double epsilon, Rng& rng,
                                                   EpisodeBuffer* buffer,
                                                   std::vector<EpisodeRecord>* records) {
  torch::NoGradGuard no_grad;
  const EnvSpec& spec = pool_.spec();
  const int B = pool_.num_envs(), n = spec.n_agents, A = spec.n_actions;
  const PoolBuffers& out = pool_.buffers();
  using Clock = std::chrono::steady_clock;
  auto env_start = Clock::now();
  pool_.reset();
  env_seconds_ += std::chrono::duration<double>(Clock::now() - env_start).count();

  std::vector<int64_t> slots(static_cast<size_t>(B), -1);
  std::vector<EpisodeRecorder> recorders(records ? static_cast<size_t>(B) : 0);
  auto view = [&](int j) {
    const size_t rows = static_cast<size_t>(j) * n;
    return StepView{out.local_map.data() + rows * spec.local_map_size(),
                    out.local_goals.data() + rows * spec.local_goals_size(),
                    out.local_goals_count.data() + rows,
                    out.goal_dist.data() + rows * spec.goal_dist_size(),
                    out.state.data() + static_cast<size_t>(j) * spec.state_size()};
  };
  for (int j = 0; j < B; ++j) {
    if (buffer) {
      slots[j] = buffer->reserve();
      buffer->write_obs(slots[j], 0, view(j));
    }
    if (records) recorders[j].start(pool_.env(j));
  }

  std::vector<EpisodeStats> stats(static_cast<size_t>(B));
  std::vector<uint8_t> active(static_cast<size_t>(B), 1);
  std::vector<int32_t> actions(static_cast<size_t>(B) * n, 0);
  torch::Tensor last_actions = torch::full({B, n}, -1, torch::kInt64);
  torch::Tensor h = learner.agent()->initial_hidden(static_cast<int64_t>(B) * n);
  int remaining = B;
  while (remaining > 0) {
    const ObsBatch obs =
        obs_from_pool(out, spec, last_actions, learner.features(), learner.device());
    const torch::Tensor q = learner.agent()->forward(obs, 1, h).mean(0);  // [B*n, A]
    const torch::Tensor greedy = q.argmax(-1).to(torch::kCPU, torch::kInt32).contiguous();
    torch::Tensor q_cpu;  // for the records: what each agent chose from
    if (records) q_cpu = q.to(torch::kCPU, torch::kFloat32).contiguous();
    const int32_t* g = greedy.data_ptr<int32_t>();
    for (int a = 0; a < B * n; ++a) {
      actions[a] = (epsilon > 0 && rng.uniform01() < epsilon)
                       ? static_cast<int32_t>(rng.below(static_cast<uint64_t>(A)))
                       : g[a];
    }
    env_start = Clock::now();
    pool_.step(actions.data(), active.data());
    env_seconds_ += std::chrono::duration<double>(Clock::now() - env_start).count();
    auto last = last_actions.accessor<int64_t, 2>();
    for (int j = 0; j < B; ++j) {
      if (!active[j]) continue;
      const GapEnv& env = pool_.env(j);
      const int t = env.t() - 1;  // the step just taken
      for (int i = 0; i < n; ++i) last[j][i] = actions[j * n + i];
      EpisodeStats& s = stats[j];
      s.episode_return += out.reward[j];
      s.collisions += out.collisions[j];
      s.goals_found += out.goals_collected[j];
      s.length = env.t();
      if (buffer) {
        buffer->write_step(slots[j], t, actions.data() + j * n, out.reward[j], out.terminated[j]);
        buffer->write_obs(slots[j], t + 1, view(j));
      }
      if (records) {
        StepResult r;
        r.reward = out.reward[j];
        r.terminated = out.terminated[j];
        recorders[j].add_step(env, r);
        recorders[j].set_last_q(q_cpu.data_ptr<float>() + static_cast<size_t>(j) * n * A, n, A);
      }
      if (out.terminated[j] || out.truncated[j]) {
        s.success = out.terminated[j] != 0;
        active[j] = 0;
        --remaining;
        if (buffer) buffer->commit(slots[j], env.t());
      }
    }
  }
  if (records)
    for (const auto& r : recorders) records->push_back(r.record());
  return stats;
}

}  // namespace areq
