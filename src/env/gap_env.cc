// GAP environment: reset, step (collision rules, goal collection, team reward; paper §4.1-4.2)
// and observations/state (paper §4.3-4.4, DESIGN §2).
#include "env/gap_env.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "env/distance_field.h"
#include "env/maze_generator.h"

namespace areq {

namespace {

const int kActionDr[kNumActions] = {0, -1, 1, 0, 0};
const int kActionDc[kNumActions] = {0, 0, 0, -1, 1};

// The 45-degree sector of offset (drow, dcol) from the agent, by the angle atan2(-drow, dcol)
// measured counter-clockwise from "right": sector k covers [k*45, (k+1)*45). Exact integer
// tests, so the boundaries (0, 45, 90, ... degrees) fall where the half-open intervals say.
int sector_of(int drow, int dcol) {
  const int x = dcol, y = -drow;                // y points up
  if (y >= 0 && x > 0) return y < x ? 0 : 1;    // [0, 90)
  if (x <= 0 && y > 0) return y > -x ? 2 : 3;   // [90, 180)
  if (y <= 0 && x < 0) return -y < -x ? 4 : 5;  // [180, 270)
  return x < -y ? 6 : 7;                        // [270, 360): x >= 0, y < 0
}

}  // namespace

ObsBuffers::ObsBuffers(const EnvSpec& spec)
    : local_map(static_cast<size_t>(spec.n_agents) * spec.local_map_size()),
      local_goals(static_cast<size_t>(spec.n_agents) * spec.local_goals_size()),
      goal_dist(static_cast<size_t>(spec.n_agents) * spec.goal_dist_size()),
      state(static_cast<size_t>(spec.state_size())),
      local_goals_count(static_cast<size_t>(spec.n_agents)) {}

ObsOut ObsBuffers::view() {
  return ObsOut{local_map.data(), local_goals.data(), local_goals_count.data(), goal_dist.data(),
                state.data()};
}

GapEnv::GapEnv(const ScenarioConfig& config) : config_(config), spec_(make_spec(config)) {
  validate_scenario(config_, "scenario '" + config_.name + "'");
  goal_dist_in_view_radii_ = config_.goal_dist_unit == "view_radius";
  goal_dist_geodesic_ = config_.goal_dist_metric == "geodesic";
  move_hints_in_view_ = config_.move_hints_paths == "view";
  window_dist_.resize(static_cast<size_t>(1 + kNumMoves) * spec_.fov_cells());
  window_queue_.resize(static_cast<size_t>(spec_.fov_cells()));
  if (!config_.map_file.empty()) fixed_map_ = load_map_file(config_.map_file);
  last_collected_.reserve(static_cast<size_t>(spec_.n_goals));
  last_collisions_.reserve(static_cast<size_t>(spec_.n_agents));
  last_actions_.assign(static_cast<size_t>(spec_.n_agents), kStay);
  goal_scratch_.reserve(static_cast<size_t>(spec_.n_goals));
}

void GapEnv::reset(uint64_t episode_seed) {
  Rng rng(episode_seed);
  const int needed = spec_.n_agents + spec_.n_goals;
  std::vector<int> component;
  for (int attempt = 0;; ++attempt) {
    grid_ = config_.map_file.empty() ? generate_maze(config_.maze, rng) : fixed_map_;
    component = largest_free_component(grid_);
    if (static_cast<int>(component.size()) >= needed) break;
    if (!config_.map_file.empty() || attempt + 1 >= config_.max_map_attempts) {
      throw std::runtime_error(
          "scenario '" + config_.name + "': n_agents + n_goals = " + std::to_string(needed) +
          " cells are needed but the largest free component holds only " +
          std::to_string(component.size()) +
          (config_.map_file.empty()
               ? " after " + std::to_string(config_.max_map_attempts) +
                     " generated maps (lower the density or the counts, or raise size_min)"
               : " on map '" + config_.map_file + "'"));
    }
  }
  // Partial Fisher-Yates: the first n + g entries become agents, then goals.
  for (int i = 0; i < needed; ++i) {
    const int j = i + static_cast<int>(rng.below(component.size() - i));
    std::swap(component[i], component[j]);
  }
  agents_.resize(static_cast<size_t>(spec_.n_agents));
  goals_.resize(static_cast<size_t>(spec_.n_goals));
  for (int i = 0; i < spec_.n_agents; ++i) agents_[i] = grid_.cell(component[i]);
  for (int k = 0; k < spec_.n_goals; ++k) goals_[k] = grid_.cell(component[spec_.n_agents + k]);
  episode_seed_ = episode_seed;
  begin_episode();
}

void GapEnv::reset_to(const Grid& grid, const std::vector<Cell>& agents,
                      const std::vector<Cell>& goals) {
  if (static_cast<int>(agents.size()) != spec_.n_agents ||
      static_cast<int>(goals.size()) != spec_.n_goals) {
    throw std::invalid_argument("reset_to: got " + std::to_string(agents.size()) + " agents and " +
                                std::to_string(goals.size()) + " goals, the scenario has " +
                                std::to_string(spec_.n_agents) + " and " +
                                std::to_string(spec_.n_goals));
  }
  std::vector<uint8_t> used(static_cast<size_t>(grid.num_cells()), 0);
  auto check = [&](const Cell& c, const std::string& what) {
    if (!grid.in_bounds(c.row, c.col) || grid.blocked(c)) {
      throw std::invalid_argument("reset_to: " + what + " at (" + std::to_string(c.row) + ", " +
                                  std::to_string(c.col) + ") is not a free cell of the grid");
    }
    if (used[grid.index(c)]++) {
      throw std::invalid_argument("reset_to: " + what + " at (" + std::to_string(c.row) + ", " +
                                  std::to_string(c.col) + ") shares its cell");
    }
  };
  for (size_t i = 0; i < agents.size(); ++i) check(agents[i], "agent " + std::to_string(i));
  for (size_t k = 0; k < goals.size(); ++k) check(goals[k], "goal " + std::to_string(k));
  grid_ = grid;
  agents_ = agents;
  goals_ = goals;
  episode_seed_ = 0;
  begin_episode();
}

void GapEnv::begin_episode() {
  const int cells = grid_.num_cells();
  const int R = spec_.view_radius;
  t_ = 0;
  done_ = false;
  collected_.assign(static_cast<size_t>(spec_.n_goals), 0);
  goals_remaining_ = spec_.n_goals;
  last_collected_.clear();
  last_collisions_.clear();
  std::fill(last_actions_.begin(), last_actions_.end(), kStay);

  occupant_.assign(static_cast<size_t>(cells), 0);
  for (int i = 0; i < spec_.n_agents; ++i) occupant_[grid_.index(agents_[i])] = i + 1;
  goal_at_.assign(static_cast<size_t>(cells), -1);
  for (int k = 0; k < spec_.n_goals; ++k) goal_at_[grid_.index(goals_[k])] = k;
  claims_.assign(static_cast<size_t>(cells), 0);
  target_.resize(static_cast<size_t>(spec_.n_agents));
  moving_.resize(static_cast<size_t>(spec_.n_agents));

  padded_cols_ = grid_.cols() + 2 * R;
  padded_obstacles_.assign(static_cast<size_t>(grid_.rows() + 2 * R) * padded_cols_, 1.0f);
  for (int r = 0; r < grid_.rows(); ++r)
    for (int c = 0; c < grid_.cols(); ++c)
      padded_obstacles_[static_cast<size_t>(r + R) * padded_cols_ + c + R] =
          grid_.blocked(r, c) ? 1.0f : 0.0f;

  if (compute_fields_) {
    compute_geodesic();
  } else {
    geodesic_.clear();
  }
}

// The same BFS as bfs_distance_field (distance_field.h), specialised for speed: it runs on a
// copy of the map with a one-cell blocked ring (no bounds checks, no divisions) and writes each
// distance straight into the [cell][goal] table.
void GapEnv::compute_geodesic() {
  const int rows = grid_.rows(), cols = grid_.cols(), g = spec_.n_goals;
  const int pc = cols + 2, padded = (rows + 2) * pc;
  geodesic_.assign(static_cast<size_t>(grid_.num_cells()) * g, kUnreachable);
  ring_to_cell_.assign(static_cast<size_t>(padded), -1);
  std::vector<uint8_t> blocked(static_cast<size_t>(padded), 1);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      blocked[(r + 1) * pc + c + 1] = grid_.blocked(r, c);
      ring_to_cell_[(r + 1) * pc + c + 1] = grid_.index(r, c);
    }
  bfs_queue_.resize(static_cast<size_t>(padded));
  const int offsets[4] = {-pc, pc, -1, 1};
  for (int k = 0; k < g; ++k) {
    bfs_seen_ = blocked;
    int32_t* queue = bfs_queue_.data();
    int head = 0, tail = 0;
    const int start = (goals_[k].row + 1) * pc + goals_[k].col + 1;
    bfs_seen_[start] = 1;
    queue[tail++] = start;
    // Level by level, so the distance is a counter rather than a per-cell array.
    for (int32_t level = 0; head < tail; ++level) {
      const int level_end = tail;
      for (; head < level_end; ++head) {
        const int p = queue[head];
        geodesic_[static_cast<size_t>(ring_to_cell_[p]) * g + k] = level;
        for (int d = 0; d < 4; ++d) {
          const int q = p + offsets[d];
          if (!bfs_seen_[q]) {
            bfs_seen_[q] = 1;
            queue[tail++] = q;
          }
        }
      }
    }
  }
}

