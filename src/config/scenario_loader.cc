// Scenario YAML loading and overrides (DESIGN §2; STYLE 4).
#include "config/scenario_loader.h"

#include "common/file_io.h"
#include "config/yaml_values.h"
#include "env/strings.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#ifndef AREQ_SOURCE_CONFIG_DIR
#define AREQ_SOURCE_CONFIG_DIR ""
#endif

namespace areq {

namespace fs = std::filesystem;

namespace {

// A number, or [min, max].
template <typename T, typename Parse>
void as_range(const YAML::Node& v, const std::string& source, const std::string& key, T& lo, T& hi,
              Parse parse) {
  if (v.IsSequence()) {
    if (v.size() != 2)
      throw ConfigError(source + ": " + key + " = " + yaml_text(v) +
                        " is invalid: expected a number or a list [min, max]");
    lo = parse(v[0], source, key);
    hi = parse(v[1], source, key);
  } else {
    lo = hi = parse(v, source, key);
  }
}

int as_int(const YAML::Node& v, const std::string& source, const std::string& key) {
  const int64_t value = yaml_int(v, source, key);
  if (value < -2147483647LL || value > 2147483647LL)
    throw ConfigError(source + ": " + key + " = " + yaml_text(v) +
                      " is invalid: expected a 32-bit integer");
  return static_cast<int>(value);
}
double as_double(const YAML::Node& v, const std::string& source, const std::string& key) {
  return yaml_double(v, source, key);
}
std::string as_string(const YAML::Node& v, const std::string& source, const std::string& key) {
  return yaml_string(v, source, key);
}

}  // namespace

const std::vector<std::string>& scenario_keys() {
  static const std::vector<std::string> keys = {"name",
                                                "n_agents",
                                                "n_goals",
                                                "size",
                                                "density",
                                                "wall_components",
                                                "go_straight",
                                                "map_file",
                                                "fov",
                                                "max_local_goals",
                                                "goal_dist_unit",
                                                "goal_dist_metric",
                                                "goal_dist_counts",
                                                "teammate_offsets",
                                                "goal_dist_move_hints",
                                                "move_hints_paths",
                                                "episode_limit",
                                                "reward_step",
                                                "reward_goal",
                                                "reward_collision",
                                                "max_map_attempts"};
  return keys;
}

void set_scenario_key(ScenarioConfig& c, const std::string& key, const YAML::Node& v,
                      const std::string& src) {
  MazeParams& m = c.maze;
  if (key == "name")
    c.name = as_string(v, src, key);
  else if (key == "n_agents")
    c.n_agents = as_int(v, src, key);
  else if (key == "n_goals")
    c.n_goals = as_int(v, src, key);
  else if (key == "size")
    as_range(v, src, key, m.size_min, m.size_max, as_int);
  else if (key == "density")
    as_range(v, src, key, m.density_min, m.density_max, as_double);
  else if (key == "wall_components")
    as_range(v, src, key, m.wall_components_min, m.wall_components_max, as_int);
  else if (key == "go_straight")
    m.go_straight = as_double(v, src, key);
  else if (key == "map_file")
    c.map_file = v.IsNull() ? "" : as_string(v, src, key);
  else if (key == "fov")
    c.fov = as_int(v, src, key);
  else if (key == "max_local_goals")
    c.max_local_goals = as_int(v, src, key);
  else if (key == "goal_dist_unit")
    c.goal_dist_unit = as_string(v, src, key);
  else if (key == "goal_dist_metric")
    c.goal_dist_metric = as_string(v, src, key);
  else if (key == "goal_dist_counts")
    c.goal_dist_counts = yaml_bool(v, src, key);
  else if (key == "teammate_offsets")
    c.teammate_offsets = yaml_bool(v, src, key);
  else if (key == "goal_dist_move_hints")
    c.goal_dist_move_hints = yaml_bool(v, src, key);
  else if (key == "move_hints_paths")
    c.move_hints_paths = as_string(v, src, key);
  else if (key == "episode_limit")
    c.episode_limit = as_int(v, src, key);
  else if (key == "reward_step")
    c.reward_step = as_double(v, src, key);
  else if (key == "reward_goal")
    c.reward_goal = as_double(v, src, key);
  else if (key == "reward_collision")
    c.reward_collision = as_double(v, src, key);
  else if (key == "max_map_attempts")
    c.max_map_attempts = as_int(v, src, key);
  else {
    throw ConfigError(src + ": unknown scenario key '" + key +
                      "' (known keys: " + join(scenario_keys()) + ")");
  }
}

void apply_scenario_override(ScenarioConfig& config, const std::string& assignment) {
  std::string key;
  const YAML::Node value = parse_set_value(assignment, key);
  set_scenario_key(config, key, value, "--set");
}

ScenarioConfig load_scenario_file(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError("cannot open scenario file '" + path + "'");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  ScenarioConfig config;
  config.name = fs::path(path).stem().string();
  if (root.IsNull()) return config;
  if (!root.IsMap()) throw ConfigError(path + ": expected a mapping of scenario keys");
  for (const auto& item : root) {
    const std::string key = yaml_key(item.first, path);
    set_scenario_key(config, key, item.second, path);
  }
  if (!config.map_file.empty() && fs::path(config.map_file).is_relative()) {
    const fs::path beside = fs::path(path).parent_path() / config.map_file;
    std::error_code ec;  // a name the file system refuses (e.g. too long) is simply not there
    if (fs::exists(beside, ec)) config.map_file = beside.string();
  }
  return config;
}

bool is_config_path(const std::string& s) {
  auto ends_with = [&](const std::string& suffix) {
    return s.size() >= suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  return s.find('/') != std::string::npos || ends_with(".yaml") || ends_with(".yml");
}

std::vector<std::string> known_configs(const std::string& subdir) {
  std::vector<std::string> known;
  for (const auto& dir : config_dirs()) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(fs::path(dir) / subdir, ec))
      if (entry.path().extension() == ".yaml") known.push_back(entry.path().stem().string());
  }
  std::sort(known.begin(), known.end());
  known.erase(std::unique(known.begin(), known.end()), known.end());
  return known;
}

