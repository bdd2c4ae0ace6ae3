// Goal assignment for the centralized planner: split the goals among the agents as
// ordered tours (open paths from each agent's start), minimising the makespan = the longest tour
// in BFS steps, then the total length. Collisions are ignored here (the space-time planner
// handles them), so the exact optimum is a lower bound on the makespan of any solver: whoever
// first reaches a goal collects it, and each agent's trajectory visits the goals it collected.
//  - assign_exact: subset dynamic programming (Held-Karp path costs for every goal subset, then a
//    min-max partition over agents, then the least total length among the min-max partitions);
//    O(2^g g^2 + n 3^g), used up to ~12 goals.
//  - assign_heuristic: greedy min-max insertion, then local search on (makespan, number of tours
//    that long, total length): relocate and swap goals, exact re-ordering of short tours, exact
//    re-split (assign_exact) of a longest tour with another; then large neighbourhood search
//    that re-splits regions of nearby tours exactly.
//  - assignment_lower_bound: a cheap lower bound on the optimal makespan for any size.
#pragma once

#include <cstdint>
#include <vector>

#include "env/grid.h"
#include "plan/distance_table.h"

namespace areq {

// A tour cost that no feasible tour reaches (a goal in another connected component).
inline constexpr int32_t kInfCost = 1 << 24;

// Path lengths between agent starts and goals, kInfCost where no path exists.
struct TourCosts {
  int n_agents = 0;
  int n_goals = 0;
  std::vector<int32_t> start;    // [agent][goal]
  std::vector<int32_t> between;  // [goal][goal]

  static TourCosts from_table(const DistanceTable& table, const Grid& grid,
                              const std::vector<Cell>& agents);
  int32_t from_start(int agent, int goal) const {
    return start[static_cast<size_t>(agent) * n_goals + goal];
  }
  int32_t leg(int from, int to) const { return between[static_cast<size_t>(from) * n_goals + to]; }
  // Length of agent `agent` walking to the goals of `tour` in order (0 for an empty tour).
  int32_t tour_cost(int agent, const std::vector<int>& tour) const;
};

struct Assignment {
  std::vector<std::vector<int>> tours;  // per agent, goal ids in visiting order
  std::vector<int32_t> costs;           // per agent, tour_cost
  int32_t makespan = 0;                 // max of costs
  int64_t total = 0;                    // sum of costs
  bool optimal = false;                 // makespan proven minimal (assign_exact)
};

struct AssignmentOptions {
  int exact_max_goals = 12;          // assign_exact up to this many goals
  int64_t exact_max_work = 1 << 27;  // ... and while n_agents * 3^g stays below this
  int local_search_passes = 100;     // cap on improving passes of the heuristic
  // Exact re-splits (assign_exact) of tour groups holding at most group_max_goals goals: a
  // longest tour with each other tour, and, for lns_iterations rounds of large neighbourhood
  // search, regions of up to region_max_agents tours grown from a longest tour.
  int group_max_goals = 10;
  int region_max_agents = 6;
  int lns_iterations = 30;
  uint64_t lns_seed = 0x6c6e73;  // its random stream ("lns"), so assignments are deterministic
};

Assignment assign_exact(const TourCosts& costs);
Assignment assign_heuristic(const TourCosts& costs, const AssignmentOptions& options);
// assign_exact when the options allow it, else assign_heuristic.
Assignment assign_goals(const TourCosts& costs, const AssignmentOptions& options);

// max(the farthest goal from its nearest start, ceil(minimum spanning forest of the goals
// rooted at the starts / n_agents)): no assignment has a smaller makespan.
int32_t assignment_lower_bound(const TourCosts& costs);

// The best visiting order of `goals` for one agent (exact for up to 12 goals, else the order is
// kept); returns its cost.
int32_t reorder_tour_exactly(const TourCosts& costs, int agent, std::vector<int>& goals);

}  // namespace areq
