// The goal assignment and pathfinding (GAP) environment (paper §4, DESIGN §2): reset draws a
// maze and spawns agents and goals; step moves all agents at once under the collision rules,
// collects goals and returns the team reward; write_observations fills caller-owned buffers with
// every agent's observation and the centralized state.
//
// Collision rules (DESIGN §2), applied to the agents that chose to move:
//  1. a move into an obstacle or off the grid is blocked;
//  2. two or more agents moving into the same cell are all blocked;
//  3. two agents swapping cells are both blocked;
//  4. a move into a cell whose occupant ends the step there (it stayed or was blocked) is
//     blocked, repeated to a fixpoint (so blocks cascade down a queue of followers).
// Following an agent that moves away is allowed, so a closed rotation of four or more agents
// (e.g. around a 2x2 block) moves as a whole. A 3-cycle cannot occur: the 4-connected grid is
// bipartite, so every cycle of adjacent cells has even length. Each blocked agent counts one
// collision; an agent that chose `stay` never collides.
#pragma once

#include <cstdint>
#include <vector>

#include "env/grid.h"
#include "env/rng.h"
#include "env/scenario.h"

namespace areq {

enum Action : int32_t { kStay = 0, kUp = 1, kDown = 2, kLeft = 3, kRight = 4 };

// Where one env writes its outputs; each pointer addresses the env's own slice (shapes in
// EnvSpec). Any pointer may be null to skip that part.
struct ObsOut {
  float* local_map = nullptr;            // [n, 2, fov, fov]
  float* local_goals = nullptr;          // [n, K, 2]: (drow / R, dcol / R), nearest first
  int32_t* local_goals_count = nullptr;  // [n]
  float* goal_dist = nullptr;            // [n, goal_dist_size]: 8 distances + extras
  float* state = nullptr;                // [n*g + n*3*fov*fov]
};

// Owning storage for one env's outputs (tests, the CLI, single-env users).
struct ObsBuffers {
  explicit ObsBuffers(const EnvSpec& spec);
  ObsOut view();
  std::vector<float> local_map, local_goals, goal_dist, state;
  std::vector<int32_t> local_goals_count;
};

struct StepResult {
  double reward = 0.0;
  bool terminated = false;  // every goal collected
  bool truncated = false;   // episode_limit reached without termination (bootstrap through it)
  int goals_collected = 0;  // this step
  int collisions = 0;       // this step
};

class GapEnv {
 public:
  // Validates the config (throws ConfigError). Loads the map file, if any, once.
  explicit GapEnv(const ScenarioConfig& config);

  const ScenarioConfig& config() const { return config_; }
  const EnvSpec& spec() const { return spec_; }

  // Starts an episode fully determined by `episode_seed`: map (generated, or the fixed map),
  // then agent and goal cells drawn without repetition from the largest free component.
  void reset(uint64_t episode_seed);
  // Starts an episode on a given map and positions (hand-built tests, replays). Positions must be
  // free, distinct and in bounds; counts must match the scenario.
  void reset_to(const Grid& grid, const std::vector<Cell>& agents, const std::vector<Cell>& goals);

  // Applies one joint action (n_agents values in [0, 5)). Throws std::invalid_argument on an
  // out-of-range action and std::logic_error when the episode has ended.
  StepResult step(const int32_t* actions);

  void write_observations(const ObsOut& out) const;

  // Skip the per-goal BFS fields at reset (for the naive benchmark, which runs A* instead).
  // s_geodesic is then written as zeros by write_observations.
  void set_compute_distance_fields(bool on) { compute_fields_ = on; }

