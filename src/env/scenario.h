// A GAP scenario: every parameter of one environment configuration (paper §4, DESIGN §2), its
// validation, and the spec (observation/state shapes) that follows from it before any env exists.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "env/maze_generator.h"

namespace areq {

// A user error in a configuration value: the message names the key and the bad value.
class ConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct ScenarioConfig {
  std::string name = "default";
  int n_agents = 4;
  int n_goals = 10;
  MazeParams maze;
  // When set, every episode uses this fixed map (MovingAI or plain text) instead of the generator.
  std::string map_file;
  int fov = 11;  // field of view side, odd; view radius R = fov / 2
  int max_local_goals = 16;
  // The unit of goal_dist's distances: "diagonal" (the grid's diagonal, DESIGN §2) or
  // "view_radius" (R = fov / 2, the unit of the local goals' coordinates; not in the paper).
  std::string goal_dist_unit = "diagonal";
  // Which distance goal_dist reports per sector: "euclidean" (paper §4.3, DESIGN §2) or
  // "geodesic" (the maze path length from the agent, the state's BFS fields; the nearest goal of
  // a sector by that length; not in the paper: an experiment on what out-of-view goals cost).
  std::string goal_dist_metric = "euclidean";
  // Not in the paper, off by default (docs/environment.md, "Extra global observations"): append
  // to goal_dist, per sector, the number of uncollected goals / n_goals ...
  bool goal_dist_counts = false;
  // ... and, per other agent in index order, its offset (drow, dcol) in goal_dist's unit.
  bool teammate_offsets = false;
  // ... and, per sector and per move (up, down, left, right), +1 when the move shortens the maze
  // path to the sector's nearest goal, -1 when it lengthens it, 0 when the move is blocked (a wall
  // or the grid's edge) or the sector has no reachable nearest goal.
  bool goal_dist_move_hints = false;
  // Which paths the hints follow: "map" (the maze path over the whole map, the state's BFS
  // fields; the goal is the one goal_dist reports) or "view" (the path inside the FOV, computed
  // from the agent's own local map: walls and the window's edge block; the goal is the sector's
  // nearest visible goal by that path, and a sector without one gives 0s).
  std::string move_hints_paths = "map";
  int episode_limit = 50;
  double reward_step = -1.0;
  double reward_goal = 5.0;
  double reward_collision = -1.0;
  // Attempts to draw a map whose largest free component holds n_agents + n_goals cells.
  int max_map_attempts = 100;
};

// Throws ConfigError naming the first key whose value is impossible. `source` prefixes messages
// (e.g. the YAML file name).
void validate_scenario(const ScenarioConfig& config, const std::string& source = "scenario");

inline constexpr int kNumActions = 5;  // 0 stay, 1 up, 2 down, 3 left, 4 right
inline constexpr int kNumSectors = 8;
inline constexpr int kNumMoves = 4;          // the actions other than stay
inline constexpr int kLocalMapChannels = 2;  // obstacles, other agents
inline constexpr int kStateMapChannels = 3;  // obstacles, other agents, goals

// Shapes of everything an env writes, per env (DESIGN §2). All arrays are row-major float32
// except local_goals_count (int32).
struct EnvSpec {
  int n_agents = 0;
  int n_goals = 0;
  int fov = 0;
  int view_radius = 0;
  int max_local_goals = 0;
  int episode_limit = 0;
  int n_actions = kNumActions;
  bool goal_dist_counts = false;  // ScenarioConfig's extras, which widen goal_dist
  bool teammate_offsets = false;
  bool goal_dist_move_hints = false;

  int fov_cells() const { return fov * fov; }
  // Per agent.
  int local_map_size() const { return kLocalMapChannels * fov_cells(); }  // [2, fov, fov]
  int local_goals_size() const { return 2 * max_local_goals; }            // [K, 2]
  // [8], + 8 sector counts, + 2 (n - 1) teammate offsets, + 8 x 4 move hints.
  int goal_dist_size() const {
    return kNumSectors + (goal_dist_counts ? kNumSectors : 0) +
           (teammate_offsets ? 2 * (n_agents - 1) : 0) +
           (goal_dist_move_hints ? kNumSectors * kNumMoves : 0);
  }
  // Per env: state = [s_geodesic (n*g), s_map (n*3*fov*fov)].
  int state_geodesic_size() const { return n_agents * n_goals; }
  int state_map_size() const { return n_agents * kStateMapChannels * fov_cells(); }
  int state_size() const { return state_geodesic_size() + state_map_size(); }
};

EnvSpec make_spec(const ScenarioConfig& config);

}  // namespace areq
