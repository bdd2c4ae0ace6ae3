// Scenario configs (config/scenario_loader.h, env/scenario.h; STYLE 4): the named scenarios load
// with their documented values, and bad configs fail with messages naming the key and value.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "common/files.h"
#include "config/scenario_loader.h"
#include "config/yaml_values.h"
#include "env/gap_env.h"

namespace areq {
namespace {

const std::string kData = AREQ_TEST_DATA_DIR;

::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

// The message of the ConfigError that `f` throws ("" and a failure when none).
template <typename F>
std::string config_error(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw something other than ConfigError: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no ConfigError thrown";
  return "";
}

// Writes `text` to a YAML file unique to the running test and returns its path.
std::string write_yaml(const std::string& text, const std::string& suffix = "") {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string path = ::testing::TempDir() + "areq_" + info->test_suite_name() + "_" +
                           info->name() + suffix + ".yaml";
  std::ofstream(path) << text;
  return path;
}

std::string override_error(const std::vector<std::string>& overrides) {
  return config_error([&] { load_scenario("default", overrides); });
}

// The four named scenarios with the values their YAML files (and docs) give.
TEST(ScenarioConfig, NamedScenariosLoadWithDocumentedCounts) {
  struct Want {
    const char* name;
    int agents, goals, size, limit;
  };
  for (const Want& w : {Want{"default", 4, 10, 20, 50}, Want{"small", 2, 4, 10, 50},
                        Want{"large", 8, 20, 40, 100}, Want{"huge", 64, 128, 80, 50}}) {
    SCOPED_TRACE(w.name);
    const ScenarioConfig c = load_scenario(w.name);
    EXPECT_EQ(c.name, w.name);
    EXPECT_EQ(c.n_agents, w.agents);
    EXPECT_EQ(c.n_goals, w.goals);
    EXPECT_EQ(c.maze.size_min, w.size);
    EXPECT_EQ(c.maze.size_max, w.size);
    EXPECT_EQ(c.episode_limit, w.limit);
    EXPECT_DOUBLE_EQ(c.maze.density_min, 0.2);
    EXPECT_DOUBLE_EQ(c.maze.density_max, 0.4);
    EXPECT_EQ(c.maze.wall_components_min, 1);
    EXPECT_EQ(c.maze.wall_components_max, 8);
    EXPECT_DOUBLE_EQ(c.maze.go_straight, 0.8);
    EXPECT_EQ(c.fov, 11);
    EXPECT_EQ(c.max_local_goals, 16);
    EXPECT_DOUBLE_EQ(c.reward_step, -1.0);
    EXPECT_DOUBLE_EQ(c.reward_goal, 5.0);
    EXPECT_DOUBLE_EQ(c.reward_collision, -1.0);
    EXPECT_TRUE(c.map_file.empty());
  }
}

TEST(ScenarioConfig, UnknownScenarioNameListsKnownOnes) {
  const std::string msg = config_error([] { load_scenario("no_such_scenario"); });
  EXPECT_TRUE(contains(msg, "unknown scenario 'no_such_scenario'"));
  for (const char* known : {"default", "huge", "large", "small"}) EXPECT_TRUE(contains(msg, known));
  EXPECT_TRUE(contains(msg, "not one of [default, huge, large, small]")) << msg;
}

TEST(ScenarioConfig, UnknownKeyNamesKeyFileAndKnownKeys) {
  const std::string path = write_yaml("n_agents: 3\nn_agent: 4\n");
  const std::string msg = config_error([&] { load_scenario(path); });
  EXPECT_TRUE(contains(msg, path));
  EXPECT_TRUE(contains(msg, "unknown scenario key 'n_agent'"));
  EXPECT_TRUE(contains(msg, "known keys: name, n_agents, n_goals, size, density"));
  EXPECT_TRUE(contains(msg, "max_map_attempts"));
  EXPECT_TRUE(contains(override_error({"fovv=11"}), "--set: unknown scenario key 'fovv'"));
  std::remove(path.c_str());
}

TEST(ScenarioConfig, WrongTypesNameKeyAndValue) {
  EXPECT_TRUE(
      contains(override_error({"n_agents=4.5"}), "n_agents = 4.5 is invalid: expected an integer"));
  EXPECT_TRUE(
      contains(override_error({"n_agents=abc"}), "n_agents = abc is invalid: expected an integer"));
  EXPECT_TRUE(contains(override_error({"n_goals=[1, 2]"}), "n_goals = [1, 2] is invalid"));
  EXPECT_TRUE(contains(override_error({"reward_goal=lots"}),
                       "reward_goal = lots is invalid: expected a number"));
  EXPECT_TRUE(contains(override_error({"size=[1, 2, 3]"}),
                       "size = [1, 2, 3] is invalid: expected a number or a list [min, max]"));
  EXPECT_TRUE(contains(override_error({"name=[a]"}), "expected a string"));
  // The same from a file names the file.
  const std::string path = write_yaml("n_agents: 4.5\n");
  const std::string msg = config_error([&] { load_scenario(path); });
  EXPECT_TRUE(contains(msg, path + ": n_agents = 4.5 is invalid: expected an integer"));
  std::remove(path.c_str());
}

TEST(ScenarioConfig, ImpossibleValuesNameKeyAndValue) {
  EXPECT_TRUE(
      contains(override_error({"fov=10"}), "fov = 10 is invalid: expected an odd integer >= 3"));
  EXPECT_TRUE(contains(override_error({"size=-5"}), "size_min = -5 is invalid"));
  EXPECT_TRUE(contains(override_error({"size=[30, 10]"}),
                       "size_max = 10 is invalid: expected an integer >= size_min (30)"));
  EXPECT_TRUE(contains(override_error({"density=1.5"}),
                       "density_min = 1.5 is invalid: expected a number in [0, 1]"));
  EXPECT_TRUE(contains(override_error({"density=[0.5, 1.5]"}),
                       "density_max = 1.5 is invalid: expected a number in [density_min, 1]"));
  EXPECT_TRUE(contains(override_error({"density=-0.1"}), "density_min = -0.1 is invalid"));
  EXPECT_TRUE(contains(override_error({"wall_components=[3, 1]"}), "wall_components_max = 1"));
  EXPECT_TRUE(contains(override_error({"n_agents=0"}), "n_agents = 0 is invalid"));
  EXPECT_TRUE(contains(override_error({"episode_limit=0"}), "episode_limit = 0 is invalid"));
  EXPECT_TRUE(contains(override_error({"go_straight=2"}), "go_straight = 2 is invalid"));
  EXPECT_TRUE(contains(override_error({"max_local_goals=0"}), "max_local_goals = 0 is invalid"));
  // Sizes whose products (2 K, n g) would overflow the buffers' int sizes.
  EXPECT_TRUE(contains(override_error({"max_local_goals=1500000000"}),
                       "max_local_goals = 1500000000 is invalid: expected at most 4096"));
  EXPECT_TRUE(contains(override_error({"n_goals=2000000"}),
                       "n_goals = 2000000 is invalid: expected at most 1000000"));
  EXPECT_TRUE(contains(override_error({"n_agents=4096", "n_goals=600000"}),
                       "n_agents * n_goals = 2457600000 is invalid: expected at most 16777216"));
  EXPECT_TRUE(contains(override_error({"episode_limit=100001"}),
                       "episode_limit = 100001 is invalid: expected at most 100000"));
  EXPECT_TRUE(contains(override_error({"goal_dist_unit=cells"}),
                       "goal_dist_unit = 'cells' is invalid: expected diagonal or view_radius"));
  EXPECT_TRUE(contains(override_error({"goal_dist_metric=path"}),
                       "goal_dist_metric = 'path' is invalid: expected euclidean or geodesic"));
  EXPECT_TRUE(contains(override_error({"move_hints_paths=fov"}),
                       "move_hints_paths = 'fov' is invalid: expected map or view"));
  // Size 5 gives side 7 with 25 interior cells; 20 agents + 10 goals need 30.
  const std::string crowd = override_error({"size=5", "n_agents=20"});
  EXPECT_TRUE(contains(crowd, "n_agents + n_goals = 30 is invalid"));
  EXPECT_TRUE(contains(crowd, "at most the 25 interior cells"));
  // validate_scenario directly prefixes its source.
  ScenarioConfig c;
  c.fov = 4;
  EXPECT_TRUE(contains(config_error([&] { validate_scenario(c, "mine.yaml"); }),
                       "mine.yaml: fov = 4 is invalid"));
  // The env validates too.
  EXPECT_TRUE(contains(config_error([&] { GapEnv env(c); }), "fov = 4 is invalid"));
}

TEST(ScenarioConfig, BadOverrideSyntax) {
  EXPECT_TRUE(contains(override_error({"n_agents"}), "expected key=value"));
  EXPECT_TRUE(contains(override_error({"=3"}), "expected key=value"));
  EXPECT_TRUE(contains(override_error({"size=[1, 2"}), "cannot parse the value"));
}

TEST(ScenarioConfig, OverridesApplyAndRangesParse) {
  const ScenarioConfig c =
      load_scenario("small", {"n_agents=3", "size=[10, 12]", "density=0.25", "reward_goal=2.5"});
  EXPECT_EQ(c.n_agents, 3);
  EXPECT_EQ(c.n_goals, 4);
  EXPECT_EQ(c.maze.size_min, 10);
  EXPECT_EQ(c.maze.size_max, 12);
  EXPECT_DOUBLE_EQ(c.maze.density_min, 0.25);
  EXPECT_DOUBLE_EQ(c.maze.density_max, 0.25);
  EXPECT_DOUBLE_EQ(c.reward_goal, 2.5);
  // The later override wins.
  EXPECT_EQ(load_scenario("small", {"n_goals=5", "n_goals=6"}).n_goals, 6);
}

TEST(ScenarioConfig, YamlRoundTripKeepsEveryKey) {
  ScenarioConfig c = load_scenario(
      "large",
      {"size=[30, 40]", "density=[0.1, 0.3]", "wall_components=[2, 5]", "reward_collision=-2.5",
       "max_map_attempts=7", "fov=9", "goal_dist_unit=view_radius", "goal_dist_metric=geodesic",
       "teammate_offsets=true", "goal_dist_move_hints=true", "move_hints_paths=view"});
  c.name = "roundtrip";
  const std::string yaml = scenario_to_yaml(c);
  // Every declared key is written.
  const YAML::Node node = YAML::Load(yaml);
  for (const std::string& key : scenario_keys()) EXPECT_TRUE(node[key]) << key;
  const std::string path = write_yaml(yaml);
  const ScenarioConfig back = load_scenario(path);
  EXPECT_EQ(back.name, "roundtrip");
  EXPECT_EQ(back.n_agents, c.n_agents);
  EXPECT_EQ(back.n_goals, c.n_goals);
  EXPECT_EQ(back.maze.size_min, 30);
  EXPECT_EQ(back.maze.size_max, 40);
  EXPECT_DOUBLE_EQ(back.maze.density_min, 0.1);
  EXPECT_DOUBLE_EQ(back.maze.density_max, 0.3);
  EXPECT_EQ(back.maze.wall_components_min, 2);
  EXPECT_EQ(back.maze.wall_components_max, 5);
  EXPECT_DOUBLE_EQ(back.maze.go_straight, c.maze.go_straight);
  EXPECT_EQ(back.fov, 9);
  EXPECT_EQ(back.max_local_goals, c.max_local_goals);
  EXPECT_EQ(back.goal_dist_unit, "view_radius");
  EXPECT_EQ(back.goal_dist_metric, "geodesic");
  EXPECT_FALSE(back.goal_dist_counts);
  EXPECT_TRUE(back.teammate_offsets);
  EXPECT_TRUE(back.goal_dist_move_hints);
  EXPECT_EQ(back.move_hints_paths, "view");
  EXPECT_EQ(back.episode_limit, c.episode_limit);
  EXPECT_DOUBLE_EQ(back.reward_step, c.reward_step);
  EXPECT_DOUBLE_EQ(back.reward_goal, c.reward_goal);
  EXPECT_DOUBLE_EQ(back.reward_collision, -2.5);
  EXPECT_EQ(back.max_map_attempts, 7);
  EXPECT_TRUE(back.map_file.empty());
  // Doubles are written as people write them, not with 17 digits.
  EXPECT_TRUE(contains(yaml, "density: [0.1, 0.3]"));
  EXPECT_TRUE(contains(yaml, "go_straight: 0.8\n"));
  EXPECT_TRUE(contains(yaml, "reward_collision: -2.5\n"));
  std::remove(path.c_str());
}

// The shortest text that reads back as the same double: hand-checked cases, and values that
// need 16 or 17 digits (0.1 + 0.2 is 0.30000000000000004, the double after 0.3).
TEST(YamlValues, ShortestDoubleTextIsShortAndExact) {
  EXPECT_EQ(shortest_double_text(0.99), "0.99");
  EXPECT_EQ(shortest_double_text(0.0005), "0.0005");
  EXPECT_EQ(shortest_double_text(1e-05), "1.0e-05");
  EXPECT_EQ(shortest_double_text(2.5e-07), "2.5e-07");
  EXPECT_EQ(shortest_double_text(5.0), "5");
  EXPECT_EQ(shortest_double_text(-1.0), "-1");
  EXPECT_EQ(shortest_double_text(0.0), "0");
  EXPECT_EQ(shortest_double_text(1500000.0), "1.5e+06");
  EXPECT_EQ(shortest_double_text(123456.0), "123456");
  EXPECT_EQ(shortest_double_text(0.1 + 0.2), "0.30000000000000004");
  for (const double v : {0.1 + 0.2, 0.00012345678901234567, 0.98765432109876543, 1.0 / 3.0,
                         2.0 / 3.0 * 1e-300, 123456789.123456789, -0.6}) {
    const std::string text = shortest_double_text(v);
    EXPECT_EQ(std::strtod(text.c_str(), nullptr), v) << text;
    EXPECT_LE(text.size(), 24u) << text;
  }
}

// tests/data/pocket_scenario.yaml names `map_file: pocket.txt`, relative to the YAML's folder.
// The env plays on that map and spawns only in its 11-cell main component (columns < 6).
TEST(ScenarioConfig, MapFileRelativeToYamlSpawnsOnThatMap) {
  const ScenarioConfig c = load_scenario(kData + "/pocket_scenario.yaml");
  EXPECT_EQ(c.name, "pocket");
  EXPECT_EQ(c.map_file, kData + "/pocket.txt");
  EXPECT_EQ(c.n_agents, 2);
  EXPECT_EQ(c.n_goals, 3);
  EXPECT_EQ(c.episode_limit, 20);
  GapEnv env(c);
  for (uint64_t seed = 0; seed < 20; ++seed) {
    env.reset(seed);
    ASSERT_EQ(env.grid().rows(), 5);
    ASSERT_EQ(env.grid().cols(), 9);
    ASSERT_EQ(env.grid().to_strings()[3], "#...#.#.#");
    for (const auto* cells : {&env.agent_cells(), &env.goal_cells()})
      for (const Cell& cell : *cells) {
        ASSERT_FALSE(env.grid().blocked(cell));
        ASSERT_LT(cell.col, 6) << "seed " << seed;
      }
  }
}

TEST(ScenarioConfig, BadYamlFiles) {
  EXPECT_TRUE(contains(config_error([] { load_scenario_file("/no/such/file.yaml"); }),
                       "cannot open scenario file"));
  const std::string list = write_yaml("- 1\n- 2\n", "_list");
  EXPECT_TRUE(contains(config_error([&] { load_scenario(list); }), "expected a mapping"));
  std::remove(list.c_str());
  const std::string broken = write_yaml("n_agents: 3\nsize: [1, 2\n", "_broken");
  EXPECT_TRUE(contains(config_error([&] { load_scenario(broken); }), broken + ":"));
  std::remove(broken.c_str());
  // A key that is not a plain name (found by fuzzing: it escaped as yaml-cpp's bad conversion).
  const std::string null_key = write_yaml("n_agents: 3\n? :\n", "_null_key");
  EXPECT_TRUE(contains(config_error([&] { load_scenario(null_key); }),
                       null_key + ":2: a key must be a plain name, not "));
  std::remove(null_key.c_str());
  const std::string list_key = write_yaml("? [a, b]\n: 1\n", "_list_key");
  EXPECT_TRUE(contains(config_error([&] { load_scenario(list_key); }),
                       list_key + ":1: a key must be a plain name, not [a, b]"));
  std::remove(list_key.c_str());
  // A float far outside int64's range (found by fuzzing: UBSan's out-of-range conversion).
  EXPECT_TRUE(contains(config_error([] { load_scenario("small", {"n_goals=4.2e104"}); }),
                       "n_goals = 4.2e104 is invalid: expected an integer"));
  // A name longer than the file system allows (found by fuzzing: std::filesystem's status()
  // threw "File name too long" past the loader). As a file: the usual error, naming it; as a
  // relative map_file: kept as written, for the map reader to report.
  const std::string too_long(300, 'a');
  EXPECT_TRUE(contains(config_error([&] { load_scenario(too_long + ".yaml"); }),
                       "cannot open scenario file '" + too_long + ".yaml'"));
  EXPECT_TRUE(contains(config_error([&] { load_scenario(too_long); }),
                       "unknown scenario '" + too_long + "'"));
  const std::string long_map = write_yaml("map_file: " + too_long + ".txt\n", "_long_map");
  EXPECT_EQ(load_scenario(long_map).map_file, too_long + ".txt");
  std::remove(long_map.c_str());
  // An empty file gives the defaults, named after the file.
  const std::string empty = write_yaml("", "_empty");
  const ScenarioConfig c = load_scenario(empty);
  EXPECT_EQ(c.n_agents, ScenarioConfig{}.n_agents);
  std::remove(empty.c_str());
}

// An installed copy of configs/ (an installed Python package's, set_installed_config_dir) comes
// after ./configs and before the source tree's: its scenarios load by name and are listed in the
// unknown-name message; unset, they are neither.
TEST(ScenarioConfig, InstalledConfigDirIsSearchedAndListed) {
  namespace fs = std::filesystem;
  const fs::path dir = test::fresh_test_dir("installed_configs_");
  fs::create_directories(dir / "scenarios");
  fs::copy_file(fs::path(AREQ_TEST_DATA_DIR) / ".." / ".." / "configs" / "scenarios" / "small.yaml",
                dir / "scenarios" / "only_installed.yaml");
  const std::vector<std::string> dirs_before = config_dirs();
  set_installed_config_dir(dir.string());
  const std::vector<std::string> dirs = config_dirs();
  ASSERT_EQ(dirs.size(), dirs_before.size() + 1);
  const auto cwd = std::find(dirs.begin(), dirs.end(), std::string("configs"));
  ASSERT_NE(cwd, dirs.end());
  ASSERT_NE(cwd + 1, dirs.end());
  EXPECT_EQ(*(cwd + 1), dir.string());
  EXPECT_EQ(load_scenario("only_installed").n_agents, 2);  // small.yaml's
  EXPECT_TRUE(contains(config_error([] { load_scenario("nope"); }), "only_installed"));

  set_installed_config_dir("");
  EXPECT_EQ(config_dirs(), dirs_before);
  EXPECT_TRUE(contains(config_error([] { load_scenario("only_installed"); }),
                       "unknown scenario 'only_installed'"));
}

}  // namespace
}  // namespace areq
