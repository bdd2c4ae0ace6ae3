// Episode records (env/episode_record.h, DESIGN §2): JSON round trip, load errors that name the
// line, the safe JSONL writer, and replaying a record through reset_to + step.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/errors.h"
#include "env/episode_record.h"
#include "env/gap_env.h"
#include "env/rng.h"

namespace areq {
namespace {

::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

// A path in the test temp dir unique to the running test.
std::string temp_path(const std::string& suffix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return ::testing::TempDir() + "areq_" + info->test_suite_name() + "_" + info->name() + "_" +
         suffix;
}

EpisodeRecord rollout(const ScenarioConfig& c, uint64_t seed, uint64_t policy_seed) {
  GapEnv env(c);
  env.reset(seed);
  Rng policy(policy_seed);
  EpisodeRecorder rec;
  rec.start(env);
  std::vector<int32_t> actions(static_cast<size_t>(c.n_agents));
  while (!env.done()) {
    for (auto& a : actions) a = static_cast<int32_t>(policy.below(kNumActions));
    rec.add_step(env, env.step(actions.data()));
  }
  return rec.record();
}

// A small crowded scenario whose random episodes often end by collecting every goal.
ScenarioConfig crowded() {
  ScenarioConfig c;
  c.n_agents = 4;
  c.n_goals = 3;
  c.maze.size_min = c.maze.size_max = 4;  // side 7
  c.maze.density_min = c.maze.density_max = 0.2;
  c.episode_limit = 60;
  return c;
}

void expect_equal_records(const EpisodeRecord& a, const EpisodeRecord& b) {
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.grid, b.grid);
  EXPECT_EQ(a.agents, b.agents);
  EXPECT_EQ(a.goals, b.goals);
  EXPECT_EQ(a.terminated, b.terminated);
  EXPECT_EQ(a.fov, b.fov);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (size_t t = 0; t < a.steps.size(); ++t) {
    EXPECT_EQ(a.steps[t].actions, b.steps[t].actions) << t;
    EXPECT_EQ(a.steps[t].agents, b.steps[t].agents) << t;
    EXPECT_EQ(a.steps[t].collected, b.steps[t].collected) << t;
    EXPECT_EQ(a.steps[t].collisions, b.steps[t].collisions) << t;
    EXPECT_EQ(a.steps[t].reward, b.steps[t].reward) << t;
    EXPECT_EQ(a.steps[t].q, b.steps[t].q) << t;
  }
}

TEST(EpisodeRecord, JsonRoundTrip) {
  const EpisodeRecord r = rollout(ScenarioConfig{}, 0xFFFFFFFFFFFFFFF1ull, 3);
  ASSERT_EQ(r.steps.size(), 50u);  // default limit; 10 goals are not found by chance in 50 steps
  const std::string line = to_json_line(r);
  EXPECT_EQ(line.find('\n'), std::string::npos);
  const EpisodeRecord back = parse_json_line(line, "mem");
  expect_equal_records(r, back);
  EXPECT_EQ(to_json_line(back), line);
  // The DESIGN §2 keys, with rows/cols matching the grid.
  const nlohmann::json j = nlohmann::json::parse(line);
  for (const char* key : {"seed", "rows", "cols", "grid", "agents", "goals", "steps", "terminated"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["seed"].get<uint64_t>(), 0xFFFFFFFFFFFFFFF1ull);
  EXPECT_EQ(j["rows"].get<int>(), 23);
  EXPECT_EQ(j["cols"].get<int>(), 23);
  EXPECT_EQ(j["fov"].get<int>(), 11);  // the scenario's view, for the replays' overlay
  for (const char* key : {"actions", "agents", "collected", "collisions", "reward"})
    EXPECT_TRUE(j["steps"][0].contains(key)) << key;
}

// Q-values set on a step are rounded to 1e-4, survive the JSON round trip, and appear as the
// step's optional "q" key; steps without them have no "q".
TEST(EpisodeRecord, QValuesRoundTrip) {
  ScenarioConfig c = crowded();
  c.n_agents = 2;
  GapEnv env(c);
  env.reset(9);
  EpisodeRecorder rec;
  rec.start(env);
  EXPECT_THROW(rec.set_last_q(nullptr, 2, kNumActions), std::logic_error);  // no step yet
  const std::vector<int32_t> stay(2, 0);
  rec.add_step(env, env.step(stay.data()));
  const float q[2 * kNumActions] = {1.23456f, -0.5f, 0.0f, 2.0f,  -3.00004f,
                                    10.0f,    0.25f, 0.1f, -7.5f, 0.33333f};
  rec.set_last_q(q, 2, kNumActions);
  rec.add_step(env, env.step(stay.data()));  // a step without Q-values
  const EpisodeRecord& r = rec.record();
  ASSERT_EQ(r.steps[0].q.size(), 2u);
  EXPECT_EQ(r.steps[0].q[0], (std::vector<double>{1.2346, -0.5, 0.0, 2.0, -3.0}));
  EXPECT_EQ(r.steps[0].q[1], (std::vector<double>{10.0, 0.25, 0.1, -7.5, 0.3333}));
  EXPECT_TRUE(r.steps[1].q.empty());
  const std::string line = to_json_line(r);
  const nlohmann::json j = nlohmann::json::parse(line);
  EXPECT_EQ(j["steps"][0]["q"][1][4].get<double>(), 0.3333);
  EXPECT_FALSE(j["steps"][1].contains("q"));
  expect_equal_records(r, parse_json_line(line, "mem"));
}

// A hand-made record, written out as text, parses to the expected fields.
TEST(EpisodeRecord, ParsesHandWrittenLine) {
  const std::string line =
      R"({"seed":7,"rows":1,"cols":4,"grid":["#..."],"agents":[[0,1]],"goals":[[0,3]],)"
      R"("steps":[{"actions":[4],"agents":[[0,2]],"collected":[],"collisions":[],"reward":-1},)"
      R"({"actions":[4],"agents":[[0,3]],"collected":[0],"collisions":[],"reward":4}],)"
      R"("terminated":true})";
  const EpisodeRecord r = parse_json_line(line, "hand");
  EXPECT_EQ(r.seed, 7u);
  EXPECT_EQ(r.rows(), 1);
  EXPECT_EQ(r.cols(), 4);
  ASSERT_EQ(r.steps.size(), 2u);
  EXPECT_EQ(r.steps[1].agents, (std::vector<Cell>{{0, 3}}));
  EXPECT_EQ(r.steps[1].collected, (std::vector<int>{0}));
  EXPECT_EQ(r.steps[1].reward, 4.0);
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.fov, 0);  // a record without "fov" (written before commit dedee0d) does not say
  const EpisodeRecord with_fov =
      parse_json_line(line.substr(0, line.size() - 1) + R"(,"fov":5})", "hand");
  EXPECT_EQ(with_fov.fov, 5);
}

// The recorder stores the scenario's field-of-view side.
TEST(EpisodeRecord, RecordsTheScenarioFov) {
  ScenarioConfig config;
  config.fov = 7;
  EXPECT_EQ(rollout(config, 5, 2).fov, 7);
}

TEST(EpisodeRecord, MalformedLinesNameWhereAndWhat) {
  auto msg = [](const std::string& line) {
    try {
      parse_json_line(line, "file.jsonl:9");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string base =
      R"({"seed":1,"rows":1,"cols":2,"grid":[".."],"agents":[[0,0]],"goals":[[0,1]],"steps":[],)";
  EXPECT_TRUE(contains(msg(base + R"("terminated":false})"), "no error"));
  EXPECT_TRUE(contains(msg(base), "file.jsonl:9"));  // cut short
  const std::string one_step =
      R"({"seed":1,"rows":1,"cols":2,"grid":[".."],"agents":[[0,0]],"goals":[[0,1]],)"
      R"("terminated":false,"steps":[{"actions":[0],"agents":[[0,0]],"collected":[],)"
      R"("collisions":[],"reward":-1,)";
  EXPECT_TRUE(contains(msg(one_step + R"("q":[[1,2,3,4,5]]}]})"), "no error"));
  EXPECT_TRUE(contains(msg(one_step + R"("q":[[1,2,3,4,5],[1,2,3,4,5]]}]})"),
                       "'q' has 2 rows for 1 agents"));
  EXPECT_TRUE(contains(msg(one_step + R"("q":[[1,2,3]]}]})"), "'q' row has 3 values"));
  EXPECT_TRUE(contains(msg(R"({"seed":1})"), "missing key 'grid'"));
  EXPECT_TRUE(
      contains(msg(R"({"seed":1,"rows":2,"cols":2,"grid":[".."],"agents":[],"goals":[],"steps":[],)"
                   R"("terminated":false})"),
               "do not match the grid"));
  EXPECT_TRUE(
      contains(msg(R"({"seed":1,"rows":1,"cols":2,"grid":[".x"],"agents":[],"goals":[],"steps":[],)"
                   R"("terminated":false})"),
               "unexpected character 'x'"));
  EXPECT_TRUE(contains(
      msg(R"({"seed":1,"rows":1,"cols":2,"grid":[".."],"agents":[[0]],"goals":[],"steps":[],)"
          R"("terminated":false})"),
      "'agents' holds [0]"));
  EXPECT_TRUE(contains(msg("[1,2]"), "expected a JSON object"));
  EXPECT_TRUE(contains(msg(base + R"("terminated":false,"fov":4})"),
                       "'fov' is 4, expected an odd integer >= 1"));
  EXPECT_TRUE(contains(msg(base + R"("terminated":false,"fov":"11"})"), "'fov' is \"11\""));
  // A number too large for an int is named as written, not wrapped around.
  EXPECT_TRUE(
      contains(msg(R"({"seed":1,"rows":3567587328,"cols":2,"grid":[".."],"agents":[],"goals":[],)"
                   R"("steps":[],"terminated":false})"),
               "'rows' is 3567587328, expected an integer in [-2147483648, 2147483647]"));
  // A float where an integer belongs is refused, not cast: a cast of 1e300 to an integer is
  // undefined behaviour, and 2.5 would be truncated silently.
  for (const char* seed : {"1e300", "-1.5e19", "2.5", "-1"})
    EXPECT_TRUE(contains(msg(std::string(R"({"seed":)") + seed +
                             R"(,"rows":1,"cols":2,"grid":[".."],"agents":[],"goals":[],)"
                             R"("steps":[],"terminated":false})"),
                         "'seed' is "))
        << seed;
  EXPECT_TRUE(contains(msg(one_step.substr(0, one_step.find(R"("actions":[0])")) +
                           R"("actions":[1e300],"agents":[[0,0]],"collected":[],)"
                           R"("collisions":[],"reward":-1}]})"),
                       "'actions' is 1e+300"));
  EXPECT_TRUE(contains(
      msg(R"({"seed":1,"rows":1,"cols":2,"grid":[".."],"agents":[[0,99999999999]],"goals":[],)"
          R"("steps":[],"terminated":false})"),
      "'agents' is 99999999999"));
  // Binary garbage is named with its bytes escaped: the message is printable ASCII.
  const std::string garbage = msg(std::string("\xff\xfe\x01{\x80", 5));
  EXPECT_TRUE(contains(garbage, "file.jsonl:9: not a valid episode record")) << garbage;
  for (unsigned char c : garbage) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << garbage;
}

// load_records names the file and the 1-based line of a truncated record; blank lines are
// skipped but still counted.
TEST(EpisodeRecord, LoadRecordsNamesLineOfTruncatedRecord) {
  const std::string path = temp_path("truncated.jsonl");
  const std::string good = to_json_line(rollout(crowded(), 1, 1));
  auto error_line = [&](const std::string& text) {
    std::ofstream(path) << text;
    try {
      load_records(path);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string cut = good.substr(0, good.size() / 2);
  // Lines: 1 good, 2 cut.
  EXPECT_TRUE(contains(error_line(good + "\n" + cut + "\n"), path + ":2:"));
  // Lines: 1 blank, 2 good, 3 blank, 4 blank, 5 cut.
  EXPECT_TRUE(contains(error_line("\n" + good + "\n\n  \n" + cut + "\n"), path + ":5:"));
  // A cut last line without a newline (an interrupted writer): line 3.
  EXPECT_TRUE(contains(error_line(good + "\n" + good + "\n" + cut), path + ":3:"));
  {
    std::ofstream out(path);
    out << good << "\n\n" << good << "\n";
  }
  EXPECT_EQ(load_records(path).size(), 2u);
  std::remove(path.c_str());
  EXPECT_TRUE(contains(
      [&] {
        try {
          load_records(path);
        } catch (const std::invalid_argument& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      "cannot open episode file"));
}

// A JsonlWriter destroyed without close() (an error or a stop on the way) leaves neither PATH
// nor PATH.tmp; one that cannot create its file is an IoError naming it.
TEST(EpisodeRecord, JsonlWriterLeavesNothingWhenNotClosed) {
  const std::string path = temp_path("abandoned.jsonl");
  std::remove(path.c_str());
  {
    JsonlWriter w(path);
    w.write_line("{}");
  }
  EXPECT_FALSE(std::ifstream(path).good());
  EXPECT_FALSE(std::ifstream(path + ".tmp").good());
  try {
    JsonlWriter w("/no/such/folder/x.jsonl");
    FAIL() << "opened a file in a missing folder";
  } catch (const IoError& e) {
    EXPECT_TRUE(contains(e.what(), "/no/such/folder/x.jsonl.tmp")) << e.what();
  }
}

// JsonlWriter writes to PATH.tmp and renames it onto PATH on close.
TEST(EpisodeRecord, JsonlWriterRenamesOnClose) {
  const std::string path = temp_path("out.jsonl");
  std::remove(path.c_str());
  const EpisodeRecord a = rollout(crowded(), 2, 2), b = rollout(crowded(), 3, 3);
  {
    JsonlWriter w(path);
    w.write_line(to_json_line(a));
    w.write_line(to_json_line(b));
    EXPECT_FALSE(std::ifstream(path).good());  // nothing at PATH before close
    EXPECT_TRUE(std::ifstream(path + ".tmp").good());
    w.close();
  }
  EXPECT_FALSE(std::ifstream(path + ".tmp").good());
  const std::vector<EpisodeRecord> back = load_records(path);
  ASSERT_EQ(back.size(), 2u);
  expect_equal_records(back[0], a);
  expect_equal_records(back[1], b);
  std::remove(path.c_str());
}

// Replaying a record through reset_to + step reproduces every step's positions, collected goals,
// collisions and reward, and the ending. 30 episodes of the crowded scenario (some terminate,
// some are truncated) plus 3 default ones.
TEST(EpisodeRecord, RecordReplaysThroughResetTo) {
  int terminated = 0, truncated = 0, collisions = 0, collected = 0;
  auto replay = [&](const ScenarioConfig& c, const EpisodeRecord& r) {
    const EpisodeRecord rec = parse_json_line(to_json_line(r), "replay");
    GapEnv env(c);
    env.reset_to(grid_from_strings(rec.grid, "record"), rec.agents, rec.goals);
    for (size_t t = 0; t < rec.steps.size(); ++t) {
      const StepRecord& s = rec.steps[t];
      ASSERT_FALSE(env.done()) << t;
      const StepResult res = env.step(s.actions.data());
      ASSERT_EQ(env.agent_cells(), s.agents) << "step " << t;
      ASSERT_EQ(env.last_collected(), s.collected) << "step " << t;
      ASSERT_EQ(env.last_collisions(), s.collisions) << "step " << t;
      ASSERT_EQ(res.reward, s.reward) << "step " << t;
      collisions += static_cast<int>(s.collisions.size());
      collected += static_cast<int>(s.collected.size());
    }
    EXPECT_TRUE(env.done());
    EXPECT_EQ(env.goals_remaining() == 0, rec.terminated);
    terminated += rec.terminated;
    truncated += !rec.terminated;
  };
  for (uint64_t seed = 0; seed < 30; ++seed)
    replay(crowded(), rollout(crowded(), seed, seed + 100));
  for (uint64_t seed = 0; seed < 3; ++seed)
    replay(ScenarioConfig{}, rollout(ScenarioConfig{}, seed, 5));
  // The sample covers both endings and plenty of events.
  EXPECT_GT(terminated, 0);
  EXPECT_GT(truncated, 0);
  EXPECT_GT(collisions, 30);
  EXPECT_GT(collected, 30);
}

// End to end: `areq rollout` writes records that load_records reads and that replay exactly;
// episode i is GapEnv::reset(derive_seed(seed, 0, i)) (cmd_rollout.cc). The CLI plays small.yaml
// with overrides (3 agents, size 8); the test rebuilds that config by hand (env_tests does not
// link the YAML loader).
TEST(EpisodeRecord, CliRolloutRecordsReplay) {
  const std::string areq = std::string(AREQ_BINARY_DIR) + "/areq";
  if (!std::ifstream(areq).good()) GTEST_SKIP() << "no CLI binary at " << areq;
  const std::string path = temp_path("cli.jsonl");
  std::remove(path.c_str());
  const std::string cmd = "'" + areq +
                          "' rollout --scenario small --set n_agents=3 --set size=8 "
                          "--episodes 4 --seed 11 --out '" +
                          path + "' > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::vector<EpisodeRecord> records = load_records(path);
  ASSERT_EQ(records.size(), 4u);
  ScenarioConfig c;
  c.n_agents = 3;
  c.n_goals = 4;  // small.yaml
  c.maze.size_min = c.maze.size_max = 8;
  c.maze.density_min = 0.2;  // small.yaml; the struct's default is 0.3
  c.maze.density_max = 0.4;
  GapEnv env(c);
  for (size_t e = 0; e < records.size(); ++e) {
    SCOPED_TRACE("episode " + std::to_string(e));
    const EpisodeRecord& r = records[e];
    env.reset(derive_seed(11, 0, e));
    EXPECT_EQ(r.seed, env.episode_seed());
    EXPECT_EQ(r.grid, env.grid().to_strings());
    EXPECT_EQ(r.agents, env.agent_cells());
    EXPECT_EQ(r.goals, env.goal_cells());
    env.reset_to(grid_from_strings(r.grid, "cli"), r.agents, r.goals);
    for (size_t t = 0; t < r.steps.size(); ++t) {
      const StepResult res = env.step(r.steps[t].actions.data());
      ASSERT_EQ(env.agent_cells(), r.steps[t].agents) << t;
      ASSERT_EQ(env.last_collected(), r.steps[t].collected) << t;
      ASSERT_EQ(env.last_collisions(), r.steps[t].collisions) << t;
      ASSERT_EQ(res.reward, r.steps[t].reward) << t;
    }
    EXPECT_TRUE(env.done());
    EXPECT_EQ(r.terminated, env.goals_remaining() == 0);
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace areq
