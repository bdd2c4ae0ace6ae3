// Run configs (config/run_config.h; DESIGN §4-5; STYLE 4): every preset loads with the values
// its YAML documents, the layers default <- scenario <- preset <- --set apply in that order,
// unknown keys and impossible values are errors naming the key (and the file), and a resolved
// config survives run_config_to_yaml -> load_resolved_config unchanged.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "config/run_config.h"

namespace areq {
namespace {

namespace fs = std::filesystem;

::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

// The message of the ConfigError that loading `request` throws ("" and a failure when none).
std::string load_error(const ConfigRequest& request) {
  try {
    load_run_config(request);
  } catch (const ConfigError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw something other than ConfigError: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no ConfigError thrown";
  return "";
}

std::string set_error(const std::string& preset, const std::vector<std::string>& overrides) {
  ConfigRequest r;
  r.preset = preset;
  r.overrides = overrides;
  return load_error(r);
}

// Writes `text` to a YAML file unique to the running test and returns its path.
std::string write_yaml(const std::string& text) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string path =
      ::testing::TempDir() + "areq_" + info->test_suite_name() + "_" + info->name() + ".yaml";
  std::ofstream(path) << text;
  return path;
}

RunConfig load(const std::string& preset, const std::string& scenario = "",
               const std::vector<std::string>& overrides = {}) {
  ConfigRequest r;
  r.preset = preset;
  r.scenario = scenario;
  r.overrides = overrides;
  return load_run_config(r);
}

TEST(RunConfig, KnownPresetsAreThePapersRows) {
  EXPECT_EQ(known_presets(),
            (std::vector<std::string>{"areq", "areq_hints", "areq_hints_view", "areq_tdl",
                                      "areq_vdn", "areq_wo_atten", "areq_wo_re", "areq_wo_re_utd1",
                                      "areq_wo_sgeo", "qmix_rnn", "qplex", "vdn_rnn"}));
}

TEST(RunConfig, UnknownScenarioListsTheKnownOnes) {
  try {
    load("areq", "no_such_scenario");
    FAIL() << "an unknown scenario was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown scenario 'no_such_scenario': not a file, and not "
                                         "one of [default, huge, large, small]"),
              std::string::npos)
        << e.what();
  }
}

// A preset or scenario name longer than the file system allows gives the usual errors, naming
// it (std::filesystem's status() used to throw "File name too long" past the resolver).
TEST(RunConfig, OverlongNamesGiveTheUsualErrors) {
  const std::string too_long(300, 'p');
  EXPECT_TRUE(contains(set_error(too_long, {}), "unknown preset '" + too_long + "'"));
  EXPECT_TRUE(contains(set_error(too_long + ".yaml", {}),
                       "cannot open preset file '" + too_long + ".yaml'"));
  ConfigRequest r;
  r.preset = "areq";
  r.scenario = too_long;
  EXPECT_TRUE(contains(load_error(r), "unknown scenario '" + too_long + "'"));
}

