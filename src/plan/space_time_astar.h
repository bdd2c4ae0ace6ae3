// Space-time A* over a reservation table, for prioritized multi-agent path planning.
//
// The reservation table holds the paths of the agents planned so far. A move of a later agent
// from cell u to cell v during step t -> t+1 is allowed only when it cannot collide under the
// environment's rules (DESIGN §2, gap_env.h):
//  - vertex: no planned agent is on v at t+1 (this also covers two movers into one cell and
//    moving into the cell of an agent that stays, rules 2 and 4);
//  - swap: no planned agent moves v -> u during the same step (rule 3);
//  - following an agent that leaves v during the step is allowed, as in the env.
// The plan itself never moves into a wall (rule 1). A path without vertex and swap conflicts
// therefore executes with zero collisions: no move is ever blocked, so no block cascades.
// An agent whose path has ended stays on its last cell for ever ("parked"), as agents do in the
// env; a path may only end on a cell that no planned agent visits at or after that time.
#pragma once

#include <cstdint>
#include <vector>

#include "env/grid.h"

namespace areq {

class ReservationTable {
 public:
  // Times 0..horizon are represented; nothing is reserved beyond except parked cells.
  ReservationTable(int num_cells, int horizon);

  int horizon() const { return horizon_; }
  void clear();
  // Reserves `path` (grid cell index at t = 0..size-1) for `agent`; it parks on the last cell.
  void reserve(int agent, const std::vector<int>& path);

  // Nobody is on `cell` at time t.
  bool vertex_free(int cell, int t) const {
    return t < parked_from_[cell] && occ_[static_cast<size_t>(t) * cells_ + cell] == 0;
  }
  // The move from -> to during t -> t+1 conflicts with nobody (vertex and swap).
  bool move_free(int from, int to, int t) const {
    if (!vertex_free(to, t + 1)) return false;
    if (from == to) return true;
    const int32_t other = occ_[static_cast<size_t>(t) * cells_ + to];
    return other == 0 || occ_[static_cast<size_t>(t + 1) * cells_ + from] != other;
  }
  // An agent may end its path on `cell` at time t: nobody uses the cell at t or later.
  bool can_park(int cell, int t) const { return last_used_[cell] < t && parked_from_[cell] > t; }

 private:
  int cells_ = 0;
  int horizon_ = 0;
  std::vector<int32_t> occ_;          // [t][cell]: agent + 1, or 0
  std::vector<int32_t> last_used_;    // per cell: the last t it is reserved, or -1
  std::vector<int32_t> parked_from_;  // per cell: from this t on an agent stays there for ever
  std::vector<size_t> touched_;       // occ_ entries to clear
};

class SpaceTimeAStar {
 public:
  SpaceTimeAStar(const Grid& grid, int horizon);

  // The earliest arrival at `goal_cell` from (start, t0): `path` gets the cells at t0..T
  // (start first). `heuristic` is the BFS distance to the goal for every cell. False when no
  // conflict-free path arrives by the horizon.
  bool to_goal(const ReservationTable& table, int start, int t0, int goal_cell,
               const int32_t* heuristic, std::vector<int>& path);
  // The earliest (cell, T) reachable from (start, t0) where the agent can stay for ever
  // (ReservationTable::can_park); `path` gets the cells at t0..T. False when there is none.
  bool to_parking(const ReservationTable& table, int start, int t0, std::vector<int>& path);

  int64_t expanded() const { return expanded_; }

 private:
  struct Node {
    int32_t f, t, cell;
  };
  bool search(const ReservationTable& table, int start, int t0, int goal_cell,
              const int32_t* heuristic, std::vector<int>& path);

  const Grid& grid_;
  int cells_ = 0;
  int horizon_ = 0;
  std::vector<std::vector<int>> neighbours_;  // per cell: itself (wait) and free 4-neighbours
  std::vector<uint32_t> stamp_;               // [t][cell]: search id when generated
  std::vector<int32_t> parent_;               // [t][cell]: previous cell
  std::vector<Node> heap_;
  uint32_t search_id_ = 0;
  int64_t expanded_ = 0;
};

}  // namespace areq
