// Scenario validation and spec (DESIGN §2).
#include "env/scenario.h"

#include <cmath>
#include <sstream>

namespace areq {

namespace {

template <typename T>
std::string show(const T& value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

template <typename T>
void require(bool ok, const std::string& source, const std::string& key, const T& value,
             const std::string& expected) {
  if (!ok) {
    throw ConfigError(source + ": " + key + " = " + show(value) + " is invalid: expected " +
                      expected);
  }
}

}  // namespace

void validate_scenario(const ScenarioConfig& c, const std::string& src) {
  require(c.n_agents >= 1, src, "n_agents", c.n_agents, "an integer >= 1");
  require(c.n_agents <= 4096, src, "n_agents", c.n_agents, "at most 4096");
  require(c.n_goals >= 1, src, "n_goals", c.n_goals, "an integer >= 1");
  require(c.fov >= 3 && c.fov % 2 == 1, src, "fov", c.fov, "an odd integer >= 3");
  require(c.fov <= 63, src, "fov", c.fov, "at most 63");
  require(c.max_local_goals >= 1, src, "max_local_goals", c.max_local_goals, "an integer >= 1");
  // Bounds that keep every buffer size (EnvSpec's int products) far inside int's range.
  require(c.max_local_goals <= 4096, src, "max_local_goals", c.max_local_goals, "at most 4096");
  require(c.n_goals <= 1000000, src, "n_goals", c.n_goals, "at most 1000000");
  require(static_cast<long>(c.n_agents) * c.n_goals <= (1L << 24), src, "n_agents * n_goals",
          static_cast<long>(c.n_agents) * c.n_goals, "at most 16777216 (the state's size)");
  if (c.goal_dist_unit != "diagonal" && c.goal_dist_unit != "view_radius")
    throw ConfigError(src + ": goal_dist_unit = '" + c.goal_dist_unit +
                      "' is invalid: expected diagonal or view_radius");
  if (c.goal_dist_metric != "euclidean" && c.goal_dist_metric != "geodesic")
    throw ConfigError(src + ": goal_dist_metric = '" + c.goal_dist_metric +
                      "' is invalid: expected euclidean or geodesic");
  if (c.move_hints_paths != "map" && c.move_hints_paths != "view")
    throw ConfigError(src + ": move_hints_paths = '" + c.move_hints_paths +
                      "' is invalid: expected map or view");
  require(c.episode_limit >= 1, src, "episode_limit", c.episode_limit, "an integer >= 1");
  require(c.episode_limit <= 100000, src, "episode_limit", c.episode_limit, "at most 100000");
  require(std::isfinite(c.reward_step), src, "reward_step", c.reward_step, "a finite number");
  require(std::isfinite(c.reward_goal), src, "reward_goal", c.reward_goal, "a finite number");
  require(std::isfinite(c.reward_collision), src, "reward_collision", c.reward_collision,
          "a finite number");
  require(c.max_map_attempts >= 1, src, "max_map_attempts", c.max_map_attempts, "an integer >= 1");
  if (!c.map_file.empty()) return;  // the generator parameters are unused

  const MazeParams& m = c.maze;
  require(m.size_min >= 1, src, "size_min", m.size_min, "an integer >= 1");
  require(m.size_max >= m.size_min, src, "size_max", m.size_max,
          "an integer >= size_min (" + show(m.size_min) + ")");
  require(m.size_max <= 2000, src, "size_max", m.size_max, "at most 2000");
  require(m.density_min >= 0.0 && m.density_min <= 1.0, src, "density_min", m.density_min,
          "a number in [0, 1]");
  require(m.density_max >= m.density_min && m.density_max <= 1.0, src, "density_max", m.density_max,
          "a number in [density_min, 1]");
  require(m.wall_components_min >= 1, src, "wall_components_min", m.wall_components_min,
          "an integer >= 1");
  require(m.wall_components_max >= m.wall_components_min, src, "wall_components_max",
          m.wall_components_max, "an integer >= wall_components_min");
  require(m.go_straight >= 0.0 && m.go_straight <= 1.0, src, "go_straight", m.go_straight,
          "a number in [0, 1]");
  // The cells with both coordinates odd are never walls; those and the cells between them are
  // the most the generator can leave free.
  const int side = maze_side(m.size_min);
  const long interior = static_cast<long>(side - 2) * (side - 2);
  const long needed = static_cast<long>(c.n_agents) + c.n_goals;
  require(needed <= interior, src, "n_agents + n_goals", needed,
          "at most the " + show(interior) + " interior cells of the smallest map (size_min " +
              show(m.size_min) + " gives side " + show(side) + ")");
}

EnvSpec make_spec(const ScenarioConfig& c) {
  EnvSpec s;
  s.n_agents = c.n_agents;
  s.n_goals = c.n_goals;
  s.fov = c.fov;
  s.view_radius = c.fov / 2;
  s.goal_dist_counts = c.goal_dist_counts;
  s.teammate_offsets = c.teammate_offsets;
  s.goal_dist_move_hints = c.goal_dist_move_hints;
  s.max_local_goals = c.max_local_goals;
  s.episode_limit = c.episode_limit;
  return s;
}

}  // namespace areq