StepResult GapEnv::step(const int32_t* actions) {
  if (done_) {
    throw std::logic_error("step() called on a finished episode (t = " + std::to_string(t_) +
                           "); call reset() first");
  }
  const int n = spec_.n_agents;
  for (int i = 0; i < n; ++i) {
    if (actions[i] < 0 || actions[i] >= kNumActions) {
      throw std::invalid_argument("action of agent " + std::to_string(i) + " is " +
                                  std::to_string(actions[i]) + ", expected an integer in [0, " +
                                  std::to_string(kNumActions) + ")");
    }
  }
  last_collected_.clear();
  last_collisions_.clear();

  // Targets, and rule 1 (obstacles and the grid's edge).
  for (int i = 0; i < n; ++i) {
    last_actions_[i] = actions[i];
    const Cell c = agents_[i];
    const int r = c.row + kActionDr[actions[i]], col = c.col + kActionDc[actions[i]];
    moving_[i] = actions[i] != kStay && !grid_.blocked(r, col);
    target_[i] = moving_[i] ? grid_.index(r, col) : grid_.index(c);
  }
  // Rule 2: several movers into one cell.
  for (int i = 0; i < n; ++i)
    if (moving_[i]) ++claims_[target_[i]];
  for (int i = 0; i < n; ++i)
    if (moving_[i] && claims_[target_[i]] > 1) moving_[i] = 2;  // mark, keep claims intact
  for (int i = 0; i < n; ++i) {
    if (moving_[i]) claims_[target_[i]] = 0;
    if (moving_[i] == 2) moving_[i] = 0;
  }
  // Rule 3: swaps.
  for (int i = 0; i < n; ++i) {
    if (!moving_[i]) continue;
    const int j = occupant_[target_[i]] - 1;
    if (j >= 0 && moving_[j] && target_[j] == grid_.index(agents_[i])) {
      moving_[i] = 0;
      moving_[j] = 0;
    }
  }
  // Rule 4: into a cell whose occupant ends the step there, to a fixpoint.
  for (bool changed = true; changed;) {
    changed = false;
    for (int i = 0; i < n; ++i) {
      if (!moving_[i]) continue;
      const int j = occupant_[target_[i]] - 1;
      if (j >= 0 && !moving_[j]) {
        moving_[i] = 0;
        changed = true;
      }
    }
  }

  // Move: vacate every mover's cell first, so followers and rotations land correctly.
  for (int i = 0; i < n; ++i)
    if (moving_[i]) occupant_[grid_.index(agents_[i])] = 0;
  for (int i = 0; i < n; ++i) {
    if (moving_[i]) {
      occupant_[target_[i]] = i + 1;
      agents_[i] = grid_.cell(target_[i]);
      const int goal = goal_at_[target_[i]];
      if (goal >= 0) {
        goal_at_[target_[i]] = -1;
        collected_[goal] = 1;
        --goals_remaining_;
        last_collected_.push_back(goal);
      }
    } else if (actions[i] != kStay) {
      last_collisions_.push_back(i);
    }
  }
  std::sort(last_collected_.begin(), last_collected_.end());

  ++t_;
  StepResult result;
  result.goals_collected = static_cast<int>(last_collected_.size());
  result.collisions = static_cast<int>(last_collisions_.size());
  result.reward = config_.reward_step + config_.reward_goal * result.goals_collected +
                  config_.reward_collision * result.collisions;
  result.terminated = goals_remaining_ == 0;
  result.truncated = !result.terminated && t_ >= spec_.episode_limit;
  done_ = result.terminated || result.truncated;
  return result;
}

