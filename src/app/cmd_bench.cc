// `areq bench`: benchmarks. `bench env` measures env-step throughput (see bench/env_bench.h).
#include <iostream>
#include <memory>

#include "app/commands.h"
#include "bench/env_bench.h"

namespace areq {

Command add_bench_command(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks (env)");
  bench->require_subcommand(1);
  auto opt = std::make_shared<EnvBenchOptions>();
  CLI::App* env = bench->add_subcommand("env", "Env-step throughput, fast path vs naive reference");
  env->add_option("--scenario", opt->scenarios, "Scenario names or YAML files (repeatable)")
      ->capture_default_str();
  env->add_option("--set", opt->overrides, "Override a scenario key: key=value (repeatable)");
  env->add_option("--threads", opt->threads, "Worker threads (repeatable, e.g. --threads 1 2)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  env->add_option("--envs", opt->envs, "Envs in the pool")->capture_default_str()->check(
      CLI::Range(1, 1 << 20));
  env->add_option("--seconds", opt->seconds, "Measuring time per configuration")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 3600.0));
  env->add_option("--seed", opt->seed, "Base seed")->capture_default_str();
  env->add_flag("!--no-naive", opt->naive, "Skip the naive reference");
  return [opt] { return run_env_bench(*opt, std::cout); };
}

}  // namespace areq
