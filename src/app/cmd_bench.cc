// `areq bench`: benchmarks. `bench env` measures env-step throughput (see bench/env_bench.h);
// `bench learner` (LibTorch builds only) measures learner updates (bench/learner_bench.h),
// `bench checkpoint` checkpoint sizes and save/load times (bench/checkpoint_bench.h).
#include <iostream>
#include <memory>

#include "app/commands.h"
#include "bench/env_bench.h"
#ifdef AREQ_WITH_TORCH
#include "bench/checkpoint_bench.h"
#include "bench/learner_bench.h"
#endif

namespace areq {

Command add_bench_command(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks (env, learner)");
  bench->require_subcommand(1);
  auto opt = std::make_shared<EnvBenchOptions>();
  CLI::App* env = bench->add_subcommand("env", "Env-step throughput, fast path vs naive reference");
  env->add_option("--scenario", opt->scenarios, "Scenario names or YAML files (repeatable)")
      ->capture_default_str();
  env->add_option("--set", opt->overrides, "Override a scenario key: key=value (repeatable)");
  env->add_option("--threads", opt->threads, "Worker threads (repeatable, e.g. --threads 1 2)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  env->add_option("--envs", opt->envs, "Envs in the pool")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 20));
  env->add_option("--seconds", opt->seconds, "Measuring time per configuration")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 3600.0));
  env->add_option("--seed", opt->seed, "Base seed")->capture_default_str();
  env->add_flag("!--no-naive", opt->naive, "Skip the naive reference");
#ifdef AREQ_WITH_TORCH
  auto lopt = std::make_shared<LearnerBenchOptions>();
  CLI::App* learner = bench->add_subcommand(
      "learner", "ms per update vs the per-step loop and the pymarl-style QMIX update");
  learner->add_option("--config", lopt->configs, "Presets or YAML files (repeatable)")
      ->capture_default_str();
  learner->add_option("--scenario", lopt->scenario, "Scenario (overrides the presets')");
  learner->add_option("--set", lopt->overrides, "Override a key: key=value (repeatable)");
  learner->add_option("--agents", lopt->agents, "Number of agents (env.n_agents)")
      ->check(CLI::Range(1, 4096));
  learner->add_option("--iters", lopt->iters, "Timed updates (median reported)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  learner->add_option("--warmup", lopt->warmup, "Untimed updates first")->capture_default_str();
  learner->add_flag("!--no-naive", lopt->naive, "Skip the per-step-loop update");
  learner->add_flag("!--no-pymarl", lopt->pymarl, "Skip the pymarl-style QMIX update");
  learner->add_option("--profile", lopt->profile, "Write a Chrome trace of one update here");
  learner
      ->add_option("--buffer", lopt->buffer,
                   "Sample the batch from this buffer.bin (a checkpoint's replay buffer)")
      ->check(CLI::ExistingFile);
  learner
      ->add_option("--device", lopt->device,
                   "cpu or cuda: where the updates and the SGEMM run (default cpu, whatever "
                   "the configs' device)")
      ->check(CLI::IsMember({"cpu", "cuda"}));
  auto copt = std::make_shared<CheckpointBenchOptions>();
  CLI::App* ckpt = bench->add_subcommand(
      "checkpoint", "Checkpoint sizes and save/load times (networks; buffer.bin of N episodes)");
  ckpt->add_option("--config", copt->config, "Preset or YAML file")->capture_default_str();
  ckpt->add_option("--scenario", copt->scenario, "Scenario (overrides the preset's)");
  ckpt->add_option("--set", copt->overrides, "Override a key: key=value (repeatable)");
  ckpt->add_option("--episodes", copt->episodes, "Episodes in the buffer (repeatable)")
      ->capture_default_str();
  ckpt->add_option("--dir", copt->dir, "Folder for the files (default: the system's temp)");
  return [opt, lopt, copt, env, learner] {
    if (env->parsed()) return run_env_bench(*opt, std::cout);
    if (learner->parsed()) return run_learner_bench(*lopt, std::cout);
    return run_checkpoint_bench(*copt, std::cout);
  };
#else
  return [opt] { return run_env_bench(*opt, std::cout); };
#endif
}

}  // namespace areq
