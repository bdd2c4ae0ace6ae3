// BFS distance fields per goal.
#include "plan/distance_table.h"

#include <algorithm>

namespace areq {

DistanceTable::DistanceTable(const Grid& grid, const std::vector<Cell>& goals)
    : n_goals_(static_cast<int>(goals.size())), num_cells_(grid.num_cells()) {
  fields_.resize(static_cast<size_t>(n_goals_) * num_cells_);
  std::vector<int32_t> dist, queue;
  for (int k = 0; k < n_goals_; ++k) {
    goal_cells_.push_back(grid.index(goals[k]));
    bfs_distance_field(grid, goals[k], dist, queue);
    std::copy(dist.begin(), dist.end(), fields_.begin() + static_cast<size_t>(k) * num_cells_);
  }
}

}  // namespace areq
