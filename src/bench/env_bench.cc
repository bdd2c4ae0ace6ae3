// `areq bench env`: EnvPool throughput against the naive reference (see env_bench.h).
// Both paths play the same episodes (same seeds, same pre-drawn random actions, next-step
// auto-reset), over the same number of worker threads; only the observation/state code differs
// (and the naive reset skips the BFS fields it does not use).
#include "bench/env_bench.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "bench/naive_observation.h"
#include "config/scenario_loader.h"
#include "env/env_pool.h"

namespace areq {

namespace {

using Clock = std::chrono::steady_clock;

// A table of random joint actions, cycled through, so that drawing actions is not timed.
struct ActionTable {
  ActionTable(int rows, size_t row_size, uint64_t seed) : row_size(row_size) {
    Rng rng(seed);
    data.resize(static_cast<size_t>(rows) * row_size);
    for (auto& a : data) a = static_cast<int32_t>(rng.below(kNumActions));
    this->rows = rows;
  }
  const int32_t* row(long i) const { return data.data() + (i % rows) * row_size; }
  std::vector<int32_t> data;
  int rows = 0;
  size_t row_size;
};

struct Throughput {
  double seconds = 0;
  long transitions = 0;  // env steps that moved agents
  long resets = 0;
};

// Runs `call(step_index)` (one pool-wide step) until `seconds` have passed after a short warm-up;
// `call` returns the number of resets it did.
template <typename StepFn>
Throughput measure(double seconds, int num_envs, StepFn call) {
  long i = 0;
  const auto warm_end = Clock::now() + std::chrono::duration<double>(std::min(0.2, seconds / 4));
  while (Clock::now() < warm_end) call(i++);
  Throughput t;
  const auto start = Clock::now();
  long calls = 0;
  do {
    const long resets = call(i++);
    t.resets += resets;
    t.transitions += num_envs - resets;
    ++calls;
  } while (std::chrono::duration<double>(Clock::now() - start).count() < seconds);
  t.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return t;
}

// The naive reference pool: the same envs and auto-reset rule as EnvPool, with
// write_observations_naive in place of GapEnv::write_observations.
class NaivePool {
 public:
  NaivePool(const ScenarioConfig& config, int num_envs, int num_threads, uint64_t seed)
      : seed_(seed), workers_(num_threads) {
    for (int j = 0; j < num_envs; ++j) {
      envs_.push_back(std::make_unique<GapEnv>(config));
      envs_.back()->set_compute_distance_fields(false);
      buffers_.push_back(std::make_unique<ObsBuffers>(envs_.back()->spec()));
    }
    episode_.assign(static_cast<size_t>(num_envs), 0);
    resets_.assign(static_cast<size_t>(num_envs), 0);
  }
  void reset() {
    for (int j = 0; j < static_cast<int>(envs_.size()); ++j) reset_env(j);
  }
  long step(const int32_t* actions) {
    const int n = envs_.front()->spec().n_agents;
    workers_.parallel_for(static_cast<int>(envs_.size()), [&](int begin, int end) {
      for (int j = begin; j < end; ++j) {
        resets_[j] = envs_[j]->done();
        if (envs_[j]->done()) {
          reset_env(j);
        } else {
          envs_[j]->step(actions + static_cast<size_t>(j) * n);
          write_observations_naive(*envs_[j], buffers_[j]->view());
        }
      }
    });
    long resets = 0;
    for (auto r : resets_) resets += r;
    return resets;
  }

 private:
  void reset_env(int j) {
    envs_[j]->reset(derive_seed(seed_, static_cast<uint64_t>(j), episode_[j]++));
    write_observations_naive(*envs_[j], buffers_[j]->view());
  }
  uint64_t seed_;
  WorkerPool workers_;
  std::vector<std::unique_ptr<GapEnv>> envs_;
  std::vector<std::unique_ptr<ObsBuffers>> buffers_;
  std::vector<uint64_t> episode_;
  std::vector<uint8_t> resets_;
};

nlohmann::json line(const std::string& impl, const ScenarioConfig& config, int threads, int envs,
                    const Throughput& t) {
  const double env_steps = t.transitions / t.seconds;
  return {{"bench", "env"},
          {"impl", impl},
          {"scenario", config.name},
          {"threads", threads},
          {"envs", envs},
          {"n_agents", config.n_agents},
          {"n_goals", config.n_goals},
          {"hardware_threads", std::thread::hardware_concurrency()},
          {"seconds", t.seconds},
          {"env_steps_per_s", env_steps},
          {"agent_steps_per_s", env_steps * config.n_agents},
          {"resets_per_s", t.resets / t.seconds}};
}

}  // namespace

int run_env_bench(const EnvBenchOptions& opt, std::ostream& out) {
  for (const std::string& name : opt.scenarios) {
    const ScenarioConfig config = load_scenario(name, opt.overrides);
    const ActionTable table(257, static_cast<size_t>(opt.envs) * config.n_agents, opt.seed + 1);
    for (int threads : opt.threads) {
      double naive_rate = 0.0;
      if (opt.naive) {
        // The naive path is slow (one A* per agent-goal pair per step): it runs fewer envs, which
        // changes nothing per env step, so that one pool-wide step stays short.
        const int naive_envs = std::min(opt.envs, 4 * threads);
        NaivePool naive(config, naive_envs, threads, opt.seed);
        naive.reset();
        const Throughput t =
            measure(opt.seconds, naive_envs, [&](long i) { return naive.step(table.row(i)); });
        naive_rate = t.transitions / t.seconds;
        out << line("naive", config, threads, naive_envs, t).dump() << std::endl;
      }
      EnvPool pool(config, opt.envs, threads, opt.seed);
      pool.reset();
      const auto& first = pool.buffers().is_first;
      const Throughput t = measure(opt.seconds, opt.envs, [&](long i) {
        pool.step(table.row(i));
        long resets = 0;
        for (auto f : first) resets += f;
        return resets;
      });
      nlohmann::json fast = line("fast", config, threads, opt.envs, t);
      if (opt.naive && naive_rate > 0)
        fast["speedup_vs_naive"] = (t.transitions / t.seconds) / naive_rate;
      out << fast.dump() << std::endl;
    }
  }
  return 0;
}

}  // namespace areq
