// The solvers played through the environment (plan/solver.h) and `areq plan` end to
// end: the test episodes are the learners', every recorded episode replays through a fresh env
// with the recorded outcome (zero collisions for the planner), the printed metrics carry eval's
// keys and agree with the records.
#include "plan/solver.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "config/scenario_loader.h"
#include "env/episode_record.h"
#include "plan/test_episodes.h"

namespace areq {
namespace {

// Replays a record in a fresh env (reset_to) and checks every step against it; returns the
// number of collisions the env reports.
int replay(const ScenarioConfig& config, const EpisodeRecord& r) {
  GapEnv env(config);
  env.reset_to(grid_from_strings(r.grid, "record"), r.agents, r.goals);
  int collisions = 0;
  for (size_t t = 0; t < r.steps.size(); ++t) {
    const StepResult res = env.step(r.steps[t].actions.data());
    EXPECT_EQ(env.agent_cells(), r.steps[t].agents) << t;
    EXPECT_EQ(env.last_collected(), r.steps[t].collected) << t;
    EXPECT_EQ(env.last_collisions(), r.steps[t].collisions) << t;
    EXPECT_EQ(res.reward, r.steps[t].reward) << t;
    collisions += res.collisions;
  }
  EXPECT_TRUE(env.done());
  EXPECT_EQ(r.terminated, env.goals_remaining() == 0);
  return collisions;
}

TEST(Solver, PlannerEpisodesAreTheTestEpisodesAndReplayWithoutCollisions) {
  const ScenarioConfig config = load_scenario("default");
  SolveRun run;
  run.episodes = 12;
  run.seed = 3;
  std::vector<EpisodeRecord> records;
  const std::vector<SolvedEpisode> eps = solve_test_episodes(config, run, &records);
  ASSERT_EQ(records.size(), 12u);
  GapEnv env(config);
  for (int j = 0; j < run.episodes; ++j) {
    SCOPED_TRACE("episode " + std::to_string(j));
    env.reset(test_episode_seed(3, j));
    EXPECT_EQ(records[j].seed, test_episode_seed(3, j));
    EXPECT_EQ(records[j].grid, env.grid().to_strings());
    EXPECT_EQ(records[j].agents, env.agent_cells());
    EXPECT_EQ(records[j].goals, env.goal_cells());
    EXPECT_EQ(replay(config, records[j]), 0);
    EXPECT_EQ(eps[j].collisions, 0);
    EXPECT_EQ(eps[j].replans, 0);
    // The default scenario is solved optimally: the makespan is the exact lower bound.
    EXPECT_TRUE(eps[j].bound_exact);
    EXPECT_EQ(eps[j].makespan, eps[j].lower_bound);
    EXPECT_TRUE(eps[j].success);
    EXPECT_EQ(eps[j].length, eps[j].makespan);
    EXPECT_EQ(eps[j].goals_found, config.n_goals);
    EXPECT_DOUBLE_EQ(eps[j].episode_return,
                     config.reward_goal * config.n_goals + config.reward_step * eps[j].length);
  }
}

TEST(Solver, GreedyRecordsReplay) {
  const ScenarioConfig config = load_scenario("default");
  SolveRun run;
  run.solver = SolverKind::kGreedy;
  run.episodes = 8;
  std::vector<EpisodeRecord> records;
  const std::vector<SolvedEpisode> eps = solve_test_episodes(config, run, &records);
  int collisions = 0;
  for (size_t j = 0; j < eps.size(); ++j) {
    EXPECT_EQ(replay(config, records[j]), eps[j].collisions);
    collisions += eps[j].collisions;
    EXPECT_EQ(eps[j].success, records[j].terminated);
  }
  EXPECT_GT(collisions, 0);  // it ignores the other agents
}

TEST(Solver, ParseSolverNamesTheChoices) {
  EXPECT_EQ(parse_solver("plan"), SolverKind::kPlanner);
  EXPECT_EQ(parse_solver("greedy"), SolverKind::kGreedy);
  try {
    parse_solver("astar");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "--solver 'astar' is unknown, expected one of: plan, greedy");
  }
}

std::string run_command(const std::string& cmd) {
  std::string out;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return out;
  char buf[4096];
  while (fgets(buf, sizeof(buf), pipe)) out += buf;
  EXPECT_EQ(pclose(pipe), 0) << cmd;
  return out;
}

// `areq plan` end to end: one JSON line with eval's keys (cmd_train.cc run_eval) and the
// planner's, consistent with the records it writes.
TEST(Solver, CliPrintsEvalMetricsAndRecordsReplay) {
  const std::string areq = std::string(AREQ_BINARY_DIR) + "/areq";
  if (!std::ifstream(areq).good()) GTEST_SKIP() << "no CLI binary at " << areq;
  const std::string path = ::testing::TempDir() + "plan_cli.jsonl";
  std::remove(path.c_str());
  const std::string out = run_command(
      "'" + areq + "' plan --scenario small --episodes 6 --seed 5 --record '" + path + "'");
  const nlohmann::json j = nlohmann::json::parse(out);
  for (const char* key :
       {"episodes", "test_goals_found_mean", "test_success_rate", "test_return_mean",
        "test_ep_length_mean", "test_collisions_mean", "makespan_mean", "makespan_median",
        "solve_ms_median", "lower_bound_mean", "optimal_rate"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["solver"], "plan");
  EXPECT_EQ(j["episodes"], 6);
  EXPECT_EQ(j["seed"], 5);
  const std::vector<EpisodeRecord> records = load_records(path);
  ASSERT_EQ(records.size(), 6u);
  const ScenarioConfig config = load_scenario("small");
  double goals = 0, success = 0, length = 0;
  for (size_t e = 0; e < records.size(); ++e) {
    EXPECT_EQ(records[e].seed, test_episode_seed(5, static_cast<int>(e)));
    EXPECT_EQ(replay(config, records[e]), 0);
    for (const auto& s : records[e].steps) goals += s.collected.size();
    success += records[e].terminated;
    length += records[e].steps.size();
  }
  EXPECT_DOUBLE_EQ(j["test_goals_found_mean"].get<double>(), goals / 6);
  EXPECT_DOUBLE_EQ(j["test_success_rate"].get<double>(), success / 6);
  EXPECT_DOUBLE_EQ(j["test_ep_length_mean"].get<double>(), length / 6);
  EXPECT_EQ(j["test_collisions_mean"].get<double>(), 0.0);
  std::remove(path.c_str());

  // Bad input names the value and what was expected.
  const std::string err = run_command("'" + areq + "' plan --solver astar --episodes 1 2>&1; true");
  EXPECT_NE(err.find("--solver 'astar' is unknown, expected one of: plan, greedy"),
            std::string::npos)
      << err;
}

}  // namespace
}  // namespace areq
