// The centralized reference planner: full information, goals assigned as ordered tours
// (assignment.h), then collision-free paths by prioritized space-time A* over a reservation table
// honouring every collision rule of the environment (space_time_astar.h). Priority orders are
// re-planned while it helps: the agent that fails, or that collects the last goal, moves to the
// front, until the makespan reaches the assignment's makespan (a lower bound when the assignment
// is exact) or the order budget is spent.
#pragma once

#include <cstdint>
#include <vector>

#include "env/grid.h"
#include "plan/assignment.h"

namespace areq {

struct PlannerOptions {
  AssignmentOptions assignment;
  int max_orders = 16;  // priority orders tried per plan
  // The last time step a path may use. 0: 2 * tour_bound + rows + cols, doubled (twice at
  // most) when no priority order finds paths within it.
  int horizon = 0;
};

struct Plan {
  // Per agent, the grid cell index at t = 0..size-1; afterwards the agent stays where it is.
  std::vector<std::vector<int>> paths;
  bool complete = false;   // every goal is visited by some path
  int32_t makespan = -1;   // the step at which the last goal is first visited (complete plans)
  int32_t tour_bound = 0;  // the assignment's makespan (its tours ignoring collisions)
  // No solver can collect every goal sooner: the exact assignment's makespan when it was
  // computed (bound_exact), else assignment_lower_bound.
  int32_t lower_bound = 0;
  bool bound_exact = false;
  int orders_tried = 0;
  Assignment assignment;

  // The action (0 stay, 1 up, 2 down, 3 left, 4 right) of `agent` during step t -> t+1.
  int32_t action(const Grid& grid, int agent, int t) const;
  int length() const;  // the longest path's number of steps
};

// Plans for `agents` to collect `goals` on `grid` (positions distinct and free). Goals that no
// agent can reach are left out of the assignment (the plan is then incomplete).
Plan plan_paths(const Grid& grid, const std::vector<Cell>& agents, const std::vector<Cell>& goals,
                const PlannerOptions& options);

}  // namespace areq