  // Episode state.
  const Grid& grid() const { return grid_; }
  uint64_t episode_seed() const { return episode_seed_; }
  int t() const { return t_; }
  bool done() const { return done_; }
  const std::vector<Cell>& agent_cells() const { return agents_; }
  const std::vector<Cell>& goal_cells() const { return goals_; }
  const std::vector<uint8_t>& goal_collected() const { return collected_; }
  int goals_remaining() const { return goals_remaining_; }
  // BFS path length from `cell` (a grid index) to goal `goal`; kUnreachable for blocked cells.
  int32_t geodesic(int cell, int goal) const {
    return geodesic_[static_cast<size_t>(cell) * spec_.n_goals + goal];
  }
  // The last step's events, in increasing id order.
  const std::vector<int>& last_collected() const { return last_collected_; }
  const std::vector<int>& last_collisions() const { return last_collisions_; }
  const std::vector<int32_t>& last_actions() const { return last_actions_; }

 private:
  void begin_episode();     // shared tail of reset and reset_to
  void compute_geodesic();  // one BFS per goal into geodesic_
  void write_agent_view(int agent, float* local_map, float* local_goals, int32_t* count,
                        float* goal_dist, float* state_map) const;
  // goal_dist_move_hints with move_hints_paths = view: the 32 values from BFS inside the
  // agent's window.
  void write_view_move_hints(Cell me, float* out) const;
  // BFS inside the FOV window around `me` from window cell `start` (y * fov + x): `dist` gets
  // [fov*fov] path lengths, kUnreachable for walls, off-grid cells and cells cut off inside the
  // window.
  void window_bfs(Cell me, int start, int32_t* dist) const;

  ScenarioConfig config_;
  EnvSpec spec_;
  bool goal_dist_in_view_radii_ = false;  // goal_dist_unit == "view_radius"
  bool goal_dist_geodesic_ = false;       // goal_dist_metric == "geodesic"
  bool move_hints_in_view_ = false;       // move_hints_paths == "view"
  Grid fixed_map_;                        // loaded from map_file, if any
  bool compute_fields_ = true;

  // Episode.
  Grid grid_;
  uint64_t episode_seed_ = 0;
  int t_ = 0;
  bool done_ = true;
  std::vector<Cell> agents_;
  std::vector<Cell> goals_;
  std::vector<uint8_t> collected_;
  int goals_remaining_ = 0;
  // Distance fields laid out [cell][goal], so one agent's n_goals distances are contiguous.
  std::vector<int32_t> geodesic_;

  // Per-cell look-ups, rebuilt at reset and kept up to date by step.
  std::vector<int32_t> occupant_;        // agent id + 1, or 0
  std::vector<int32_t> goal_at_;         // uncollected goal id, or -1
  std::vector<float> padded_obstacles_;  // (rows + 2R) x (cols + 2R), 1 = blocked or off-grid
  int padded_cols_ = 0;

  // Scratch space, sized at reset, so that step does not allocate.
  std::vector<int32_t> target_;  // target cell index per agent
  std::vector<uint8_t> moving_;  // 1 while the agent still moves this step
  std::vector<int32_t> claims_;  // per cell: number of movers targeting it
  std::vector<int32_t> bfs_queue_;
  std::vector<uint8_t> bfs_seen_;      // (rows + 2) x (cols + 2): blocked, off-grid or visited
  std::vector<int32_t> ring_to_cell_;  // (rows + 2) x (cols + 2) index -> grid index
  std::vector<int> last_collected_, last_collisions_;
  std::vector<int32_t> last_actions_;
  mutable std::vector<std::pair<int, int>> goal_scratch_;  // (squared distance, goal id)
  mutable std::vector<int32_t> window_dist_;   // [1 + kNumMoves][fov*fov], window_bfs results
  mutable std::vector<int32_t> window_queue_;  // [fov*fov]
};

// The divisor of s_geodesic's path lengths: rows + cols, the map's Manhattan extent, so that
// typical distances are O(0.1-1). DESIGN §2 divides by rows * cols, which made them ~0.04: next to
// the state's 0/1 map cells a mixer trained with Adam all but ignored them (docs/environment.md).
inline int geodesic_scale(const Grid& grid) { return grid.rows() + grid.cols(); }

// ASCII picture of the current episode: '#' wall, '.' free, '*' goal, agents as 0-9 then a-z
// then A-Z (beyond 62 agents: '@').
std::string render_ascii(const GapEnv& env);

}  // namespace areq
