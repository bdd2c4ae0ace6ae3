// Goal assignment (plan/assignment.h): the exact DP against brute force over every
// assignment and visiting order, the heuristic against the DP, the lower bound, hand examples.
#include "plan/assignment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <vector>

#include "env/grid.h"
#include "env/maze_generator.h"
#include "env/rng.h"
#include "plan/distance_table.h"

namespace areq {
namespace {

// Brute force: every map goal -> agent, every order of each agent's goals. Returns the least
// makespan and, among the assignments reaching it, the least total.
std::pair<int32_t, int64_t> brute_force(const TourCosts& c) {
  std::pair<int32_t, int64_t> best{kInfCost + 1, 0};
  std::vector<int> owner(static_cast<size_t>(c.n_goals), 0);
  while (true) {
    int32_t makespan = 0;
    int64_t total = 0;
    for (int a = 0; a < c.n_agents; ++a) {
      std::vector<int> mine;
      for (int j = 0; j < c.n_goals; ++j)
        if (owner[j] == a) mine.push_back(j);
      int32_t cheapest = mine.empty() ? 0 : kInfCost + 1;
      do {  // mine is sorted: next_permutation walks every order
        if (!mine.empty()) cheapest = std::min(cheapest, c.tour_cost(a, mine));
      } while (std::next_permutation(mine.begin(), mine.end()));
      makespan = std::max(makespan, cheapest);
      total += cheapest;
    }
    if (makespan < best.first || (makespan == best.first && total < best.second))
      best = {makespan, total};
    int j = 0;  // next assignment (base n_agents counter)
    while (j < c.n_goals && ++owner[j] == c.n_agents) owner[j++] = 0;
    if (j == c.n_goals) break;
  }
  return best;
}

// Costs from a generated maze with random distinct agent and goal cells.
TourCosts maze_costs(uint64_t seed, int n_agents, int n_goals, int size = 10) {
  MazeParams p;
  p.size_min = p.size_max = size;
  p.density_min = 0.2;
  p.density_max = 0.4;
  Rng rng(seed);
  const Grid grid = generate_maze(p, rng);
  std::vector<int> cells = largest_free_component(grid);
  for (size_t i = 0; i < static_cast<size_t>(n_agents + n_goals); ++i)
    std::swap(cells[i], cells[i + rng.below(cells.size() - i)]);
  std::vector<Cell> agents, goals;
  for (int i = 0; i < n_agents; ++i) agents.push_back(grid.cell(cells[i]));
  for (int k = 0; k < n_goals; ++k) goals.push_back(grid.cell(cells[n_agents + k]));
  return TourCosts::from_table(DistanceTable(grid, goals), grid, agents);
}

void expect_valid(const TourCosts& c, const Assignment& a) {
  ASSERT_EQ(a.tours.size(), static_cast<size_t>(c.n_agents));
  std::vector<int> seen(static_cast<size_t>(c.n_goals), 0);
  int32_t makespan = 0;
  int64_t total = 0;
  for (int i = 0; i < c.n_agents; ++i) {
    for (int j : a.tours[i]) ++seen[j];
    EXPECT_EQ(a.costs[i], c.tour_cost(i, a.tours[i]));
    makespan = std::max(makespan, a.costs[i]);
    total += a.costs[i];
  }
  for (int j = 0; j < c.n_goals; ++j) EXPECT_EQ(seen[j], 1) << "goal " << j;
  EXPECT_EQ(a.makespan, makespan);
  EXPECT_EQ(a.total, total);
}

TEST(Assignment, ExactMatchesBruteForceOnRandomMazes) {
  for (uint64_t seed = 0; seed < 40; ++seed) {
    const int n = 1 + static_cast<int>(seed % 3), g = 1 + static_cast<int>(seed % 6);
    const TourCosts c = maze_costs(seed, n, g);
    SCOPED_TRACE("seed " + std::to_string(seed) + " n " + std::to_string(n) + " g " +
                 std::to_string(g));
    const Assignment a = assign_exact(c);
    expect_valid(c, a);
    const auto [makespan, total] = brute_force(c);
    EXPECT_EQ(a.makespan, makespan);
    EXPECT_EQ(a.total, total);  // the least total among the min-max assignments
    EXPECT_TRUE(a.optimal);
  }
}

// A corridor "........." (one row, 9 cells): agents at columns 0 and 8, goals at 2, 3 and 6.
// By hand: agent 0 walks 0 -> 2 -> 3 (3 steps), agent 1 walks 8 -> 6 (2 steps): makespan 3,
// total 5. Any other split is longer: agent 1 taking goal 3 too needs 5 steps.
TEST(Assignment, HandExampleOnACorridor) {
  const Grid grid = grid_from_strings({"........."}, "corridor");
  const std::vector<Cell> goals = {{0, 2}, {0, 3}, {0, 6}};
  const TourCosts c = TourCosts::from_table(DistanceTable(grid, goals), grid, {{0, 0}, {0, 8}});
  const Assignment a = assign_exact(c);
  EXPECT_EQ(a.makespan, 3);
  EXPECT_EQ(a.total, 5);
  EXPECT_EQ(a.tours[0], (std::vector<int>{0, 1}));
  EXPECT_EQ(a.tours[1], (std::vector<int>{2}));
  EXPECT_EQ(assign_heuristic(c, AssignmentOptions{}).makespan, 3);
}

// More agents than goals: idle agents get empty tours; no goals at all gives makespan 0.
TEST(Assignment, IdleAgentsAndNoGoals) {
  const TourCosts c = maze_costs(3, 4, 2);
  const Assignment a = assign_exact(c);
  expect_valid(c, a);
  int busy = 0;
  for (const auto& t : a.tours) busy += !t.empty();
  EXPECT_LE(busy, 2);
  const TourCosts none = maze_costs(3, 2, 0);
  EXPECT_EQ(assign_exact(none).makespan, 0);
  EXPECT_EQ(assign_heuristic(none, AssignmentOptions{}).makespan, 0);
  EXPECT_EQ(assignment_lower_bound(none), 0);
}

TEST(Assignment, ExactRefusesTooManyGoals) {
  TourCosts c;
  c.n_agents = 1;
  c.n_goals = 21;
  try {
    assign_exact(c);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("21 goals, expected at most 20"), std::string::npos)
        << e.what();
  }
}

// The heuristic is a valid assignment, never below the optimum, and on the default scenario's
// size (4 agents, 10 goals) equal to it on most instances; the cheap bound never exceeds it.
TEST(Assignment, HeuristicAndLowerBoundAgainstTheExactOptimum) {
  int equal = 0, runs = 0;
  for (uint64_t seed = 100; seed < 130; ++seed, ++runs) {
    const TourCosts c = maze_costs(seed, 4, 10, 20);
    const Assignment exact = assign_exact(c);
    const Assignment heur = assign_heuristic(c, AssignmentOptions{});
    expect_valid(c, heur);
    EXPECT_GE(heur.makespan, exact.makespan) << "seed " << seed;
    EXPECT_FALSE(heur.optimal);
    equal += heur.makespan == exact.makespan;
    EXPECT_LE(assignment_lower_bound(c), exact.makespan) << "seed " << seed;
  }
  EXPECT_GE(equal, runs * 9 / 10);
  // Larger teams: the bound stays below the heuristic's makespan.
  for (uint64_t seed = 200; seed < 205; ++seed) {
    const TourCosts c = maze_costs(seed, 8, 20, 30);
    const Assignment heur = assign_heuristic(c, AssignmentOptions{});
    expect_valid(c, heur);
    EXPECT_LE(assignment_lower_bound(c), heur.makespan);
  }
}

// assign_goals picks the DP within its limits and the heuristic beyond them.
TEST(Assignment, AssignGoalsChoosesBySize) {
  const TourCosts c = maze_costs(7, 3, 8);
  AssignmentOptions o;
  EXPECT_TRUE(assign_goals(c, o).optimal);
  o.exact_max_goals = 7;
  EXPECT_FALSE(assign_goals(c, o).optimal);
}

TEST(Assignment, ReorderTourFindsTheBestOrder) {
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const TourCosts c = maze_costs(seed + 50, 1, 6);
    std::vector<int> tour(6);
    std::iota(tour.begin(), tour.end(), 0);
    std::vector<int> perm = tour;
    int32_t best = kInfCost;
    do best = std::min(best, c.tour_cost(0, perm));
    while (std::next_permutation(perm.begin(), perm.end()));
    std::reverse(tour.begin(), tour.end());
    EXPECT_EQ(reorder_tour_exactly(c, 0, tour), best);
    EXPECT_EQ(c.tour_cost(0, tour), best);
  }
}

}  // namespace
}  // namespace areq
