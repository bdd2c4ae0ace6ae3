// The training loop (run/trainer.h; DESIGN §4-5; STYLE 7): every preset loads and trains for a
// few hundred env steps on the `small` scenario, writing its run folder; a run resumed from a
// checkpoint continues every counter and ends exactly where the uninterrupted run ends; the
// newest checkpoint is found by number; a new run refuses a folder that holds a run.
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <torch/version.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/errors.h"
#include "common/files.h"
#include "common/stop_signal.h"
#include "config/run_config.h"
#include "run/metrics_log.h"
#include "run/trainer.h"

namespace areq {
namespace {

namespace fs = std::filesystem;

// A fresh folder unique to the running test (and parameter) and process, so that two test runs
// on one machine (two checkouts) never share one.
fs::path test_dir(const std::string& suffix = "") {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string("areq_") + info->test_suite_name() + "_" + info->name() + suffix +
                     "_" + std::to_string(getpid());
  std::replace(name.begin(), name.end(), '/', '_');
  const fs::path dir = fs::path(::testing::TempDir()) / name;
  fs::remove_all(dir);
  return dir;
}

RunConfig tiny_config(const std::string& preset, const std::vector<std::string>& extra) {
  ConfigRequest r;
  r.preset = preset;
  r.scenario = "small";
  r.overrides = {"batch_size=4", "buffer_size=16", "test_nepisode=2", "final_test_nepisode=0",
                 "torch_threads=1", "env_threads=1",
                 // fixed, so that two runs compared cell for cell never differ in OpenBLAS's
                 // thread count (blas_threads 0 adapts to the machine's load)
                 "blas_threads=1"};
  r.overrides.insert(r.overrides.end(), extra.begin(), extra.end());
  return load_run_config(r);
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
  double value(size_t row, const std::string& name) const {
    const std::string& s = rows.at(row).at(column(name));
    return s.empty() ? std::nan("") : std::stod(s);
  }
};

Csv read_csv(const fs::path& path) {
  Csv csv;
  std::ifstream in(path);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    if (first)
      csv.header = fields, first = false;
    else
      csv.rows.push_back(fields);
  }
  return csv;
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

std::vector<int64_t> checkpoint_steps(const fs::path& run_dir) {
  std::vector<int64_t> out;
  for (const auto& e : fs::directory_iterator(run_dir / "checkpoints"))
    out.push_back(std::stoll(e.path().filename().string()));
  std::sort(out.begin(), out.end());
  return out;
}

// ---- every preset trains ----

class PresetSmoke : public ::testing::TestWithParam<std::string> {};

TEST_P(PresetSmoke, LoadsAndTrainsAFewHundredSteps) {
  const fs::path dir = test_dir();
  const RunConfig config =
      tiny_config(GetParam(), {"t_max=300", "batch_size_run=4", "test_interval=150",
                               "log_interval=150", "save_interval=0"});
  Trainer trainer(config, dir.string(), /*resume=*/false, TrainerOptions{false});
  const RoundSummary last = trainer.run();
  EXPECT_EQ(last.episodes, 2);  // test_nepisode

  EXPECT_EQ(load_resolved_config((dir / "config.yaml").string()).name, GetParam());
  const Csv csv = read_csv(dir / "metrics.csv");
  ASSERT_EQ(csv.header, MetricsLog::default_columns());
  ASSERT_GE(csv.rows.size(), 2u);
  EXPECT_EQ(csv.value(0, "t_env"), 0.0);
  const size_t end = csv.rows.size() - 1;
  const double t_end = csv.value(end, "t_env");
  EXPECT_GE(t_end, 300.0);
  EXPECT_GT(csv.value(end, "updates"), 0.0);
  // The env's share of collection time is part of it.
  EXPECT_GT(csv.value(end, "time_env_s"), 0.0);
  EXPECT_LE(csv.value(end, "time_env_s"), csv.value(end, "time_collect_s"));
  bool loss_logged = false;
  for (size_t r = 0; r < csv.rows.size(); ++r) {
    const double loss = csv.value(r, "loss");
    if (std::isnan(loss)) continue;
    loss_logged = true;
    EXPECT_TRUE(std::isfinite(csv.value(r, "grad_norm"))) << "row " << r;
    EXPECT_GE(loss, 0.0) << "row " << r;
  }
  EXPECT_TRUE(loss_logged);
  // save_interval 0: only the final checkpoint.
  EXPECT_EQ(checkpoint_steps(dir), std::vector<int64_t>{static_cast<int64_t>(t_end)});
  const fs::path ckpt = dir / "checkpoints" / std::to_string(static_cast<int64_t>(t_end));
  for (const char* f : {"agent.pt", "target_agent.pt", "mixer.pt", "target_mixer.pt",
                        "optimizer.pt", "learner_state.pt", "trainer_state.json"})
    EXPECT_TRUE(fs::exists(ckpt / f)) << f;
  EXPECT_EQ(latest_checkpoint(dir.string()), ckpt.string());
  EXPECT_TRUE(fs::exists(dir / "replays" / ("test_" + std::to_string(int64_t(t_end)) + ".jsonl")));
  EXPECT_FALSE(fs::exists(dir / "final_eval.json"));  // final_test_nepisode=0
  // curves.png redrawn after the evaluations (plot_curves defaults to true): a PNG file.
  std::ifstream png(dir / "curves.png", std::ios::binary);
  char magic[4] = {};
  png.read(magic, 4);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  fs::remove_all(dir);
}

// final_eval.json is the final checkpoint's policy on the first final_test_nepisode test episodes:
// a learner loaded from that checkpoint and evaluated on as many episodes gives the same numbers,
// and those episodes begin with the test_nepisode ones that metrics.csv and replays/ hold.
TEST(FinalEvaluation, IsTheFinalPolicyOnTheFirstTestEpisodes) {
  const fs::path dir = test_dir();
  const RunConfig config =
      tiny_config("areq", {"t_max=300", "batch_size_run=4", "test_interval=150", "log_interval=150",
                           "save_interval=0", "final_test_nepisode=24", "plot_curves=false"});
  Trainer trainer(config, dir.string(), /*resume=*/false, TrainerOptions{false});
  const RoundSummary last = trainer.run();
  const nlohmann::json j = read_json(dir / "final_eval.json");
  const std::string ckpt = latest_checkpoint(dir.string());
  EXPECT_EQ(j.at("checkpoint").get<std::string>(), fs::path(ckpt).filename().string());
  EXPECT_EQ(j.at("t_env").get<int64_t>(), std::stoll(fs::path(ckpt).filename().string()));
  EXPECT_EQ(j.at("episodes").get<int>(), 24);

  QLearner learner(config, make_spec(config.env), torch::kCPU, 0);
  learner.load(ckpt);
  std::vector<EpisodeRecord> records;
  const RoundSummary again = evaluate(learner, config, 24, &records);
  EXPECT_EQ(j.at("test_success_rate").get<double>(), again.success_rate);
  EXPECT_EQ(j.at("test_goals_found_mean").get<double>(), again.goals_found_mean);
  EXPECT_EQ(j.at("test_return_mean").get<double>(), again.return_mean);
  EXPECT_EQ(j.at("test_ep_length_mean").get<double>(), again.ep_length_mean);
  EXPECT_EQ(j.at("test_collisions_mean").get<double>(), again.collisions_mean);
  ASSERT_EQ(records.size(), 24u);
  // The first 2 (test_nepisode) are the replayed episodes, with the same outcome as the last row.
  std::ifstream replay(dir / "replays" / ("test_" + fs::path(ckpt).filename().string() + ".jsonl"));
  std::string line;
  for (int e = 0; e < 2; ++e) {
    ASSERT_TRUE(std::getline(replay, line));
    EXPECT_EQ(nlohmann::json::parse(line).at("seed").get<uint64_t>(), records[e].seed) << e;
  }
  EXPECT_EQ(evaluate(learner, config, 2, nullptr).success_rate, last.success_rate);
  fs::remove_all(dir);
}

// device: cpu is the CPU; cuda is the first GPU, or, where this LibTorch has no CUDA or sees no
// GPU (CI), a ConfigError that says so before anything is written.
TEST(RunDevice, CudaWithoutAGpuIsAClearError) {
  RunConfig config = tiny_config("areq_vdn", {});
  EXPECT_EQ(run_device(config), torch::Device(torch::kCPU));
  config.device = "cuda";
  if (torch::cuda::is_available()) {
    EXPECT_EQ(run_device(config), torch::Device(torch::kCUDA));
    return;
  }
  try {
    run_device(config);
    FAIL() << "device cuda accepted without CUDA";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("device = cuda, but this LibTorch build has no CUDA"),
              std::string::npos)
        << e.what();
  }
  const fs::path dir = test_dir();
  EXPECT_THROW(Trainer(config, dir.string(), false, TrainerOptions{false}), ConfigError);
  EXPECT_FALSE(fs::exists(dir)) << "the failed start left a run folder";
}

// eval --epsilon: the test episodes with random actions mixed in. Greedy is epsilon 0; with
// epsilon 1 every action is drawn uniformly (each of the 5 actions ~1/5 of the agent-steps),
// reproducibly; a value outside [0, 1] is an error naming it.
TEST(Evaluation, EpsilonMixesInUniformRandomActionsReproducibly) {
  const RunConfig config = tiny_config("areq_vdn", {"embed_dim=16", "rnn_hidden_dim=16"});
  QLearner learner(config, make_spec(config.env), torch::kCPU, 0);
  auto flat_actions = [](const std::vector<EpisodeRecord>& records) {
    std::vector<int> out;
    for (const EpisodeRecord& r : records)
      for (const StepRecord& step : r.steps)
        out.insert(out.end(), step.actions.begin(), step.actions.end());
    return out;
  };
  auto actions = [&](double epsilon) {
    std::vector<EpisodeRecord> records;
    evaluate(learner, config, 16, &records, epsilon);
    return flat_actions(records);
  };
  std::vector<EpisodeRecord> default_records;
  evaluate(learner, config, 16, &default_records);
  const std::vector<int> greedy = actions(0.0), greedy_default = flat_actions(default_records);
  EXPECT_EQ(greedy, greedy_default);
  const std::vector<int> random = actions(1.0);
  EXPECT_EQ(random, actions(1.0));
  EXPECT_NE(random, greedy);
  ASSERT_GT(random.size(), 1000u);
  std::vector<int> counts(kNumActions, 0);
  for (int a : random) ++counts.at(static_cast<size_t>(a));
  for (int a = 0; a < kNumActions; ++a) {
    const double share = static_cast<double>(counts[a]) / random.size();
    EXPECT_NEAR(share, 0.2, 0.03) << "action " << a;
  }
  for (const double bad : {-0.1, 1.5}) {
    try {
      evaluate(learner, config, 2, nullptr, bad);
      FAIL() << bad << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("is invalid: expected a probability in [0, 1]"),
                std::string::npos)
          << e.what();
    }
  }
}