void GapEnv::write_agent_view(int agent, float* local_map, float* local_goals, int32_t* count,
                              float* goal_dist, float* state_map) const {
  const int F = spec_.fov, R = spec_.view_radius, FF = F * F;
  const Cell me = agents_[agent];

  // Channels 0 (obstacles) and 1 (other agents) go to the local map, or straight into the
  // state map when only the state is wanted.
  float* view = local_map ? local_map : state_map;
  if (view) {
    const float* src = padded_obstacles_.data() + static_cast<size_t>(me.row) * padded_cols_ +
                       me.col;  // window's top-left in padded coordinates
    for (int r = 0; r < F; ++r)
      std::memcpy(view + r * F, src + r * padded_cols_, F * sizeof(float));
    float* others = view + FF;
    std::memset(others, 0, FF * sizeof(float));
    for (int j = 0; j < spec_.n_agents; ++j) {
      if (j == agent) continue;
      const int dr = agents_[j].row - me.row, dc = agents_[j].col - me.col;
      if (dr >= -R && dr <= R && dc >= -R && dc <= R) others[(dr + R) * F + dc + R] = 1.0f;
    }
  }

  // One pass over the uncollected goals: FOV candidates and the nearest goal per sector, by
  // squared Euclidean distance or (goal_dist_metric: geodesic) by maze path length.
  goal_scratch_.clear();
  const int32_t* my_paths = nullptr;  // path lengths from this agent's cell to every goal
  const bool map_hints = spec_.goal_dist_move_hints && !move_hints_in_view_;
  if (goal_dist && (goal_dist_geodesic_ || map_hints) && !compute_fields_)
    throw std::logic_error(
        "write_observations: goal_dist_metric = geodesic and goal_dist_move_hints need the "
        "distance fields, which set_compute_distance_fields(false) turned off");
  if (goal_dist && goal_dist_geodesic_)
    my_paths = geodesic_.data() + static_cast<size_t>(grid_.index(me)) * spec_.n_goals;
  float nearest[kNumSectors];
  int nearest_key[kNumSectors];   // squared distance or path length; -1: no goal in the sector
  int nearest_goal[kNumSectors];  // its goal id (the lowest id among equals)
  int in_sector[kNumSectors];     // uncollected goals per sector
  for (int s = 0; s < kNumSectors; ++s) nearest_key[s] = -1, nearest_goal[s] = -1, in_sector[s] = 0;
  for (int k = 0; k < spec_.n_goals; ++k) {
    if (collected_[k]) continue;
    const int dr = goals_[k].row - me.row, dc = goals_[k].col - me.col;
    const int d2 = dr * dr + dc * dc;
    const int s = sector_of(dr, dc);
    ++in_sector[s];
    const int key = my_paths ? my_paths[k] : d2;  // kUnreachable (-1) never becomes the nearest
    if (key >= 0 && (nearest_key[s] < 0 || key < nearest_key[s])) {
      nearest_key[s] = key;
      nearest_goal[s] = k;
    }
    if (dr >= -R && dr <= R && dc >= -R && dc <= R) goal_scratch_.emplace_back(d2, k);
  }
  if (goal_dist) {
    const double unit = goal_dist_in_view_radii_
                            ? static_cast<double>(R)
                            : std::sqrt(static_cast<double>(grid_.rows()) * grid_.rows() +
                                        static_cast<double>(grid_.cols()) * grid_.cols());
    for (int s = 0; s < kNumSectors; ++s) {
      const double d = my_paths ? double(nearest_key[s]) : std::sqrt(double(nearest_key[s]));
      nearest[s] = nearest_key[s] < 0 ? -1.0f : static_cast<float>(d / unit);
    }
    std::memcpy(goal_dist, nearest, sizeof(nearest));
    float* extra = goal_dist + kNumSectors;  // the optional extras, in the order of EnvSpec
    if (spec_.goal_dist_counts)
      for (int s = 0; s < kNumSectors; ++s)
        *extra++ = static_cast<float>(in_sector[s]) / static_cast<float>(spec_.n_goals);
    if (spec_.teammate_offsets) {
      for (int j = 0; j < spec_.n_agents; ++j) {
        if (j == agent) continue;
        *extra++ = static_cast<float>((agents_[j].row - me.row) / unit);
        *extra++ = static_cast<float>((agents_[j].col - me.col) / unit);
      }
    }
    if (spec_.goal_dist_move_hints && move_hints_in_view_) {
      write_view_move_hints(me, extra);
    } else if (spec_.goal_dist_move_hints) {
      const int here = grid_.index(me);
      for (int s = 0; s < kNumSectors; ++s) {
        const int k = nearest_goal[s];
        const int32_t d_here = k >= 0 ? geodesic(here, k) : kUnreachable;
        for (int a = 1; a <= kNumMoves; ++a) {
          const int r = me.row + kActionDr[a], c = me.col + kActionDc[a];
          // A free neighbour of a reachable cell is reachable, one step nearer or farther (the
          // grid is bipartite), so the hint is exactly +1 or -1.
          *extra++ = d_here == kUnreachable || grid_.blocked(r, c)
                         ? 0.0f
                         : static_cast<float>(d_here - geodesic(grid_.index(r, c), k));
        }
      }
    }
  }
  if (local_goals || count) {
    const int K = spec_.max_local_goals;
    const int shown = std::min<int>(K, static_cast<int>(goal_scratch_.size()));
    std::partial_sort(goal_scratch_.begin(), goal_scratch_.begin() + shown, goal_scratch_.end());
    if (count) *count = shown;
    if (local_goals) {
      const float radius = static_cast<float>(R);
      for (int q = 0; q < shown; ++q) {
        const Cell g = goals_[goal_scratch_[q].second];
        local_goals[2 * q] = static_cast<float>(g.row - me.row) / radius;
        local_goals[2 * q + 1] = static_cast<float>(g.col - me.col) / radius;
      }
      std::memset(local_goals + 2 * shown, 0, (K - shown) * 2 * sizeof(float));
    }
  }
  if (state_map) {
    if (view != state_map) std::memcpy(state_map, view, 2 * FF * sizeof(float));
    float* goals = state_map + 2 * FF;
    std::memset(goals, 0, FF * sizeof(float));
    for (const auto& [d2, k] : goal_scratch_) {
      (void)d2;
      goals[(goals_[k].row - me.row + R) * F + goals_[k].col - me.col + R] = 1.0f;
    }
  }
}