// The values configs/<preset>.yaml documents (DESIGN §4, paper §6).
TEST(RunConfig, EveryPresetLoadsWithItsDocumentedValues) {
  struct Want {
    const char* name;
    const char* agent;
    int N, M;
    const char* mixer;
    std::vector<std::string> state_parts;
    int utd;
    bool id_and_last_action;
    const char* optimizer;
    int64_t t_max;
    double td_lambda = 0.0;
    double grad_norm_clip = 10.0;  // default.yaml's (pymarl's)
    const char* move_hints = "";   // env.move_hints_paths when the preset turns the hints on
  };
  const std::vector<std::string> both = {"geodesic", "map"};
  const std::vector<Want> wants = {
      {"areq", "attention", 4, 2, "qmix", both, 3, false, "adam", 1500000},
      {"areq_tdl", "attention", 4, 2, "qmix", both, 3, false, "adam", 1500000, 0.6, 5000.0},
      {"areq_hints", "attention", 4, 2, "qmix", both, 3, false, "adam", 1500000, 0.6, 5000.0,
       "map"},
      {"areq_hints_view", "attention", 4, 2, "qmix", both, 3, false, "adam", 1500000, 0.6, 5000.0,
       "view"},
      {"areq_wo_atten", "fc", 4, 2, "qmix", both, 3, false, "adam", 1500000},
      {"areq_wo_sgeo", "attention", 4, 2, "qmix", {"map"}, 3, false, "adam", 1500000},
      {"areq_wo_re", "attention", 1, 1, "qmix", both, 3, false, "adam", 1500000},
      {"areq_wo_re_utd1", "attention", 1, 1, "qmix", both, 1, false, "adam", 6000000},
      {"areq_vdn", "attention", 4, 2, "vdn", {}, 3, false, "adam", 1500000},
      {"qplex", "attention", 1, 1, "qplex", both, 3, false, "adam", 1500000},
      {"qmix_rnn", "rnn", 1, 1, "qmix", both, 3, true, "rmsprop", 1500000},
      {"vdn_rnn", "rnn", 1, 1, "vdn", {}, 3, true, "rmsprop", 1500000},
  };
  for (const Want& w : wants) {
    SCOPED_TRACE(w.name);
    const RunConfig c = load(w.name);
    EXPECT_EQ(c.name, w.name);
    EXPECT_EQ(c.agent, w.agent);
    EXPECT_EQ(c.ensemble_size, w.N);
    EXPECT_EQ(c.ensemble_subset, w.M);
    EXPECT_EQ(c.mixer, w.mixer);
    EXPECT_EQ(c.state_parts, w.state_parts);
    EXPECT_EQ(c.utd, w.utd);
    EXPECT_EQ(c.obs_agent_id, w.id_and_last_action);
    EXPECT_EQ(c.obs_last_action, w.id_and_last_action);
    EXPECT_EQ(c.optimizer, w.optimizer);
    EXPECT_EQ(c.t_max, w.t_max);
    EXPECT_DOUBLE_EQ(c.td_lambda, w.td_lambda);
    EXPECT_DOUBLE_EQ(c.grad_norm_clip, w.grad_norm_clip);
    EXPECT_EQ(c.env.goal_dist_move_hints, *w.move_hints != '\0');
    if (*w.move_hints) {
      EXPECT_EQ(c.env.move_hints_paths, w.move_hints);
    }
    // The rest of the observation is the paper's.
    EXPECT_FALSE(c.env.goal_dist_counts);
    EXPECT_FALSE(c.env.teammate_offsets);
    EXPECT_EQ(c.env.goal_dist_metric, "euclidean");
    // Defaults from default.yaml that no preset changes (DESIGN §4).
    EXPECT_DOUBLE_EQ(c.gamma, 0.99);
    EXPECT_DOUBLE_EQ(c.lr, 0.0005);
    EXPECT_EQ(c.target_update_interval, 200);
    EXPECT_EQ(c.batch_size, 32);
    EXPECT_EQ(c.buffer_size, 5000);
    EXPECT_EQ(c.batch_size_run, 8);
    EXPECT_EQ(c.scenario, "default");
    EXPECT_EQ(c.env.n_agents, 4);
  }
}

TEST(RunConfig, DefaultsAloneLoad) {
  const RunConfig c = load("");
  EXPECT_EQ(c.name, "default");
  EXPECT_EQ(c.agent, "attention");
  EXPECT_EQ(c.ensemble_size, 4);
  EXPECT_EQ(c.ensemble_subset, 2);
  EXPECT_EQ(c.mixer, "qmix");
  EXPECT_EQ(c.env.name, "default");
  EXPECT_EQ(c.env.n_agents, 4);
  EXPECT_EQ(c.env.n_goals, 10);
  EXPECT_DOUBLE_EQ(c.epsilon_start, 1.0);
  EXPECT_DOUBLE_EQ(c.epsilon_finish, 0.05);
  EXPECT_EQ(c.epsilon_anneal_time, 50000);
  EXPECT_EQ(c.test_interval, 10000);
  EXPECT_EQ(c.test_nepisode, 32);
  EXPECT_EQ(c.final_test_nepisode, 512);
}

