// `areq bench checkpoint` (DESIGN §8).
#include "bench/checkpoint_bench.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "config/run_config.h"
#include "run/episode_runner.h"
#include "run/trainer.h"

namespace areq {

namespace fs = std::filesystem;

namespace {

double seconds_of(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

uint64_t folder_bytes(const fs::path& dir) {
  uint64_t total = 0;
  for (const auto& e : fs::directory_iterator(dir)) total += fs::file_size(e.path());
  return total;
}

}  // namespace

int run_checkpoint_bench(const CheckpointBenchOptions& opt, std::ostream& out) {
  ConfigRequest request;
  request.preset = opt.config;
  request.scenario = opt.scenario;
  request.overrides = opt.overrides;
  const RunConfig config = load_run_config(request);
  for (int n : opt.episodes)
    if (n < 1 || n > config.buffer_size)
      throw ConfigError("--episodes " + std::to_string(n) +
                        " is invalid: expected an integer in [1, buffer_size = " +
                        std::to_string(config.buffer_size) + "]");
  const std::string threads = apply_thread_settings(config);
  const EnvSpec spec = make_spec(config.env);
  const fs::path dir =
      opt.dir.empty() ? fs::temp_directory_path() / "areq_bench_checkpoint" : fs::path(opt.dir);
  const bool made_dir = fs::create_directories(dir);
  QLearner learner(config, spec, run_device(config), config.seed);
  EpisodeBuffer buffer(spec, config.buffer_size);
  EpisodeRunner runner(config.env, 64, config.env_threads, train_seed(config));
  Rng rng(config.seed);
  int64_t steps = 0;
  const auto fill_to = [&](int n) {
    while (buffer.size() < n)
      for (const EpisodeStats& e : runner.run_round(learner, 1.0, rng, &buffer, nullptr))
        steps += e.length;
  };

  // The networks as a training run saves them: after one update, so that the optimizer holds
  // Adam's two moments per parameter (before any step it holds none, and the file is ~half).
  fill_to(opt.episodes.empty() ? 1 : opt.episodes.front());
  learner.train(buffer.sample(std::min<int64_t>(config.batch_size, buffer.size()), rng));
  const fs::path nets = dir / "networks";
  fs::remove_all(nets);
  const double nets_save_s = seconds_of([&] { learner.save(nets.string()); });
  const double nets_load_s = seconds_of([&] { learner.load(nets.string()); });
  const uint64_t nets_bytes = folder_bytes(nets);

  for (int n : opt.episodes) {
    fill_to(n);
    const fs::path path = dir / "buffer.bin";
    const double save_s = seconds_of([&] { buffer.save(path.string()); });
    const uint64_t bytes = fs::file_size(path);
    EpisodeBuffer loaded(spec, config.buffer_size);
    const double load_s = seconds_of([&] { loaded.load(path.string()); });
    const double raw_bytes =
        4.0 * config.buffer_size *
            ((spec.episode_limit + 1) *
                 (spec.n_agents *
                      (spec.local_map_size() + spec.local_goals_size() + spec.goal_dist_size()) +
                  spec.state_size()) +
             spec.episode_limit * 3.0) +
        8.0 * config.buffer_size *
            ((spec.episode_limit + 1) * spec.n_agents + spec.episode_limit * spec.n_agents);
    out << nlohmann::json({{"config", config.name},
                           {"scenario", config.env.name},
                           {"episodes", buffer.size()},
                           {"mean_episode_length", double(steps) / double(buffer.size())},
                           {"buffer_bytes", bytes},
                           {"buffer_save_s", save_s},
                           {"buffer_load_s", load_s},
                           {"ring_raw_bytes", raw_bytes},
                           {"networks_bytes", nets_bytes},
                           {"networks_save_s", nets_save_s},
                           {"networks_load_s", nets_load_s},
                           {"threads", threads}})
               .dump()
        << std::endl;
    fs::remove(path);
  }
  fs::remove_all(nets);
  if (made_dir) {
    // A folder the bench made goes again, unless something else was put in it meanwhile.
    std::error_code not_empty;
    fs::remove(dir, not_empty);
  }
  return 0;
}

}  // namespace areq