std::vector<std::string> known_scenarios() { return known_configs("scenarios"); }

std::string find_config_file(const std::string& name_or_path, const std::string& what,
                             const std::string& subdir,
                             const std::function<std::vector<std::string>()>& known) {
  if (is_config_path(name_or_path)) {
    if (!is_existing_file(name_or_path))
      throw ConfigError("cannot open " + what + " file '" + name_or_path + "'");
    return name_or_path;
  }
  for (const auto& dir : config_dirs()) {
    const fs::path candidate = fs::path(dir) / subdir / (name_or_path + ".yaml");
    if (is_existing_file(candidate)) return candidate.string();
  }
  throw ConfigError("unknown " + what + " '" + name_or_path + "': not a file, and not one of [" +
                    join(known()) + "]");
}

namespace {
std::string& installed_config_dir() {
  static std::string dir;
  return dir;
}
}  // namespace

void set_installed_config_dir(const std::string& dir) { installed_config_dir() = dir; }

std::vector<std::string> config_dirs() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("AREQ_CONFIG_DIR"); env && *env) dirs.emplace_back(env);
  dirs.emplace_back("configs");
  if (!installed_config_dir().empty()) dirs.push_back(installed_config_dir());
  if (std::string(AREQ_SOURCE_CONFIG_DIR).size() > 0) dirs.emplace_back(AREQ_SOURCE_CONFIG_DIR);
  return dirs;
}

ScenarioConfig load_scenario(const std::string& name_or_path,
                             const std::vector<std::string>& overrides) {
  const std::string path = find_config_file(name_or_path, "scenario", "scenarios", known_scenarios);
  ScenarioConfig config = load_scenario_file(path);
  for (const auto& o : overrides) apply_scenario_override(config, o);
  validate_scenario(config, path);
  return config;
}

std::string scenario_to_yaml(const ScenarioConfig& c) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << c.name;
  e << YAML::Key << "n_agents" << YAML::Value << c.n_agents;
  e << YAML::Key << "n_goals" << YAML::Value << c.n_goals;
  e << YAML::Key << "size" << YAML::Value << YAML::Flow << YAML::BeginSeq << c.maze.size_min
    << c.maze.size_max << YAML::EndSeq;
  e << YAML::Key << "density" << YAML::Value << YAML::Flow << YAML::BeginSeq
    << shortest_double_text(c.maze.density_min) << shortest_double_text(c.maze.density_max)
    << YAML::EndSeq;
  e << YAML::Key << "wall_components" << YAML::Value << YAML::Flow << YAML::BeginSeq
    << c.maze.wall_components_min << c.maze.wall_components_max << YAML::EndSeq;
  e << YAML::Key << "go_straight" << YAML::Value << shortest_double_text(c.maze.go_straight);
  e << YAML::Key << "map_file" << YAML::Value << c.map_file;
  e << YAML::Key << "fov" << YAML::Value << c.fov;
  e << YAML::Key << "max_local_goals" << YAML::Value << c.max_local_goals;
  e << YAML::Key << "goal_dist_unit" << YAML::Value << c.goal_dist_unit;
  e << YAML::Key << "goal_dist_metric" << YAML::Value << c.goal_dist_metric;
  e << YAML::Key << "goal_dist_counts" << YAML::Value << c.goal_dist_counts;
  e << YAML::Key << "teammate_offsets" << YAML::Value << c.teammate_offsets;
  e << YAML::Key << "goal_dist_move_hints" << YAML::Value << c.goal_dist_move_hints;
  e << YAML::Key << "move_hints_paths" << YAML::Value << c.move_hints_paths;
  e << YAML::Key << "episode_limit" << YAML::Value << c.episode_limit;
  e << YAML::Key << "reward_step" << YAML::Value << shortest_double_text(c.reward_step);
  e << YAML::Key << "reward_goal" << YAML::Value << shortest_double_text(c.reward_goal);
  e << YAML::Key << "reward_collision" << YAML::Value << shortest_double_text(c.reward_collision);
  e << YAML::Key << "max_map_attempts" << YAML::Value << c.max_map_attempts;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace areq
