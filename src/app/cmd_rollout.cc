// `areq rollout`: random-policy GAP episodes, written as episode records (DESIGN §2) and
// optionally rendered as ASCII frames. Episode i uses seed derive_seed(seed, 0, i), the same
// episode that env 0 of an EnvPool with that seed plays as its i-th episode.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/commands.h"
#include "common/stop_signal.h"
#include "config/scenario_loader.h"
#include "env/episode_record.h"
#include "env/gap_env.h"

namespace areq {

namespace {

struct RolloutOptions {
  std::string scenario = "default";
  std::vector<std::string> overrides;
  int episodes = 1;
  uint64_t seed = 0;
  std::string out;
  bool render = false;
};

// The random policy's own stream, apart from the episode seeds.
constexpr uint64_t kPolicyStream = 0x706f6c696379ULL;  // "policy"

int run_rollout(const RolloutOptions& opt) {
  const ScenarioConfig config = load_scenario(opt.scenario, opt.overrides);
  GapEnv env(config);
  std::unique_ptr<JsonlWriter> writer;
  if (!opt.out.empty()) writer = std::make_unique<JsonlWriter>(opt.out);
  std::vector<int32_t> actions(static_cast<size_t>(config.n_agents));
  install_stop_handlers();
  for (int e = 0; e < opt.episodes; ++e) {
    throw_if_stop_requested("after " + std::to_string(e) + " of " + std::to_string(opt.episodes) +
                            " episodes" + (writer ? "; " + opt.out + " not written" : ""));
    env.reset(derive_seed(opt.seed, 0, static_cast<uint64_t>(e)));
    Rng policy(derive_seed(opt.seed, kPolicyStream, static_cast<uint64_t>(e)));
    EpisodeRecorder recorder;
    recorder.start(env);
    if (opt.render) std::cout << "episode " << e << " t=0\n" << render_ascii(env) << "\n";
    double episode_return = 0.0;
    int collisions = 0;
    StepResult r;
    while (!env.done()) {
      for (auto& a : actions) a = static_cast<int32_t>(policy.below(kNumActions));
      r = env.step(actions.data());
      recorder.add_step(env, r);
      episode_return += r.reward;
      collisions += r.collisions;
      if (opt.render) {
        std::cout << "episode " << e << " t=" << env.t() << " reward=" << r.reward
                  << " collected=" << r.goals_collected << " collisions=" << r.collisions << "\n"
                  << render_ascii(env) << "\n";
      }
    }
    if (writer) writer->write_line(to_json_line(recorder.record()));
    nlohmann::json summary = {{"episode", e},
                              {"seed", env.episode_seed()},
                              {"steps", env.t()},
                              {"goals_found", config.n_goals - env.goals_remaining()},
                              {"success", env.goals_remaining() == 0},
                              {"collisions", collisions},
                              {"return", episode_return}};
    std::cout << summary.dump() << "\n";
  }
  if (writer) writer->close();
  return 0;
}

}  // namespace

Command add_rollout_command(CLI::App& app) {
  auto opt = std::make_shared<RolloutOptions>();
  CLI::App* sub = app.add_subcommand("rollout", "Play random-policy episodes and record them");
  sub->add_option("--scenario", opt->scenario, "Scenario name (configs/scenarios/) or YAML file")
      ->capture_default_str();
  sub->add_option("--set", opt->overrides, "Override a scenario key: key=value (repeatable)");
  sub->add_option("--episodes", opt->episodes, "Number of episodes")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000000));
  sub->add_option("--seed", opt->seed, "Base seed")->capture_default_str();
  sub->add_option("--out", opt->out, "Write episode records to this .jsonl file");
  sub->add_flag("--render", opt->render, "Print the grid after every step");
  return [opt] { return run_rollout(*opt); };
}

}  // namespace areq