TEST(RunConfig, LayersApplyDefaultThenScenarioThenPresetThenSet) {
  // Scenario layer: the request's scenario replaces default.yaml's.
  const RunConfig small = load("areq", "small");
  EXPECT_EQ(small.scenario, "small");
  EXPECT_EQ(small.env.name, "small");
  EXPECT_EQ(small.env.n_agents, 2);
  EXPECT_EQ(small.env.n_goals, 4);
  EXPECT_EQ(load("areq", "", {"scenario=large"}).env.n_agents, 8);

  // --set over the preset (utd 3) and over the scenario (small: 4 goals).
  const RunConfig set = load("areq", "small", {"utd=5", "env.n_goals=6", "seed=9"});
  EXPECT_EQ(set.utd, 5);
  EXPECT_EQ(set.env.n_goals, 6);
  EXPECT_EQ(set.env.n_agents, 2);
  EXPECT_EQ(set.seed, 9u);
  EXPECT_EQ(set.ensemble_size, 4);  // untouched preset value

  // A preset file with its own scenario and env: section.
  const std::string preset =
      write_yaml("name: mine\nscenario: large\nutd: 2\nenv: {n_goals: 7, episode_limit: 30}\n");
  const RunConfig p = load(preset);
  EXPECT_EQ(p.name, "mine");
  EXPECT_EQ(p.utd, 2);
  EXPECT_EQ(p.env.name, "large");
  EXPECT_EQ(p.env.n_agents, 8);  // from the scenario file
  EXPECT_EQ(p.env.n_goals, 7);   // the preset's env: over the scenario file
  EXPECT_EQ(p.env.episode_limit, 30);
  EXPECT_EQ(p.agent, "attention");  // default.yaml
  // The request's scenario over the preset's; --set over everything.
  const RunConfig q = load(preset, "small", {"utd=4", "env.n_goals=6"});
  EXPECT_EQ(q.env.name, "small");
  EXPECT_EQ(q.env.n_agents, 2);
  EXPECT_EQ(q.env.n_goals, 6);
  EXPECT_EQ(q.env.episode_limit, 30);
  EXPECT_EQ(q.utd, 4);
}

TEST(RunConfig, UnknownKeysNameTheKeyAndTheFile) {
  const std::string preset = write_yaml("name: typo\nensembel_size: 3\n");
  std::string msg = load_error(ConfigRequest{preset, "", {}});
  EXPECT_TRUE(contains(msg, "ensembel_size"));
  EXPECT_TRUE(contains(msg, preset));

  msg = set_error("areq", {"ensemble_sise=3"});
  EXPECT_TRUE(contains(msg, "ensemble_sise"));
  EXPECT_TRUE(contains(msg, "--set"));

  msg = set_error("areq", {"env.n_gaols=3"});
  EXPECT_TRUE(contains(msg, "n_gaols"));

  const std::string env_preset = write_yaml("env: {bogus_key: 1}\n");
  msg = load_error(ConfigRequest{env_preset, "", {}});
  EXPECT_TRUE(contains(msg, "bogus_key"));
  EXPECT_TRUE(contains(msg, env_preset));

  msg = load_error(ConfigRequest{"no_such_preset", "", {}});
  EXPECT_TRUE(contains(msg, "no_such_preset"));
  EXPECT_TRUE(contains(msg, "areq"));  // the known presets are listed
}