void GapEnv::window_bfs(Cell me, int start, int32_t* dist) const {
  const int F = spec_.fov, FF = F * F;
  // Window cell (y, x) is padded cell (me.row + y, me.col + x) (write_agent_view).
  const float* window =
      padded_obstacles_.data() + static_cast<size_t>(me.row) * padded_cols_ + me.col;
  auto blocked = [&](int y, int x) { return window[y * padded_cols_ + x] != 0.0f; };
  std::fill(dist, dist + FF, kUnreachable);
  if (blocked(start / F, start % F)) return;
  int32_t* queue = window_queue_.data();
  int head = 0, tail = 0;
  dist[start] = 0;
  queue[tail++] = start;
  while (head < tail) {
    const int p = queue[head++], y = p / F, x = p % F;
    for (int a = 1; a <= kNumMoves; ++a) {
      const int ny = y + kActionDr[a], nx = x + kActionDc[a];
      if (ny < 0 || ny >= F || nx < 0 || nx >= F || blocked(ny, nx)) continue;
      const int q = ny * F + nx;
      if (dist[q] != kUnreachable) continue;
      dist[q] = dist[p] + 1;
      queue[tail++] = q;
    }
  }
}

void GapEnv::write_view_move_hints(Cell me, float* out) const {
  const int F = spec_.fov, FF = F * F, R = spec_.view_radius, centre = R * F + R;
  // Path lengths inside the window from the agent's cell and from each neighbour (a move into a
  // wall leaves that table unreachable); the grid's paths are symmetric, so these are the
  // lengths to every visible goal.
  const int32_t* from_me = window_dist_.data();
  window_bfs(me, centre, window_dist_.data());
  for (int a = 1; a <= kNumMoves; ++a)
    window_bfs(me, centre + kActionDr[a] * F + kActionDc[a], window_dist_.data() + a * FF);
  // Per sector, the visible goal nearest by that path (lowest id among equals).
  int best_cell[kNumSectors], best_len[kNumSectors];
  for (int s = 0; s < kNumSectors; ++s) best_cell[s] = -1, best_len[s] = -1;
  for (int k = 0; k < spec_.n_goals; ++k) {
    if (collected_[k]) continue;
    const int dr = goals_[k].row - me.row, dc = goals_[k].col - me.col;
    if (dr < -R || dr > R || dc < -R || dc > R) continue;
    const int cell = (dr + R) * F + dc + R, len = from_me[cell];
    const int s = sector_of(dr, dc);
    if (len != kUnreachable && (best_len[s] < 0 || len < best_len[s]))
      best_len[s] = len, best_cell[s] = cell;
  }
  for (int s = 0; s < kNumSectors; ++s)
    for (int a = 1; a <= kNumMoves; ++a) {
      const int32_t next = best_cell[s] < 0 ? kUnreachable : window_dist_[a * FF + best_cell[s]];
      *out++ = next == kUnreachable ? 0.0f : static_cast<float>(best_len[s] - next);
    }
}