// Every preset in configs/ (run_config_test checks that the nine documented ones are there).
INSTANTIATE_TEST_SUITE_P(AllPresets, PresetSmoke, ::testing::ValuesIn(known_presets()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

// ---- schedule ----

// Linear from start to finish over anneal_time env steps, then constant (DESIGN §4):
// at 25,000 of 50,000 steps, 1 + (.05 - 1) / 2 = .525.
TEST(Schedule, EpsilonAnnealsLinearlyThenStays) {
  EXPECT_DOUBLE_EQ(epsilon_at(0, 1.0, 0.05, 50000), 1.0);
  EXPECT_DOUBLE_EQ(epsilon_at(25000, 1.0, 0.05, 50000), 0.525);
  EXPECT_DOUBLE_EQ(epsilon_at(50000, 1.0, 0.05, 50000), 0.05);
  EXPECT_DOUBLE_EQ(epsilon_at(900000, 1.0, 0.05, 50000), 0.05);
  EXPECT_DOUBLE_EQ(epsilon_at(10, 1.0, 0.05, 0), 0.05);
}

// Means over episodes: returns (-3, 5) -> 1, goals (1, 4) -> 2.5, one success of two -> .5.
TEST(Schedule, RoundSummaryAveragesEpisodes) {
  EpisodeStats a, b;
  a.episode_return = -3, a.goals_found = 1, a.success = false, a.length = 50, a.collisions = 2;
  b.episode_return = 5, b.goals_found = 4, b.success = true, b.length = 20, b.collisions = 0;
  const RoundSummary s = RoundSummary::of({a, b});
  EXPECT_EQ(s.episodes, 2);
  EXPECT_DOUBLE_EQ(s.return_mean, 1.0);
  EXPECT_DOUBLE_EQ(s.goals_found_mean, 2.5);
  EXPECT_DOUBLE_EQ(s.success_rate, 0.5);
  EXPECT_DOUBLE_EQ(s.ep_length_mean, 35.0);
  EXPECT_DOUBLE_EQ(s.collisions_mean, 1.0);
  EXPECT_EQ(RoundSummary::of({}).episodes, 0);
}

// ---- resume ----

// Columns that depend on the wall clock, not on the run.
bool timing_column(const std::string& name) {
  return name == "steps_per_s" || name == "updates_per_s" || name == "wall_time_s" ||
         name.rfind("time_", 0) == 0;
}

// A run stopped by a signal after its first collection round and resumed (with another env_threads)
// ends exactly like the run that never stopped: same metrics rows (t_env, episodes, updates,
// epsilon, test and training statistics, loss), same final counters and RNG state, same final
// networks.
TEST(TrainerResume, ContinuesEveryCounterAndMatchesTheUninterruptedRun) {
  const RunConfig config = tiny_config(
      "areq", {"t_max=600", "batch_size_run=2", "test_interval=200", "log_interval=200",
               "save_interval=200", "save_buffer=true", "embed_dim=16", "rnn_hidden_dim=16",
               "mixing_embed_dim=8", "hypernet_embed=16", "target_update_interval=5"});
  const fs::path a = test_dir("_a"), b = test_dir("_b");
  Trainer(config, a.string(), false, TrainerOptions{false}).run();
  // b stops after its first collection round (a stop signal: a checkpoint of that moment).
  install_stop_handlers();
  std::raise(SIGUSR1);
  EXPECT_THROW(Trainer(config, b.string(), false, TrainerOptions{false}).run(), StoppedBySignal);
  clear_stop_request();
  const std::vector<int64_t> steps = checkpoint_steps(a);
  ASSERT_GE(steps.size(), 3u) << "expected checkpoints every ~200 of 600 steps";
  const fs::path first = latest_checkpoint(b.string());
  ASSERT_EQ(checkpoint_steps(b).size(), 1u);
  const nlohmann::json at_first = read_json(first / "trainer_state.json");
  EXPECT_EQ(at_first.at("t_env").get<int64_t>(), checkpoint_steps(b)[0]);
  EXPECT_GT(at_first.at("episodes").get<int64_t>(), 0);
  EXPECT_LT(at_first.at("t_env").get<int64_t>(), steps[0]);
  EXPECT_TRUE(fs::exists(first / "buffer.bin"));

  // Resumed as the CLI does it, from config.yaml, with two env workers instead of one: a
  // speed setting, so the continued run is the same.
  RunConfig resumed = load_resolved_config((b / "config.yaml").string());
  apply_resume_overrides({"env_threads=2"}, resumed);
  Trainer(resumed, b.string(), /*resume=*/true, TrainerOptions{false}).run();
  EXPECT_EQ(load_resolved_config((b / "config.yaml").string()).env_threads, 2);

  const Csv ma = read_csv(a / "metrics.csv"), mb = read_csv(b / "metrics.csv");
  ASSERT_EQ(ma.header, mb.header);
  ASSERT_EQ(ma.rows.size(), mb.rows.size());
  for (size_t r = 0; r < ma.rows.size(); ++r) {
    for (size_t c = 0; c < ma.header.size(); ++c) {
      if (!timing_column(ma.header[c])) {
        EXPECT_EQ(ma.rows[r][c], mb.rows[r][c]) << "row " << r << " column " << ma.header[c];
      }
    }
  }
  // Counters only grow across the resume point.
  for (size_t r = 1; r < mb.rows.size(); ++r) {
    EXPECT_GT(mb.value(r, "t_env"), mb.value(r - 1, "t_env")) << r;
    EXPECT_GT(mb.value(r, "episodes"), mb.value(r - 1, "episodes")) << r;
    EXPECT_GE(mb.value(r, "updates"), mb.value(r - 1, "updates")) << r;
  }
  // The metrics.jsonl rows were truncated and continued the same way.
  auto jsonl_rows = [](const fs::path& p) {
    std::ifstream in(p);
    std::string line;
    size_t n = 0;
    while (std::getline(in, line)) n += line.empty() ? 0 : 1;
    return n;
  };
  EXPECT_EQ(jsonl_rows(a / "metrics.jsonl"), ma.rows.size());
  EXPECT_EQ(jsonl_rows(b / "metrics.jsonl"), mb.rows.size());

  std::vector<int64_t> final_steps = checkpoint_steps(a);
  final_steps.insert(final_steps.begin(), at_first.at("t_env").get<int64_t>());
  EXPECT_EQ(checkpoint_steps(b), final_steps);  // a's and the stop's
  const fs::path last_a = latest_checkpoint(a.string()), last_b = latest_checkpoint(b.string());
  ASSERT_FALSE(last_a.empty());
  EXPECT_EQ(last_a.filename().string(), last_b.filename().string());
  const nlohmann::json sa = read_json(last_a / "trainer_state.json");
  const nlohmann::json sb = read_json(last_b / "trainer_state.json");
  for (const char* key :
       {"t_env", "episodes", "rounds", "last_test_t", "last_log_t", "last_save_t", "act_rng"})
    EXPECT_EQ(sa.at(key), sb.at(key)) << key;
  EXPECT_GT(sb.at("episodes").get<int64_t>(), at_first.at("episodes").get<int64_t>());

  // Same final networks, targets and optimizer-driven counters.
  const EnvSpec spec = make_spec(config.env);
  QLearner la(config, spec, torch::kCPU, 1), lb(config, spec, torch::kCPU, 2);
  la.load(last_a.string());
  lb.load(last_b.string());
  EXPECT_GT(la.updates(), 0);
  EXPECT_EQ(la.updates(), lb.updates());
  const auto pa = la.agent()->named_parameters(), pb = lb.agent()->named_parameters();
  for (const auto& item : pa) EXPECT_TRUE(torch::equal(item.value(), pb[item.key()])) << item.key();
  const auto ta = la.target_agent()->named_parameters(), tb = lb.target_agent()->named_parameters();
  for (const auto& item : ta) EXPECT_TRUE(torch::equal(item.value(), tb[item.key()])) << item.key();
  for (int i = 0; i < 4; ++i) EXPECT_EQ(la.rng().state()[i], lb.rng().state()[i]);
  fs::remove_all(a);
  fs::remove_all(b);
}

// A finished run resumed with a larger t_max trains on to the new budget from its last
// checkpoint, and its config.yaml records the new budget; a t_max below the checkpoint is an
// error naming both.
TEST(TrainerResume, AFinishedRunExtendsToANewBudget) {
  RunConfig config = tiny_config(
      "areq_vdn", {"t_max=400", "batch_size_run=2", "test_interval=200", "log_interval=200",
                   "save_interval=200", "embed_dim=16", "rnn_hidden_dim=16"});
  const fs::path dir = test_dir();
  Trainer(config, dir.string(), false, TrainerOptions{false}).run();
  const Csv before = read_csv(dir / "metrics.csv");
  const int64_t t_end = checkpoint_steps(dir).back();
  ASSERT_GE(t_end, 400);
  ASSERT_LT(t_end, 800);

  RunConfig lower = load_resolved_config((dir / "config.yaml").string());
  apply_resume_overrides({"t_max=100"}, lower);
  try {
    Trainer(lower, dir.string(), /*resume=*/true, TrainerOptions{false});
    FAIL() << "t_max below the checkpoint accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("t_max = 100 is below the checkpoint's t_env " +
                                         std::to_string(t_end)),
              std::string::npos)
        << e.what();
  }

  RunConfig longer = load_resolved_config((dir / "config.yaml").string());
  EXPECT_EQ(longer.t_max, 400);  // the failed resume left config.yaml alone
  apply_resume_overrides({"t_max=800"}, longer);
  Trainer(longer, dir.string(), /*resume=*/true, TrainerOptions{false}).run();
  EXPECT_EQ(load_resolved_config((dir / "config.yaml").string()).t_max, 800);
  EXPECT_GE(checkpoint_steps(dir).back(), 800);
  const Csv after = read_csv(dir / "metrics.csv");
  ASSERT_GT(after.rows.size(), before.rows.size());
  for (size_t r = 0; r < before.rows.size(); ++r) EXPECT_EQ(after.rows[r], before.rows[r]) << r;
  EXPECT_GE(after.value(after.rows.size() - 1, "t_env"), 800);
  EXPECT_GT(after.value(after.rows.size() - 1, "updates"),
            before.value(before.rows.size() - 1, "updates"));
  fs::remove_all(dir);
}