TEST(RunConfig, BadValuesNameTheKey) {
  std::string msg = set_error("areq", {"ensemble_subset=5"});  // N = 4
  EXPECT_TRUE(contains(msg, "ensemble_subset"));
  EXPECT_TRUE(contains(msg, "5"));
  msg = set_error("areq", {"mixer=foo"});
  EXPECT_TRUE(contains(msg, "mixer"));
  EXPECT_TRUE(contains(msg, "foo"));
  msg = set_error("areq", {"gamma=2"});
  EXPECT_TRUE(contains(msg, "gamma"));
  msg = set_error("areq", {"td_lambda=1.5"});
  EXPECT_TRUE(contains(msg, "td_lambda"));
  EXPECT_TRUE(contains(msg, "1.5"));
  msg = set_error("qmix_rnn", {"agent_map_goals=true"});  // the rnn agent has no local-map CNN
  EXPECT_TRUE(contains(msg, "agent_map_goals"));
  EXPECT_TRUE(contains(msg, "rnn"));
  msg = set_error("areq", {"agent=transformer"});
  EXPECT_TRUE(contains(msg, "agent"));
  msg = set_error("areq", {"state_parts=[]"});  // qmix needs a state
  EXPECT_TRUE(contains(msg, "state_parts"));
  msg = set_error("areq", {"batch_size=64", "buffer_size=32"});
  EXPECT_TRUE(contains(msg, "batch_size"));
  msg = set_error("areq", {"utd=three"});
  EXPECT_TRUE(contains(msg, "utd"));
  msg = set_error("areq", {"final_test_nepisode=-3"});
  EXPECT_TRUE(contains(msg, "final_test_nepisode"));
  EXPECT_TRUE(contains(msg, "-3"));
  msg = set_error("areq", {"blas_threads=-1"});
  EXPECT_TRUE(contains(msg, "blas_threads"));
  // No test episodes would log a success rate of 0 that was never measured.
  msg = set_error("areq", {"test_nepisode=0"});
  EXPECT_TRUE(contains(msg, "test_nepisode = 0 is invalid: expected an integer >= 1")) << msg;
  msg = set_error("areq", {"nan_policy=ignore"});
  EXPECT_TRUE(contains(msg, "nan_policy")) << msg;
  EXPECT_TRUE(contains(msg, "stop | skip_update")) << msg;
  msg = set_error("areq", {"keep_checkpoints=-1"});
  EXPECT_TRUE(contains(msg, "keep_checkpoints")) << msg;
  msg = set_error("areq", {"env.n_agents=0"});
  EXPECT_TRUE(contains(msg, "n_agents"));
  // inf reads as a number; it is no learning rate, epsilon or clip.
  for (const char* key : {"lr", "optim_eps", "grad_norm_clip"}) {
    msg = set_error("areq", {std::string(key) + "=inf"});
    EXPECT_TRUE(contains(msg, std::string(key) + " = inf is invalid: expected a positive finite"))
        << msg;
  }
  msg = set_error("qmix_rnn", {"optim_alpha=1.5"});
  EXPECT_TRUE(contains(msg, "optim_alpha = 1.500000 is invalid: expected a number in [0, 1)"))
      << msg;
  // A seed is a non-negative integer: " -1" (strtoull skips the space and wraps the sign) and
  // "-1" alike are refused, not read as 2^64 - 1.
  for (const char* seed : {"seed=' -1'", "seed=-1", "seed=' 7'"}) {
    msg = set_error("areq", {seed});
    EXPECT_TRUE(contains(msg, "expected a non-negative integer")) << seed << ": " << msg;
  }
  // The VDN mixer uses no state, so an empty state_parts is fine there.
  EXPECT_NO_THROW(load("areq_vdn"));
}

