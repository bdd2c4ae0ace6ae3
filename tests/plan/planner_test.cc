// The centralized planner (plan/planner.h) on hand-built maps with a known optimum, and
// on generated episodes: every plan, executed by the environment, has zero collisions.
#include "plan/planner.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "env/gap_env.h"
#include "env/grid.h"

namespace areq {
namespace {

struct Executed {
  int collisions = 0;
  int makespan = -1;     // the step after which every goal was collected, or -1
  bool followed = true;  // every agent was where the plan said after every step
};

// Plays `plan` in a GapEnv started on (grid, agents, goals); stops when the env ends or the plan
// is over.
Executed execute(const Grid& grid, const std::vector<Cell>& agents, const std::vector<Cell>& goals,
                 const Plan& plan, int episode_limit = 200) {
  ScenarioConfig c;
  c.name = "planner_test";
  c.n_agents = static_cast<int>(agents.size());
  c.n_goals = static_cast<int>(goals.size());
  c.episode_limit = episode_limit;
  GapEnv env(c);
  env.reset_to(grid, agents, goals);
  Executed out;
  std::vector<int32_t> actions(agents.size());
  for (int t = 0; !env.done() && t < plan.length(); ++t) {
    for (size_t a = 0; a < agents.size(); ++a)
      actions[a] = plan.action(grid, static_cast<int>(a), t);
    out.collisions += env.step(actions.data()).collisions;
    for (size_t a = 0; a < agents.size(); ++a) {
      const auto& p = plan.paths[a];
      out.followed &= grid.index(env.agent_cells()[a]) == p[std::min<size_t>(t + 1, p.size() - 1)];
    }
    if (env.goals_remaining() == 0 && out.makespan < 0) out.makespan = env.t();
  }
  return out;
}

// Conflicts in the paths themselves, over the whole plan (agents stay on their last cell), by
// direct comparison: two agents on one cell, or two agents trading cells in one step. The env
// run above stops once every goal is collected; this also checks what comes after.
int plan_conflicts(const Plan& plan) {
  auto at = [&](size_t a, int t) {
    const auto& p = plan.paths[a];
    return p[std::min<size_t>(static_cast<size_t>(t), p.size() - 1)];
  };
  int conflicts = 0;
  for (int t = 0; t <= plan.length(); ++t)
    for (size_t a = 0; a < plan.paths.size(); ++a)
      for (size_t b = a + 1; b < plan.paths.size(); ++b) {
        conflicts += at(a, t) == at(b, t);
        conflicts += t > 0 && at(a, t) == at(b, t - 1) && at(b, t) == at(a, t - 1) &&
                     at(a, t) != at(a, t - 1);
      }
  return conflicts;
}

// A plus-shaped map: both agents start at the ends of two arms, both goals lie at the ends of the
// other two, and every path goes through the centre (3,3), three steps from either start. Each
// tour alone takes 6 steps, but only one agent can be on the centre at t = 3; the other gets there
// at t = 4 at the earliest (following the first out of it) and arrives at t = 7. Optimum: 7.
TEST(Planner, CrossingAtAChokepointCostsExactlyOneStep) {
  const Grid grid = grid_from_strings(
      {"###.###", "###.###", "###.###", ".......", "###.###", "###.###", "###.###"}, "plus");
  const std::vector<Cell> agents = {{3, 0}, {0, 3}}, goals = {{3, 6}, {6, 3}};
  const Plan plan = plan_paths(grid, agents, goals, PlannerOptions{});
  EXPECT_EQ(plan.tour_bound, 6);
  EXPECT_TRUE(plan.bound_exact);
  ASSERT_TRUE(plan.complete);
  EXPECT_EQ(plan.makespan, 7);
  const Executed e = execute(grid, agents, goals, plan);
  EXPECT_EQ(plan_conflicts(plan), 0);
  EXPECT_EQ(e.collisions, 0);
  EXPECT_TRUE(e.followed);
  EXPECT_EQ(e.makespan, 7);
}

// A corridor with a branch: agent 0 at (1,2), agent 1 right behind it at (1,1). The only split
// with makespan 5 sends agent 0 to the corridor's end (1,7) (5 steps) and agent 1 down the branch
// to (4,3) (5 steps, through (1,2) at t = 1, the step agent 0 leaves it); the other split needs 6.
// Agent 1 has no slack: it must follow agent 0 with no gap, which the env allows. Both tours are
// 5 long, so agent 0 is planned first and agent 1 plans around it: the first priority order
// reaches the optimum, 5 (were following forbidden, agent 1 would arrive at 6 and only the
// reverse order, agent 1 pushing agent 0 ahead of it, would reach 5).
TEST(Planner, FollowsThroughACorridor) {
  const Grid grid = grid_from_strings(
      {"#########", "#.......#", "###.#####", "###.#####", "###.#####", "#########"}, "branch");
  const std::vector<Cell> agents = {{1, 2}, {1, 1}}, goals = {{1, 7}, {4, 3}};
  const Plan plan = plan_paths(grid, agents, goals, PlannerOptions{});
  EXPECT_EQ(plan.tour_bound, 5);
  EXPECT_EQ(plan.lower_bound, 5);
  ASSERT_TRUE(plan.complete);
  EXPECT_EQ(plan.makespan, 5);
  EXPECT_EQ(plan.orders_tried, 1);
  EXPECT_EQ(plan.paths[1][1], grid.index(1, 2));  // following at once
  const Executed e = execute(grid, agents, goals, plan);
  EXPECT_EQ(plan_conflicts(plan), 0);
  EXPECT_EQ(e.collisions, 0);
  EXPECT_TRUE(e.followed);
  EXPECT_EQ(e.makespan, 5);
}

// A goal that no agent can reach (a walled-off cell) is left out: the plan collects the rest and
// says it is incomplete.
TEST(Planner, UnreachableGoalsMakeAnIncompletePlan) {
  const Grid grid = grid_from_strings({".....", "#####", "..#.."}, "split");
  const Plan plan = plan_paths(grid, {{0, 0}}, {{0, 4}, {2, 3}}, PlannerOptions{});
  EXPECT_FALSE(plan.complete);
  EXPECT_EQ(plan.makespan, -1);
  ASSERT_EQ(plan.assignment.tours.size(), 1u);
  EXPECT_EQ(plan.assignment.tours[0], (std::vector<int>{0}));  // the caller's goal id
  EXPECT_EQ(plan.paths[0].back(), grid.index(0, 4));
}

TEST(Planner, RejectsABadOrderBudget) {
  PlannerOptions o;
  o.max_orders = 0;
  try {
    plan_paths(grid_from_strings({"..."}, "row"), {{0, 0}}, {{0, 2}}, o);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_orders = 0, expected >= 1"), std::string::npos);
  }
}

// Generated episodes, from roomy to crowded: the env executes every plan exactly (zero
// collisions), complete plans collect every goal at their makespan, never before the lower bound.
TEST(Planner, GeneratedEpisodesExecuteWithoutCollisions) {
  struct Case {
    int n_agents, n_goals, size, episodes;
  };
  int delayed = 0, reordered = 0;
  for (const Case k : {Case{4, 10, 20, 40}, Case{2, 4, 10, 30}, Case{8, 12, 8, 40},
                       Case{12, 10, 8, 40}, Case{8, 20, 40, 4}}) {
    ScenarioConfig c;
    c.n_agents = k.n_agents;
    c.n_goals = k.n_goals;
    c.maze.size_min = c.maze.size_max = k.size;
    c.episode_limit = 400;
    GapEnv env(c);
    for (int e = 0; e < k.episodes; ++e) {
      env.reset(1000 + e);
      SCOPED_TRACE(std::to_string(k.n_agents) + " agents, " + std::to_string(k.n_goals) +
                   " goals, size " + std::to_string(k.size) + ", seed " + std::to_string(1000 + e));
      const Plan plan =
          plan_paths(env.grid(), env.agent_cells(), env.goal_cells(), PlannerOptions{});
      const Executed x = execute(env.grid(), env.agent_cells(), env.goal_cells(), plan);
      EXPECT_EQ(x.collisions, 0);
      EXPECT_TRUE(x.followed);
      EXPECT_EQ(plan_conflicts(plan), 0);
      if (plan.complete) {
        EXPECT_EQ(x.makespan, plan.makespan);
        EXPECT_GE(plan.makespan, plan.lower_bound);
        EXPECT_GE(plan.makespan, plan.tour_bound);
        delayed += plan.makespan > plan.tour_bound;
      }
      reordered += plan.orders_tried > 1;
    }
  }
  // The crowded cases exercise the reservation table and the re-ordering.
  EXPECT_GT(delayed, 0);
  EXPECT_GT(reordered, 0);
}

}  // namespace
}  // namespace areq
