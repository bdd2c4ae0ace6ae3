// Naive GAP observations and state: A* per agent-goal pair, per-cell bounds checks, atan2
// sectors, and with goal_dist_metric: geodesic one more A* per agent-goal pair for the sector
// distances (see naive_observation.h). Deliberately simple; correctness over speed.
#include "bench/naive_observation.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <queue>
#include <vector>

namespace areq {

int astar_distance(const Grid& grid, Cell from, Cell to) {
  if (grid.blocked(from) || grid.blocked(to)) return -1;
  const int n = grid.num_cells();
  std::vector<int> g(static_cast<size_t>(n), -1);
  std::vector<char> closed(static_cast<size_t>(n), 0);
  auto h = [&](int idx) {
    const Cell c = grid.cell(idx);
    return std::abs(c.row - to.row) + std::abs(c.col - to.col);
  };
  using Entry = std::pair<int, int>;  // (f, cell); min-heap
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  const int start = grid.index(from), goal = grid.index(to);
  g[start] = 0;
  open.emplace(h(start), start);
  const int dr[4] = {-1, 1, 0, 0}, dc[4] = {0, 0, -1, 1};
  while (!open.empty()) {
    const int idx = open.top().second;
    open.pop();
    if (closed[idx]) continue;
    if (idx == goal) return g[idx];
    closed[idx] = 1;
    const Cell c = grid.cell(idx);
    for (int d = 0; d < 4; ++d) {
      const int r = c.row + dr[d], col = c.col + dc[d];
      if (grid.blocked(r, col)) continue;
      const int next = grid.index(r, col);
      if (closed[next]) continue;
      if (g[next] < 0 || g[idx] + 1 < g[next]) {
        g[next] = g[idx] + 1;
        open.emplace(g[next] + h(next), next);
      }
    }
  }
  return -1;
}

namespace {

// Sector from the angle of atan2(-drow, dcol) in degrees in [0, 360); sector k = [45k, 45k+45).
// The small nudge puts exact multiples of 45 degrees, which atan2 may return as 44.999..., in
// the sector they start; no integer offset's angle lies within 1e-7 degrees of a boundary
// without being on it.
int naive_sector(int drow, int dcol) {
  double deg = std::atan2(-static_cast<double>(drow), static_cast<double>(dcol)) * 180.0 / M_PI;
  if (deg < 0) deg += 360.0;
  int s = static_cast<int>(std::floor((deg + 1e-7) / 45.0));
  return s >= 8 ? 0 : s;
}

}  // namespace

void write_observations_naive(const GapEnv& env, const ObsOut& out) {
  const EnvSpec& s = env.spec();
  const Grid& grid = env.grid();
  const int F = s.fov, R = s.view_radius, K = s.max_local_goals;
  const auto& agents = env.agent_cells();
  const auto& goals = env.goal_cells();
  const auto& collected = env.goal_collected();
  // goal_dist's unit and metric (scenario keys goal_dist_unit, goal_dist_metric).
  const double unit =
      env.config().goal_dist_unit == "view_radius"
          ? double(R)
          : std::sqrt(double(grid.rows()) * grid.rows() + double(grid.cols()) * grid.cols());
  const bool by_path = env.config().goal_dist_metric == "geodesic";

  for (int i = 0; i < s.n_agents; ++i) {
    const Cell me = agents[i];
    // Local map and the state map's three channels, cell by cell.
    std::vector<float> view(static_cast<size_t>(kStateMapChannels) * F * F, 0.0f);
    for (int y = 0; y < F; ++y) {
      for (int x = 0; x < F; ++x) {
        const int r = me.row + y - R, c = me.col + x - R;
        view[y * F + x] = grid.blocked(r, c) ? 1.0f : 0.0f;
        for (int j = 0; j < s.n_agents; ++j)
          if (j != i && agents[j].row == r && agents[j].col == c) view[F * F + y * F + x] = 1.0f;
        for (int k = 0; k < s.n_goals; ++k)
          if (!collected[k] && goals[k].row == r && goals[k].col == c)
            view[2 * F * F + y * F + x] = 1.0f;
      }
    }
    if (out.local_map)
      std::copy(view.begin(), view.begin() + 2 * F * F, out.local_map + i * s.local_map_size());
    if (out.state)
      std::copy(view.begin(), view.end(),
                out.state + s.state_geodesic_size() + i * kStateMapChannels * F * F);

    // Local goals (nearest first, ties by goal id) and sector distances, scanning every goal.
    std::vector<std::pair<int, int>> in_view;
    std::vector<double> best(kNumSectors, -1.0);
    std::vector<int> best_goal(kNumSectors, -1);
    std::vector<int> in_sector(kNumSectors, 0);
    for (int k = 0; k < s.n_goals; ++k) {
      if (collected[k]) continue;
      const int dr = goals[k].row - me.row, dc = goals[k].col - me.col;
      // A goal the agent cannot reach has no path length and is never a sector's nearest.
      const double dist = by_path ? double(astar_distance(grid, me, goals[k]))
                                  : std::sqrt(double(dr) * dr + double(dc) * dc);
      const int sec = naive_sector(dr, dc);
      if (dist >= 0 && (best[sec] < 0 || dist < best[sec])) {
        best[sec] = dist;
        best_goal[sec] = k;
      }
      in_sector[sec] += 1;
      if (std::abs(dr) <= R && std::abs(dc) <= R) in_view.emplace_back(dr * dr + dc * dc, k);
    }
    std::sort(in_view.begin(), in_view.end());
    const int shown = std::min<int>(K, static_cast<int>(in_view.size()));
    if (out.local_goals_count) out.local_goals_count[i] = shown;
    if (out.local_goals) {
      float* row = out.local_goals + i * s.local_goals_size();
      for (int q = 0; q < K; ++q) {
        row[2 * q] = q < shown ? float(goals[in_view[q].second].row - me.row) / float(R) : 0.0f;
        row[2 * q + 1] = q < shown ? float(goals[in_view[q].second].col - me.col) / float(R) : 0.0f;
      }
    }
    if (out.goal_dist) {
      std::vector<float> row;  // nearest per sector, then the optional extras (EnvSpec)
      for (int sec = 0; sec < kNumSectors; ++sec)
        row.push_back(best[sec] < 0 ? -1.0f : static_cast<float>(best[sec] / unit));
      if (s.goal_dist_counts)
        for (int sec = 0; sec < kNumSectors; ++sec)
          row.push_back(static_cast<float>(in_sector[sec]) / static_cast<float>(s.n_goals));
      if (s.teammate_offsets)
        for (int j = 0; j < s.n_agents; ++j)
          if (j != i) {
            row.push_back(static_cast<float>(double(agents[j].row - me.row) / unit));
            row.push_back(static_cast<float>(double(agents[j].col - me.col) / unit));
          }
      const int move_dr[4] = {-1, 1, 0, 0}, move_dc[4] = {0, 0, -1, 1};  // up, down, left, right
      if (s.goal_dist_move_hints && env.config().move_hints_paths == "view") {
        // The agent's window as a grid of its own (cells off the map are walls, the window's
        // edge is the grid's edge); A* inside it from the centre and from each move's cell.
        std::vector<std::string> rows(F, std::string(F, '.'));
        for (int y = 0; y < F; ++y)
          for (int x = 0; x < F; ++x)
            if (view[y * F + x] != 0.0f) rows[y][x] = '#';
        const Grid window = grid_from_strings(rows, "naive window");
        const Cell centre{R, R};
        std::vector<int> best_len(kNumSectors, -1);
        std::vector<Cell> best_cell(kNumSectors, centre);
        for (int k = 0; k < s.n_goals; ++k) {
          const int dr = goals[k].row - me.row, dc = goals[k].col - me.col;
          if (collected[k] || std::abs(dr) > R || std::abs(dc) > R) continue;
          const Cell at{dr + R, dc + R};
          const int len = astar_distance(window, centre, at);
          const int sec = naive_sector(dr, dc);
          if (len >= 0 && (best_len[sec] < 0 || len < best_len[sec])) {
            best_len[sec] = len;
            best_cell[sec] = at;
          }
        }
        for (int sec = 0; sec < kNumSectors; ++sec)
          for (int a = 0; a < 4; ++a) {
            const Cell next{R + move_dr[a], R + move_dc[a]};
            const int len = best_len[sec] < 0 ? -1 : astar_distance(window, next, best_cell[sec]);
            row.push_back(len < 0 ? 0.0f : static_cast<float>(best_len[sec] - len));
          }
      } else if (s.goal_dist_move_hints) {
        // Per sector, per move up/down/left/right: how much nearer the sector's nearest goal
        // the move's cell is by A* path length than the agent's cell.
        for (int sec = 0; sec < kNumSectors; ++sec) {
          const int k = best_goal[sec];
          const int here = k < 0 ? -1 : astar_distance(grid, me, goals[k]);
          for (int a = 0; a < 4; ++a) {
            const Cell next{me.row + move_dr[a], me.col + move_dc[a]};
            const bool blocked = !grid.in_bounds(next.row, next.col) || grid.blocked(next);
            row.push_back(here < 0 || blocked
                              ? 0.0f
                              : static_cast<float>(here - astar_distance(grid, next, goals[k])));
          }
        }
      }
      std::copy(row.begin(), row.end(), out.goal_dist + i * s.goal_dist_size());
    }
  }

  // s_geodesic: one A* search per agent-goal pair.
  if (out.state) {
    for (int i = 0; i < s.n_agents; ++i)
      for (int k = 0; k < s.n_goals; ++k) {
        const int d = collected[k] ? -1 : astar_distance(grid, agents[i], goals[k]);
        out.state[i * s.n_goals + k] =
            d < 0 ? -1.0f : static_cast<float>(d) / static_cast<float>(geodesic_scale(grid));
      }
  }
}

}  // namespace areq