// --resume takes a new budget and the speed settings, nothing else.
TEST(RunConfig, ResumeOverridesChangeOnlyTheBudgetAndThreads) {
  RunConfig config = load("areq");
  apply_resume_overrides({"t_max=3000000", "blas_threads=1", "torch_threads=2", "env_threads=3",
                          "plot_curves=false", "device=cuda"},
                         config);
  EXPECT_EQ(config.device, "cuda");
  EXPECT_EQ(config.t_max, 3000000);
  EXPECT_EQ(config.blas_threads, 1);
  EXPECT_EQ(config.torch_threads, 2);
  EXPECT_EQ(config.env_threads, 3);
  EXPECT_FALSE(config.plot_curves);
  EXPECT_EQ(config.lr, load("areq").lr);
  EXPECT_EQ(config.seed, load("areq").seed);
  auto error = [&](const std::string& o) {
    RunConfig c = load("areq");
    try {
      apply_resume_overrides({o}, c);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string msg = error("lr=0.01");
  EXPECT_TRUE(contains(msg, "'lr' would change that run")) << msg;
  EXPECT_TRUE(contains(msg, "only --set t_max=N")) << msg;
  msg = error("t_max=-5");
  EXPECT_TRUE(contains(msg, "t_max")) << msg;
  EXPECT_TRUE(contains(msg, "-5")) << msg;
  msg = error("seed=3");
  EXPECT_TRUE(contains(msg, "'seed' would change that run")) << msg;
  msg = error("device=tpu");
  EXPECT_TRUE(contains(msg, "device = tpu is invalid: expected one of cpu | cuda")) << msg;
  msg = error("blas_threads=-1");
  EXPECT_TRUE(contains(msg, "blas_threads = -1")) << msg;
  msg = error("t_max=lots");
  EXPECT_TRUE(contains(msg, "t_max")) << msg;
  EXPECT_TRUE(contains(msg, "lots")) << msg;
}

void expect_same(const RunConfig& a, const RunConfig& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.scenario, b.scenario);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.device, b.device);
  EXPECT_EQ(a.agent, b.agent);
  EXPECT_EQ(a.embed_dim, b.embed_dim);
  EXPECT_EQ(a.ensemble_size, b.ensemble_size);
  EXPECT_EQ(a.ensemble_subset, b.ensemble_subset);
  EXPECT_EQ(a.rnn_hidden_dim, b.rnn_hidden_dim);
  EXPECT_EQ(a.obs_agent_id, b.obs_agent_id);
  EXPECT_EQ(a.obs_last_action, b.obs_last_action);
  EXPECT_EQ(a.agent_map_goals, b.agent_map_goals);
  EXPECT_EQ(a.mixer, b.mixer);
  EXPECT_EQ(a.state_parts, b.state_parts);
  EXPECT_EQ(a.mixing_embed_dim, b.mixing_embed_dim);
  EXPECT_EQ(a.hypernet_embed, b.hypernet_embed);
  EXPECT_EQ(a.qplex_num_kernel, b.qplex_num_kernel);
  EXPECT_EQ(a.gamma, b.gamma);
  EXPECT_EQ(a.optimizer, b.optimizer);
  EXPECT_EQ(a.lr, b.lr);
  EXPECT_EQ(a.optim_alpha, b.optim_alpha);
  EXPECT_EQ(a.optim_eps, b.optim_eps);
  EXPECT_EQ(a.grad_norm_clip, b.grad_norm_clip);
  EXPECT_EQ(a.target_update_interval, b.target_update_interval);
  EXPECT_EQ(a.double_q, b.double_q);
  EXPECT_EQ(a.td_lambda, b.td_lambda);
  EXPECT_EQ(a.buffer_size, b.buffer_size);
  EXPECT_EQ(a.batch_size, b.batch_size);
  EXPECT_EQ(a.batch_size_run, b.batch_size_run);
  EXPECT_EQ(a.utd, b.utd);
  EXPECT_EQ(a.t_max, b.t_max);
  EXPECT_EQ(a.epsilon_start, b.epsilon_start);
  EXPECT_EQ(a.epsilon_finish, b.epsilon_finish);
  EXPECT_EQ(a.epsilon_anneal_time, b.epsilon_anneal_time);
  EXPECT_EQ(a.test_interval, b.test_interval);
  EXPECT_EQ(a.test_nepisode, b.test_nepisode);
  EXPECT_EQ(a.final_test_nepisode, b.final_test_nepisode);
  EXPECT_EQ(a.log_interval, b.log_interval);
  EXPECT_EQ(a.save_interval, b.save_interval);
  EXPECT_EQ(a.save_buffer, b.save_buffer);
  EXPECT_EQ(a.results_dir, b.results_dir);
  EXPECT_EQ(a.torch_threads, b.torch_threads);
  EXPECT_EQ(a.blas_threads, b.blas_threads);
  EXPECT_EQ(a.env_threads, b.env_threads);
  const ScenarioConfig &x = a.env, &y = b.env;
  EXPECT_EQ(x.name, y.name);
  EXPECT_EQ(x.n_agents, y.n_agents);
  EXPECT_EQ(x.n_goals, y.n_goals);
  EXPECT_EQ(x.maze.size_min, y.maze.size_min);
  EXPECT_EQ(x.maze.size_max, y.maze.size_max);
  EXPECT_EQ(x.maze.density_min, y.maze.density_min);
  EXPECT_EQ(x.maze.density_max, y.maze.density_max);
  EXPECT_EQ(x.maze.wall_components_min, y.maze.wall_components_min);
  EXPECT_EQ(x.maze.wall_components_max, y.maze.wall_components_max);
  EXPECT_EQ(x.maze.go_straight, y.maze.go_straight);
  EXPECT_EQ(x.map_file, y.map_file);
  EXPECT_EQ(x.fov, y.fov);
  EXPECT_EQ(x.max_local_goals, y.max_local_goals);
  EXPECT_EQ(x.episode_limit, y.episode_limit);
  EXPECT_EQ(x.reward_step, y.reward_step);
  EXPECT_EQ(x.reward_goal, y.reward_goal);
  EXPECT_EQ(x.reward_collision, y.reward_collision);
  EXPECT_EQ(x.max_map_attempts, y.max_map_attempts);
}

