// Reservation table and space-time A* (see space_time_astar.h).
#include "plan/space_time_astar.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace areq {

namespace {
constexpr int32_t kNever = std::numeric_limits<int32_t>::max();
}

ReservationTable::ReservationTable(int num_cells, int horizon)
    : cells_(num_cells),
      horizon_(horizon),
      occ_(static_cast<size_t>(horizon + 2) * num_cells, 0),
      last_used_(static_cast<size_t>(num_cells), -1),
      parked_from_(static_cast<size_t>(num_cells), kNever) {}

void ReservationTable::clear() {
  for (size_t i : touched_) occ_[i] = 0;
  touched_.clear();
  std::fill(last_used_.begin(), last_used_.end(), -1);
  std::fill(parked_from_.begin(), parked_from_.end(), kNever);
}

void ReservationTable::reserve(int agent, const std::vector<int>& path) {
  if (path.empty() || static_cast<int>(path.size()) > horizon_ + 1) {
    throw std::logic_error("ReservationTable::reserve: path of " + std::to_string(path.size()) +
                           " cells, expected 1.." + std::to_string(horizon_ + 1));
  }
  for (size_t t = 0; t < path.size(); ++t) {
    const size_t i = t * cells_ + path[t];
    occ_[i] = agent + 1;
    touched_.push_back(i);
    last_used_[path[t]] = std::max<int32_t>(last_used_[path[t]], static_cast<int32_t>(t));
  }
  parked_from_[path.back()] = static_cast<int32_t>(path.size() - 1);
}

SpaceTimeAStar::SpaceTimeAStar(const Grid& grid, int horizon)
    : grid_(grid), cells_(grid.num_cells()), horizon_(horizon) {
  neighbours_.resize(static_cast<size_t>(cells_));
  const int dr[5] = {0, -1, 1, 0, 0}, dc[5] = {0, 0, 0, -1, 1};
  for (int i = 0; i < cells_; ++i) {
    const Cell c = grid.cell(i);
    if (grid.blocked(c)) continue;
    for (int a = 0; a < 5; ++a)
      if (!grid.blocked(c.row + dr[a], c.col + dc[a]))
        neighbours_[i].push_back(grid.index(c.row + dr[a], c.col + dc[a]));
  }
  stamp_.assign(static_cast<size_t>(horizon + 1) * cells_, 0);
  parent_.assign(static_cast<size_t>(horizon + 1) * cells_, -1);
}

bool SpaceTimeAStar::to_goal(const ReservationTable& table, int start, int t0, int goal_cell,
                             const int32_t* heuristic, std::vector<int>& path) {
  return search(table, start, t0, goal_cell, heuristic, path);
}

bool SpaceTimeAStar::to_parking(const ReservationTable& table, int start, int t0,
                                std::vector<int>& path) {
  return search(table, start, t0, -1, nullptr, path);
}

// A* on (cell, t) with f = t + h (h = 0 for parking, which makes it a breadth-first search in
// time). Every state's cost is its time, so a state is final when first generated.
bool SpaceTimeAStar::search(const ReservationTable& table, int start, int t0, int goal_cell,
                            const int32_t* heuristic, std::vector<int>& path) {
  path.clear();
  if (t0 > horizon_) return false;
  if (++search_id_ == 0) {  // wrapped: forget every old stamp
    std::fill(stamp_.begin(), stamp_.end(), 0);
    search_id_ = 1;
  }
  auto h = [&](int cell) { return heuristic ? heuristic[cell] : 0; };
  // Min-heap on f, then the later t first (deeper nodes reach the goal sooner).
  auto worse = [](const Node& a, const Node& b) { return a.f != b.f ? a.f > b.f : a.t < b.t; };
  heap_.clear();
  const size_t s0 = static_cast<size_t>(t0) * cells_ + start;
  stamp_[s0] = search_id_;
  parent_[s0] = -1;
  heap_.push_back({t0 + h(start), t0, start});
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), worse);
    const Node node = heap_.back();
    heap_.pop_back();
    ++expanded_;
    const bool done = goal_cell >= 0 ? node.cell == goal_cell : table.can_park(node.cell, node.t);
    if (done) {
      path.resize(static_cast<size_t>(node.t - t0 + 1));
      int cell = node.cell;
      for (int t = node.t; t >= t0; --t) {
        path[t - t0] = cell;
        cell = parent_[static_cast<size_t>(t) * cells_ + cell];
      }
      return true;
    }
    if (node.t >= horizon_) continue;
    const int t1 = node.t + 1;
    for (int next : neighbours_[node.cell]) {
      const size_t i = static_cast<size_t>(t1) * cells_ + next;
      if (stamp_[i] == search_id_) continue;
      if (heuristic && heuristic[next] < 0) continue;  // cannot reach the goal from there
      if (!table.move_free(node.cell, next, node.t)) continue;
      stamp_[i] = search_id_;
      parent_[i] = node.cell;
      heap_.push_back({t1 + h(next), t1, next});
      std::push_heap(heap_.begin(), heap_.end(), worse);
    }
  }
  return false;
}

}  // namespace areq