void GapEnv::write_observations(const ObsOut& out) const {
  const EnvSpec& s = spec_;
  float* state_map = out.state ? out.state + s.state_geodesic_size() : nullptr;
  for (int i = 0; i < s.n_agents; ++i) {
    write_agent_view(i, out.local_map ? out.local_map + i * s.local_map_size() : nullptr,
                     out.local_goals ? out.local_goals + i * s.local_goals_size() : nullptr,
                     out.local_goals_count ? out.local_goals_count + i : nullptr,
                     out.goal_dist ? out.goal_dist + i * s.goal_dist_size() : nullptr,
                     state_map ? state_map + i * kStateMapChannels * s.fov_cells() : nullptr);
  }
  if (out.state) {
    if (!compute_fields_) {
      throw std::logic_error(
          "write_observations: the state needs the distance fields, which "
          "set_compute_distance_fields(false) turned off");
    }
    const float scale = static_cast<float>(geodesic_scale(grid_));
    for (int i = 0; i < s.n_agents; ++i) {
      const int32_t* dist =
          geodesic_.data() + static_cast<size_t>(grid_.index(agents_[i])) * s.n_goals;
      float* geo = out.state + i * s.n_goals;
      for (int k = 0; k < s.n_goals; ++k)
        geo[k] =
            collected_[k] || dist[k] == kUnreachable ? -1.0f : static_cast<float>(dist[k]) / scale;
    }
  }
}

std::string render_ascii(const GapEnv& env) {
  std::vector<std::string> rows = env.grid().to_strings();
  const auto& goals = env.goal_cells();
  for (size_t k = 0; k < goals.size(); ++k)
    if (!env.goal_collected()[k]) rows[goals[k].row][goals[k].col] = '*';
  static const char kNames[] = "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ";
  const auto& agents = env.agent_cells();
  for (size_t i = 0; i < agents.size(); ++i)
    rows[agents[i].row][agents[i].col] = i < sizeof(kNames) - 1 ? kNames[i] : '@';
  std::string out;
  for (const auto& r : rows) out += r + "\n";
  return out;
}

}  // namespace areq
