// Shortest-path lengths for the reference solvers: one BFS distance field per goal
// over the static obstacle map (DESIGN §2, the same fields as s_geodesic), so agent->goal and
// goal->goal lengths are look-ups. Agents are ignored: these are lengths of paths on the map.
#pragma once

#include <cstdint>
#include <vector>

#include "env/distance_field.h"
#include "env/grid.h"

namespace areq {

class DistanceTable {
 public:
  DistanceTable(const Grid& grid, const std::vector<Cell>& goals);

  int n_goals() const { return n_goals_; }
  int num_cells() const { return num_cells_; }
  // BFS length from grid cell index `cell` to goal `goal`; kUnreachable when there is no path.
  int32_t to_goal(int cell, int goal) const {
    return fields_[static_cast<size_t>(goal) * num_cells_ + cell];
  }
  // The whole field of one goal (num_cells() entries), e.g. as an A* heuristic.
  const int32_t* field(int goal) const {
    return fields_.data() + static_cast<size_t>(goal) * num_cells_;
  }
  // BFS length from goal `from` to goal `to`.
  int32_t between(int from, int to) const { return to_goal(goal_cells_[from], to); }
  int goal_cell(int goal) const { return goal_cells_[goal]; }

 private:
  int n_goals_ = 0;
  int num_cells_ = 0;
  std::vector<int> goal_cells_;
  std::vector<int32_t> fields_;  // [goal][cell]
};

}  // namespace areq
