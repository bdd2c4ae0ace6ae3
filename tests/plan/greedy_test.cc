// The greedy heuristic (plan/greedy.h) against hand-traced episodes.
#include "plan/greedy.h"

#include <gtest/gtest.h>

#include <vector>

#include "env/gap_env.h"
#include "env/grid.h"
#include "plan/solver.h"

namespace areq {
namespace {

ScenarioConfig hand_config(int n_agents, int n_goals, int episode_limit) {
  ScenarioConfig c;
  c.name = "greedy_test";
  c.n_agents = n_agents;
  c.n_goals = n_goals;
  c.episode_limit = episode_limit;
  return c;
}

// One agent on an open 3x3 map at (1,1); goals g0 (2,2) and g1 (0,0) are both 2 steps away, so
// the lower id wins: g0. Of up, down, left, right the first that gets closer to (2,2) is down,
// then right (collects g0 at t = 2). Then g1 from (2,2): up, up, left, left.
TEST(Greedy, HandTracedSingleAgent) {
  GapEnv env(hand_config(1, 2, 50));
  env.reset_to(grid_from_strings({"...", "...", "..."}, "open"), {{1, 1}}, {{2, 2}, {0, 0}});
  const std::vector<int32_t> want_actions = {kDown, kRight, kUp, kUp, kLeft, kLeft};
  const std::vector<Cell> want_cells = {{2, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}, {0, 0}};
  int32_t action = -1;
  for (size_t t = 0; t < want_actions.size(); ++t) {
    greedy_actions(env, &action);
    EXPECT_EQ(action, want_actions[t]) << "t " << t;
    env.step(&action);
    EXPECT_EQ(env.agent_cells()[0], want_cells[t]) << "t " << t;
  }
  EXPECT_TRUE(env.done());
  EXPECT_EQ(env.goals_remaining(), 0);
}

// Two agents on a one-row corridor of 7 cells, at columns 1 and 5; goals at columns 3 (g0), 0
// (g1) and 6 (g2). Step 1: each takes its nearest goal (g1, g2: 1 step) and both collect:
// reward -1 + 2*5 = 9. Steps 2-3: both head for g0 and meet at columns 2 and 4. Step 4 on: both
// move into column 3 at once, so both are blocked (rule 2), for ever: 2 collisions and reward
// -3 per step. With episode_limit 8 the episode is truncated with 2 goals, 10 collisions and
// return 9 - 1 - 1 - 5*3 = -8. The planner collects all three in 4 steps: the middle goal costs
// one agent its end goal plus 3 steps back (1 + 3); every other split is longer.
TEST(Greedy, HandTracedDeadlockOnACorridor) {
  const Grid grid = grid_from_strings({"......."}, "corridor");
  const std::vector<Cell> agents = {{0, 1}, {0, 5}}, goals = {{0, 3}, {0, 0}, {0, 6}};
  GapEnv env(hand_config(2, 3, 8));
  env.reset_to(grid, agents, goals);
  const std::vector<std::vector<int32_t>> want = {
      {kLeft, kRight}, {kRight, kLeft}, {kRight, kLeft}, {kRight, kLeft}, {kRight, kLeft}};
  std::vector<int32_t> actions(2);
  for (size_t t = 0; t < want.size(); ++t) {
    greedy_actions(env, actions.data());
    EXPECT_EQ(actions, want[t]) << "t " << t;
    env.step(actions.data());
  }
  EXPECT_EQ(env.agent_cells(), (std::vector<Cell>{{0, 2}, {0, 4}}));

  env.reset_to(grid, agents, goals);
  const SolvedEpisode g = play_greedy(env, nullptr);
  EXPECT_EQ(g.goals_found, 2);
  EXPECT_FALSE(g.success);
  EXPECT_EQ(g.length, 8);
  EXPECT_EQ(g.collisions, 10);
  EXPECT_DOUBLE_EQ(g.episode_return, -8.0);
  EXPECT_EQ(g.makespan, -1);

  env.reset_to(grid, agents, goals);
  const SolvedEpisode p = play_planner(env, PlannerOptions{}, nullptr);
  EXPECT_TRUE(p.success);
  EXPECT_EQ(p.collisions, 0);
  EXPECT_EQ(p.makespan, 4);
  EXPECT_EQ(p.length, 4);
}

// No reachable goal: stay.
TEST(Greedy, StaysWhenNoGoalIsReachable) {
  GapEnv env(hand_config(1, 1, 5));
  env.reset_to(grid_from_strings({"..#.."}, "split"), {{0, 0}}, {{0, 4}});
  int32_t action = -1;
  greedy_actions(env, &action);
  EXPECT_EQ(action, kStay);
}

}  // namespace
}  // namespace areq