// provenance.json (run/provenance.h): one entry per start of the run, the first at t_env 0 and a
// resume's at its checkpoint, each with this build (version, commit, build type, the LibTorch
// headers and the library actually loaded), the host and the threads in force, so a resume with
// other threads says so; a damaged file stops the resume with a message naming it.
TEST(TrainerProvenance, EachStartAppendsTheBuildHostAndThreads) {
  RunConfig config = tiny_config(
      "areq_vdn", {"t_max=200", "batch_size_run=2", "test_interval=200", "log_interval=200",
                   "save_interval=200", "embed_dim=16", "rnn_hidden_dim=16"});
  const fs::path dir = test_dir();
  Trainer(config, dir.string(), false, TrainerOptions{false}).run();
  const int64_t t_end = checkpoint_steps(dir).back();
  RunConfig longer = load_resolved_config((dir / "config.yaml").string());
  apply_resume_overrides({"t_max=400", "env_threads=2"}, longer);
  Trainer(longer, dir.string(), /*resume=*/true, TrainerOptions{false}).run();

  const nlohmann::json entries = read_json(dir / "provenance.json");
  ASSERT_TRUE(entries.is_array());
  ASSERT_EQ(entries.size(), 2u) << entries.dump();
  EXPECT_EQ(entries[0].at("t_env").get<int64_t>(), 0);
  EXPECT_EQ(entries[1].at("t_env").get<int64_t>(), t_end);
  EXPECT_EQ(entries[0].at("env_threads").get<int>(), 1);
  EXPECT_EQ(entries[1].at("env_threads").get<int>(), 2);
  for (const nlohmann::json& e : entries) {
    EXPECT_EQ(e.at("torch_threads").get<int>(), 1);
    EXPECT_EQ(e.at("blas_threads_setting").get<int>(), 1);
    EXPECT_EQ(e.at("host_cores").get<unsigned>(), std::thread::hardware_concurrency());
    EXPECT_EQ(e.at("libtorch_headers").get<std::string>(),
              std::to_string(TORCH_VERSION_MAJOR) + "." + std::to_string(TORCH_VERSION_MINOR) +
                  "." + std::to_string(TORCH_VERSION_PATCH));
    const std::string library = e.at("libtorch_library").get<std::string>();
    EXPECT_TRUE(fs::is_regular_file(library)) << library;
    EXPECT_NE(fs::path(library).filename().string().find("torch"), std::string::npos) << library;
    const std::string commit = e.at("commit").get<std::string>();
    EXPECT_TRUE(
        commit == "unknown" ||
        (commit.size() == 40 && commit.find_first_not_of("0123456789abcdef") == std::string::npos))
        << commit;
    EXPECT_FALSE(e.at("build_type").get<std::string>().empty());
    EXPECT_FALSE(e.at("areq_version").get<std::string>().empty());
    EXPECT_FALSE(e.at("started_at").get<std::string>().empty());
  }

  test::write_text(dir / "provenance.json", "[{\"commit\": \"abc\"");  // cut short
  RunConfig again = load_resolved_config((dir / "config.yaml").string());
  apply_resume_overrides({"t_max=600"}, again);
  try {
    Trainer(again, dir.string(), /*resume=*/true, TrainerOptions{false}).run();
    FAIL() << "a damaged provenance.json was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "provenance.json").string() + " is not a JSON"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

TEST(TrainerResume, LatestCheckpointIsTheLargestCompleteOne) {
  const fs::path dir = test_dir();
  EXPECT_EQ(latest_checkpoint(dir.string()), "");  // no folder at all
  EXPECT_TRUE(complete_checkpoints(dir.string()).empty());
  for (const char* name : {"200", "30", "1000", "5000.tmp", "9999", "abc"}) {
    fs::create_directories(dir / "checkpoints" / name);
    if (std::string(name) != "9999")
      std::ofstream(dir / "checkpoints" / name / "trainer_state.json") << "{}";
  }
  // 1000 > 200 > 30 by number ("30" > "1000" as text); 9999 has no trainer_state.json (an
  // unfinished write), 5000.tmp and abc are not checkpoint names.
  EXPECT_EQ(latest_checkpoint(dir.string()), (dir / "checkpoints" / "1000").string());
  const std::vector<std::string> want = {(dir / "checkpoints" / "30").string(),
                                         (dir / "checkpoints" / "200").string(),
                                         (dir / "checkpoints" / "1000").string()};
  EXPECT_EQ(complete_checkpoints(dir.string()), want);  // oldest first, the same three
  fs::remove_all(dir);
}

TEST(TrainerResume, ResumeOfAFolderWithoutARunIsAnError) {
  const fs::path dir = test_dir();
  const RunConfig config = tiny_config("areq", {"t_max=100"});
  try {
    Trainer(config, dir.string(), /*resume=*/true, TrainerOptions{false});
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("not a run folder (no config.yaml)"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

// ---- a new run claims its folder ----

// The folder's files, by name (to see that a refused run leaves nothing behind).
std::vector<std::string> file_names(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// A second new run into a folder that holds a run is a ConfigError naming the folder and
// --resume, and it leaves the first run's config.yaml as it was.
TEST(TrainerFolder, ANewRunRefusesAFolderThatHoldsARun) {
  const fs::path dir = test_dir();
  const RunConfig first = tiny_config("areq", {"t_max=100", "seed=1"});
  const RunConfig second = tiny_config("vdn_rnn", {"t_max=100", "seed=2"});
  Trainer(first, dir.string(), /*resume=*/false, TrainerOptions{false});
  const std::string yaml = test::read_text(dir / "config.yaml");
  ASSERT_EQ(load_resolved_config((dir / "config.yaml").string()).seed, 1);
  try {
    Trainer(second, dir.string(), /*resume=*/false, TrainerOptions{false});
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(dir.string() + " already holds a run"), std::string::npos) << what;
    EXPECT_NE(what.find("--resume"), std::string::npos) << what;
  }
  EXPECT_EQ(test::read_text(dir / "config.yaml"), yaml);
  EXPECT_EQ(file_names(dir), (std::vector<std::string>{"config.yaml", "train.lock"}));
  fs::remove_all(dir);
}

// Runs started into the same new folder at the same moment: exactly one gets it (the check and
// the write are one step), whatever the timing.
TEST(TrainerFolder, OfRunsStartedTogetherIntoOneFolderExactlyOneGetsIt) {
  const fs::path dir = test_dir();
  constexpr int kRuns = 4;
  std::vector<RunConfig> configs;
  for (int i = 0; i < kRuns; ++i)
    configs.push_back(tiny_config("vdn_rnn", {"t_max=100", "seed=" + std::to_string(i)}));
  std::atomic<int> ready{0}, claimed{0}, refused{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < kRuns; ++i) {
    threads.emplace_back([&, i] {
      ready.fetch_add(1);
      while (ready.load() < kRuns) std::this_thread::yield();
      try {
        Trainer(configs[i], dir.string(), /*resume=*/false, TrainerOptions{false});
        claimed.fetch_add(1);
      } catch (const ConfigError&) {
        refused.fetch_add(1);
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(claimed.load(), 1);
  EXPECT_EQ(refused.load(), kRuns - 1);
  EXPECT_EQ(file_names(dir), (std::vector<std::string>{"config.yaml", "train.lock"}));
  fs::remove_all(dir);
}

// ---- failures (DESIGN §8) ----

// Every non-timing cell of two metrics.csv files is equal.
void expect_same_metrics(const fs::path& a, const fs::path& b) {
  const Csv ma = read_csv(a / "metrics.csv"), mb = read_csv(b / "metrics.csv");
  ASSERT_EQ(ma.header, mb.header);
  ASSERT_EQ(ma.rows.size(), mb.rows.size());
  for (size_t r = 0; r < ma.rows.size(); ++r) {
    for (size_t c = 0; c < ma.header.size(); ++c) {
      if (timing_column(ma.header[c])) continue;
      EXPECT_EQ(ma.rows[r][c], mb.rows[r][c]) << "row " << r << " column " << ma.header[c];
    }
  }
}

RunConfig stop_test_config(std::vector<std::string> extra = {}) {
  std::vector<std::string> overrides = {
      "t_max=600",         "batch_size_run=2",        "test_interval=200",
      "log_interval=200",  "save_interval=0",         "save_buffer=true",
      "embed_dim=16",      "rnn_hidden_dim=16",       "mixing_embed_dim=8",
      "hypernet_embed=16", "target_update_interval=5"};
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return tiny_config("areq", overrides);
}

// A stop signal is honoured after the collection round it arrives in: a checkpoint of that
// moment (between two evaluations, with the round's episodes and updates pending for the next
// metrics row) is written, StoppedBySignal says where and how to continue, and the run resumed
// from it — stopped twice — logs exactly the rows of the run that never stopped.
TEST(TrainerStop, ASignalCheckpointsAndTheResumedRunMatchesTheUninterruptedOne) {
  // Evaluations at 0, 300 and 600: both stops fall between two of them.
  const RunConfig config = stop_test_config({"test_interval=300"});
  const fs::path a = test_dir("_a"), b = test_dir("_b");
  Trainer(config, a.string(), false, TrainerOptions{false}).run();
  install_stop_handlers();
  std::vector<int64_t> stopped_at;
  for (int attempt = 0; attempt < 3; ++attempt) {
    std::unique_ptr<Trainer> t;
    if (attempt == 0)
      t = std::make_unique<Trainer>(config, b.string(), false, TrainerOptions{false});
    else
      t = std::make_unique<Trainer>(load_resolved_config((b / "config.yaml").string()), b.string(),
                                    true, TrainerOptions{false});
    if (attempt < 2) std::raise(attempt == 0 ? SIGTERM : SIGUSR1);
    try {
      t->run();
      EXPECT_EQ(attempt, 2) << "the run ignored the signal";
    } catch (const StoppedBySignal& e) {
      clear_stop_request();
      const std::string msg = e.what();
      EXPECT_NE(msg.find(attempt == 0 ? "SIGTERM" : "SIGUSR1"), std::string::npos) << msg;
      EXPECT_NE(msg.find("areq train --resume " + b.string()), std::string::npos) << msg;
      EXPECT_EQ(exit_code_for(e), kExitStopped);
      stopped_at.push_back(t->t_env());
      const fs::path ckpt = b / "checkpoints" / std::to_string(t->t_env());
      EXPECT_EQ(latest_checkpoint(b.string()), ckpt.string()) << msg;
      const nlohmann::json state = read_json(ckpt / "trainer_state.json");
      EXPECT_FALSE(state.at("pending_episodes").empty()) << "stopped between evaluations";
      EXPECT_TRUE(fs::exists(ckpt / "buffer.bin"));
      EXPECT_FALSE(fs::exists(b / "DONE"));
    }
  }
  ASSERT_EQ(stopped_at.size(), 2u);
  EXPECT_GT(stopped_at[1], stopped_at[0]);
  EXPECT_TRUE(fs::exists(b / "DONE"));
  expect_same_metrics(a, b);
  // Only the newest checkpoint keeps the replay buffer.
  const std::vector<std::string> all = complete_checkpoints(b.string());
  ASSERT_EQ(all.size(), 3u);  // the two stops and the end
  EXPECT_FALSE(fs::exists(fs::path(all[0]) / "buffer.bin"));
  EXPECT_FALSE(fs::exists(fs::path(all[1]) / "buffer.bin"));
  EXPECT_TRUE(fs::exists(fs::path(all[2]) / "buffer.bin"));
  fs::remove_all(a);
  fs::remove_all(b);
}

// A run stopped during its final phase (after the last checkpoint, before DONE) does that phase
// again when resumed, without training or logging more; a complete run resumed has nothing to
// do; a run whose folder holds config.yaml but no checkpoint yet starts from t_env 0 as if new.
TEST(TrainerResume, TheFinalPhaseIsRedoneAndACompleteRunIsLeftAlone) {
  const RunConfig config = stop_test_config({"final_test_nepisode=4", "t_max=300"});
  const fs::path dir = test_dir(), fresh = test_dir("_fresh");
  Trainer(config, dir.string(), false, TrainerOptions{false}).run();
  const std::string final_eval = test::read_text(dir / "final_eval.json");
  const std::string metrics = test::read_text(dir / "metrics.csv");
  const nlohmann::json done = read_json(dir / "DONE");
  ASSERT_FALSE(final_eval.empty());
  EXPECT_EQ(done.at("t_env").get<int64_t>(), checkpoint_steps(dir).back());

  fs::remove(dir / "DONE");
  fs::remove(dir / "final_eval.json");
  fs::remove_all(dir / "replays");
  fs::create_directories(dir / "checkpoints" / "100.tmp");  // a half-written checkpoint
  {
    Trainer resumed(config, dir.string(), true, TrainerOptions{false});
    EXPECT_FALSE(resumed.complete());
    EXPECT_FALSE(fs::exists(dir / "checkpoints" / "100.tmp"));
    resumed.run();
  }
  EXPECT_EQ(test::read_text(dir / "final_eval.json"), final_eval);
  EXPECT_EQ(test::read_text(dir / "metrics.csv"), metrics);
  EXPECT_TRUE(fs::exists(dir / "DONE"));
  EXPECT_FALSE(fs::is_empty(dir / "replays"));

  Trainer again(config, dir.string(), true, TrainerOptions{false});
  EXPECT_TRUE(again.complete());
  EXPECT_EQ(again.run().episodes, 0);
  EXPECT_EQ(test::read_text(dir / "metrics.csv"), metrics);

  // config.yaml only (a run that failed or was killed before its first checkpoint).
  { Trainer claimed(config, fresh.string(), false, TrainerOptions{false}); }
  {
    Trainer started(config, fresh.string(), true, TrainerOptions{false});
    EXPECT_EQ(started.t_env(), 0);
    started.run();
  }
  EXPECT_EQ(test::read_text(fresh / "final_eval.json"), final_eval);
  expect_same_metrics(dir, fresh);
  fs::remove_all(dir);
  fs::remove_all(fresh);
}

// stop_success ends training at the first evaluation (after t_env 0) whose test success reaches
// it: the threshold is read off a run without it, on a map so small that the untrained team
// finds its one goal in some test episodes. The stopped run is that run's prefix up to that
// evaluation, ends with its checkpoint, final evaluation and DONE, and is complete on resume.
TEST(TrainerStopSuccess, TrainingEndsAtTheFirstEvaluationThatReachesIt) {
  const std::vector<std::string> tiny_map = {"env.n_goals=1",   "env.size=4",
                                             "t_max=1200",      "test_interval=200",
                                             "test_nepisode=4", "final_test_nepisode=4"};
  const fs::path full_dir = test_dir("_full"), stopped_dir = test_dir("_stopped");
  Trainer(stop_test_config(tiny_map), full_dir.string(), false, TrainerOptions{false}).run();
  const Csv full = read_csv(full_dir / "metrics.csv");
  size_t first = 0;  // the first row after t_env 0 with a success
  for (size_t r = 1; r < full.rows.size() && first == 0; ++r)
    if (full.value(r, "test_success_rate") > 0) first = r;
  ASSERT_GT(first, 0u) << "no evaluation after t_env 0 found a success: the test needs one";
  ASSERT_LT(first + 1, full.rows.size()) << "the stop must come before t_max to be seen";
  const double threshold = full.value(first, "test_success_rate");

  std::vector<std::string> with_stop = tiny_map;
  with_stop.push_back("stop_success=" + std::to_string(threshold));
  const RunConfig config = stop_test_config(with_stop);
  Trainer(config, stopped_dir.string(), false, TrainerOptions{false}).run();
  const Csv stopped = read_csv(stopped_dir / "metrics.csv");
  ASSERT_EQ(stopped.rows.size(), first + 1);
  for (size_t r = 0; r <= first; ++r)
    for (size_t c = 0; c < full.header.size(); ++c)
      if (!timing_column(full.header[c])) {
        EXPECT_EQ(stopped.rows[r][c], full.rows[r][c]) << "row " << r << " " << full.header[c];
      }
  const int64_t t_stop = static_cast<int64_t>(stopped.value(first, "t_env"));
  EXPECT_LT(t_stop, 1200);
  EXPECT_EQ(checkpoint_steps(stopped_dir).back(), t_stop);
  EXPECT_EQ(read_json(stopped_dir / "DONE").at("t_env").get<int64_t>(), t_stop);
  EXPECT_EQ(read_json(stopped_dir / "final_eval.json").at("t_env").get<int64_t>(), t_stop);
  EXPECT_EQ(read_json(stopped_dir / "DONE").at("stopped_by"), "stop_success");
  EXPECT_EQ(read_json(full_dir / "DONE").at("stopped_by"), "t_max");
  EXPECT_TRUE(Trainer(config, stopped_dir.string(), true, TrainerOptions{false}).complete());
  // Without stop_success the resumed run trains on to t_max.
  RunConfig on = config;
  apply_resume_overrides({"stop_success=0"}, on);
  EXPECT_FALSE(Trainer(on, stopped_dir.string(), true, TrainerOptions{false}).complete());
  fs::remove_all(full_dir);
  fs::remove_all(stopped_dir);
}

// keep_checkpoints: K keeps the K newest complete checkpoints; 0 keeps them all.
TEST(TrainerCheckpoints, KeepCheckpointsKeepsTheNewest) {
  const fs::path all = test_dir("_all"), kept = test_dir("_kept");
  Trainer(stop_test_config({"save_interval=100"}), all.string(), false, TrainerOptions{false})
      .run();
  Trainer(stop_test_config({"save_interval=100", "keep_checkpoints=2"}), kept.string(), false,
          TrainerOptions{false})
      .run();
  const std::vector<int64_t> every = checkpoint_steps(all);
  ASSERT_GE(every.size(), 5u);
  EXPECT_EQ(checkpoint_steps(kept), (std::vector<int64_t>{every[every.size() - 2], every.back()}));
  expect_same_metrics(all, kept);
  fs::remove_all(all);
  fs::remove_all(kept);
}

// Two Trainers of one folder at once: the second fails at once naming the first's process.
TEST(TrainerFolder, ARunFolderInUseIsLocked) {
  const RunConfig config = stop_test_config();
  const fs::path dir = test_dir();
  Trainer first(config, dir.string(), false, TrainerOptions{false});
  try {
    Trainer second(config, dir.string(), true, TrainerOptions{false});
    FAIL() << "the second Trainer got the folder";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("is in use by process " + std::to_string(::getpid())), std::string::npos)
        << msg;
    EXPECT_NE(msg.find("train.lock"), std::string::npos) << msg;
  }
  fs::remove_all(dir);
}

// nan_policy: stop — a diverging run (lr 1e30: after one Adam step the parameters are ~1e30, so
// any output squared overflows float32) stops before the optimizer step with
// DivergedError naming t_env and the last good checkpoint, which it leaves as it was and writes
// no other. skip_update — the same run goes on, counts what it skipped, and every parameter of
// its checkpoints is finite.
TEST(TrainerNanGuard, ADivergingRunStopsAndKeepsItsLastGoodCheckpoint) {
  const fs::path dir = test_dir(), skip = test_dir("_skip");
  Trainer(stop_test_config({"t_max=200", "save_interval=100"}), dir.string(), false,
          TrainerOptions{false})
      .run();
  const std::vector<int64_t> before = checkpoint_steps(dir);
  const fs::path last = latest_checkpoint(dir.string());
  const std::string agent = test::read_text(last / "agent.pt");
  RunConfig diverging = stop_test_config({"t_max=2000", "save_interval=100", "lr=1e30"});
  try {
    Trainer(diverging, dir.string(), true, TrainerOptions{false}).run();
    FAIL() << "lr 1e30 did not diverge";
  } catch (const DivergedError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("non-finite"), std::string::npos) << msg;
    EXPECT_NE(msg.find("at t_env"), std::string::npos) << msg;
    EXPECT_NE(msg.find("the last good checkpoint is " + last.string()), std::string::npos) << msg;
    EXPECT_EQ(exit_code_for(e), kExitDiverged);
  }
  EXPECT_EQ(checkpoint_steps(dir), before);
  EXPECT_EQ(test::read_text(last / "agent.pt"), agent);

  RunConfig skipping = diverging;
  skipping.nan_policy = "skip_update";
  Trainer(skipping, skip.string(), false, TrainerOptions{false}).run();
  const Csv csv = read_csv(skip / "metrics.csv");
  EXPECT_GT(csv.value(csv.rows.size() - 1, "skipped_updates"), 0.0);
  QLearner learner(skipping, make_spec(skipping.env), torch::kCPU, 0);
  for (const std::string& ckpt : complete_checkpoints(skip.string())) {
    learner.load(ckpt);
    EXPECT_TRUE(learner.parameters_finite()) << ckpt;
  }
  fs::remove_all(dir);
  fs::remove_all(skip);
}

}  // namespace
}  // namespace areq