// Doubles that need all 17 significant digits and every kind of value survive the round trip.
TEST(RunConfig, ResolvedYamlRoundTripIsExact) {
  for (const std::string preset : {"areq", "vdn_rnn", "areq_wo_sgeo", "qplex"}) {
    SCOPED_TRACE(preset);
    std::vector<std::string> overrides = {"lr=0.00012345678901234567",
                                          "gamma=0.98765432109876543",
                                          "seed=18446744073709551615",
                                          "env.n_goals=6",
                                          "env.density=[0.1, 0.35]",
                                          "double_q=true",
                                          "td_lambda=0.6",
                                          "results_dir=some dir/x",
                                          "t_max=123456789012"};
    if (preset != "vdn_rnn") overrides.push_back("agent_map_goals=true");  // needs a CNN agent
    const RunConfig c = load(preset, "small", overrides);
    ASSERT_EQ(c.seed, 18446744073709551615ULL);
    const std::string text = run_config_to_yaml(c);
    const std::string path = ::testing::TempDir() + "areq_roundtrip_" + preset + ".yaml";
    std::ofstream(path) << text;
    const RunConfig back = load_resolved_config(path);
    expect_same(c, back);
    EXPECT_EQ(run_config_to_yaml(back), text);
    fs::remove(path);
  }
}

// A preset *name* must not be taken as a path when a file of that name exists in the working
// directory: the build folder holds the `areq` executable, and `cd build && ./areq train
// --config areq` once failed with yaml-cpp parsing the binary. Only names containing '/' or
// ending in .yaml/.yml are paths (is_config_path).
TEST(RunConfig, PresetNameIsNotShadowedByAFileInTheWorkingDirectory) {
  const fs::path dir = fs::path(::testing::TempDir()) / "areq_preset_shadow";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "areq") << "#!/bin/sh\necho \"\\q\"\n";  // not a config
  const fs::path old = fs::current_path();
  fs::current_path(dir);
  std::string error;
  RunConfig c;
  try {
    c = load("areq", "small");
  } catch (const std::exception& e) {
    error = e.what();
  }
  fs::current_path(old);
  fs::remove_all(dir);
  EXPECT_EQ(error, "");
  EXPECT_EQ(c.name, "areq");
  EXPECT_EQ(c.ensemble_size, 4);
}

// config.yaml shows the values people typed, not their 17-digit expansions.
TEST(RunConfig, ResolvedYamlWritesDoublesReadably) {
  const std::string text = run_config_to_yaml(load("areq_tdl", "small"));
  EXPECT_TRUE(contains(text, "gamma: 0.99\n"));
  EXPECT_TRUE(contains(text, "lr: 0.0005\n"));
  EXPECT_TRUE(contains(text, "td_lambda: 0.6\n"));
  EXPECT_TRUE(contains(text, "optim_eps: 1.0e-05\n"));
  EXPECT_TRUE(contains(text, "epsilon_finish: 0.05\n"));
}

// A run folder from before a key existed (here td_lambda and double_q are taken out of its config)
// loads with default.yaml's values for the missing keys, and the caller learns which they were.
TEST(RunConfig, ResolvedConfigFromAnOlderBuildTakesMissingKeysFromDefaults) {
  const RunConfig c = load("areq", "small", {"lr=0.001", "seed=7"});
  std::string text = run_config_to_yaml(c);
  for (const std::string key : {"td_lambda: ", "double_q: "}) {
    const size_t at = text.find("\n" + key);
    ASSERT_NE(at, std::string::npos) << key;
    text.erase(at + 1, text.find('\n', at + 1) - at);
  }
  ASSERT_FALSE(contains(text, "td_lambda"));
  const std::string path = write_yaml(text);
  std::vector<std::string> defaulted;
  const RunConfig back = load_resolved_config(path, &defaulted);
  EXPECT_EQ(defaulted, (std::vector<std::string>{"double_q", "td_lambda"}));
  EXPECT_EQ(back.td_lambda, 0.0);  // default.yaml: td_lambda: 0.0
  EXPECT_FALSE(back.double_q);     // default.yaml: double_q: false
  EXPECT_EQ(back.lr, 0.001);       // the file's own values stay
  EXPECT_EQ(back.seed, 7u);
  EXPECT_EQ(back.ensemble_size, 4);
  // A complete file reports nothing.
  std::vector<std::string> none;
  load_resolved_config(write_yaml(run_config_to_yaml(c)), &none);
  EXPECT_TRUE(none.empty());
}

TEST(RunConfig, ResolvedConfigRejectsUnknownKeys) {
  const RunConfig c = load("areq", "small");
  const std::string path = write_yaml(run_config_to_yaml(c) + "not_a_key: 1\n");
  try {
    load_resolved_config(path);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(contains(e.what(), "not_a_key"));
    EXPECT_TRUE(contains(e.what(), path));
  }
}

}  // namespace
}  // namespace areq
