// The fast observation path (GapEnv::write_observations) against the naive reference
// (write_observations_naive: A* per agent-goal pair, per-cell bounds checks, atan2 sectors) on
// random rollouts of the named scenarios: the buffers must be byte-identical. Also A* itself
// against hand-computed distances and the env's BFS distance fields.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "bench/naive_observation.h"
#include "config/scenario_loader.h"
#include "env/distance_field.h"
#include "env/gap_env.h"
#include "env/rng.h"

namespace areq {
namespace {

// Buffers pre-filled with a sentinel byte pattern, different for the two paths, so anything
// either path leaves unwritten shows up as a difference.
struct Filled : ObsBuffers {
  Filled(const EnvSpec& spec, float fill) : ObsBuffers(spec) {
    for (auto* v : {&local_map, &local_goals, &goal_dist, &state}) v->assign(v->size(), fill);
    local_goals_count.assign(local_goals_count.size(), static_cast<int32_t>(fill));
  }
};

template <typename T>
::testing::AssertionResult same_bytes(const std::vector<T>& fast, const std::vector<T>& naive,
                                      const char* what) {
  if (fast.size() != naive.size())
    return ::testing::AssertionFailure()
           << what << ": sizes " << fast.size() << " vs " << naive.size();
  for (size_t i = 0; i < fast.size(); ++i) {
    if (std::memcmp(&fast[i], &naive[i], sizeof(T)) != 0)
      return ::testing::AssertionFailure()
             << what << "[" << i << "]: fast " << fast[i] << " vs naive " << naive[i];
  }
  return ::testing::AssertionSuccess();
}

// `steps` random steps (new episodes as they end) of `scenario`, comparing after every reset and
// step. Returns the number of comparisons.
int compare_rollout(const ScenarioConfig& config, uint64_t seed, int steps) {
  GapEnv env(config);
  const EnvSpec& s = env.spec();
  Rng policy(seed ^ 0x5eed);
  std::vector<int32_t> actions(static_cast<size_t>(s.n_agents));
  uint64_t episode = 0;
  int compared = 0;
  env.reset(derive_seed(seed, 0, episode));
  for (int t = 0; t <= steps; ++t) {
    if (t > 0) {
      if (env.done()) {
        env.reset(derive_seed(seed, 0, ++episode));
      } else {
        for (auto& a : actions) a = static_cast<int32_t>(policy.below(kNumActions));
        env.step(actions.data());
      }
    }
    Filled fast(s, 123.0f), naive(s, -321.0f);
    env.write_observations(fast.view());
    write_observations_naive(env, naive.view());
    const std::string where = config.name + " seed " + std::to_string(seed) + " step " +
                              std::to_string(t) + " episode " + std::to_string(episode) + " t " +
                              std::to_string(env.t());
    EXPECT_TRUE(same_bytes(fast.local_map, naive.local_map, "local_map")) << where;
    EXPECT_TRUE(same_bytes(fast.local_goals, naive.local_goals, "local_goals")) << where;
    EXPECT_TRUE(same_bytes(fast.local_goals_count, naive.local_goals_count, "local_goals_count"))
        << where;
    EXPECT_TRUE(same_bytes(fast.goal_dist, naive.goal_dist, "goal_dist")) << where;
    EXPECT_TRUE(same_bytes(fast.state, naive.state, "state")) << where;
    ++compared;
    if (::testing::Test::HasFailure()) break;
  }
  return compared;
}

TEST(NaiveEquivalence, SmallScenario) {
  const ScenarioConfig c = load_scenario("small");
  EXPECT_EQ(compare_rollout(c, 1, 300), 301);
}

TEST(NaiveEquivalence, DefaultScenario) {
  const ScenarioConfig c = load_scenario("default");
  EXPECT_EQ(compare_rollout(c, 2, 300), 301);
}

TEST(NaiveEquivalence, LargeScenario) {
  const ScenarioConfig c = load_scenario("large");
  EXPECT_EQ(compare_rollout(c, 3, 200), 201);
}

TEST(NaiveEquivalence, HugeScenarioFewSteps) {
  const ScenarioConfig c = load_scenario("huge");
  EXPECT_EQ(compare_rollout(c, 4, 1), 2);  // reset + 1 step: 2 x 8192 A* searches
}

// Variants that stress the edges: a small FOV with a tiny local-goal cap (the cap binds), a FOV
// wider than the map (off-grid padding on every side), and many goals per agent.
TEST(NaiveEquivalence, FovAndCapVariants) {
  ScenarioConfig c = load_scenario("small", {"fov=5", "max_local_goals=2", "n_goals=12"});
  EXPECT_EQ(compare_rollout(c, 5, 150), 151);
  ScenarioConfig wide = load_scenario("small", {"fov=31", "size=[4, 8]", "n_agents=3"});
  EXPECT_EQ(compare_rollout(wide, 6, 150), 151);
}

// The optional goal_dist extras: sector counts alone, then counts and teammate offsets together.
TEST(NaiveEquivalence, GoalDistExtras) {
  ScenarioConfig counts = load_scenario("small", {"goal_dist_counts=true"});
  EXPECT_EQ(compare_rollout(counts, 7, 150), 151);
  ScenarioConfig both =
      load_scenario("default", {"goal_dist_counts=true", "teammate_offsets=true"});
  EXPECT_EQ(make_spec(both).goal_dist_size(), 8 + 8 + 2 * 3);
  EXPECT_EQ(compare_rollout(both, 8, 150), 151);
}

// goal_dist's other unit and metric (docs/environment.md): distances over the view radius,
// maze path lengths (one A* per agent-goal pair in the naive path, the BFS fields in the fast
// one), and both with the extras, whose teammate offsets share the unit. Dense walls make most
// path lengths longer than the straight line.
TEST(NaiveEquivalence, GoalDistUnitAndMetric) {
  ScenarioConfig radius = load_scenario("small", {"goal_dist_unit=view_radius"});
  EXPECT_EQ(compare_rollout(radius, 9, 150), 151);
  ScenarioConfig path = load_scenario("default", {"goal_dist_metric=geodesic", "density=0.4"});
  EXPECT_EQ(compare_rollout(path, 10, 150), 151);
  ScenarioConfig all =
      load_scenario("default", {"goal_dist_metric=geodesic", "goal_dist_unit=view_radius",
                                "goal_dist_counts=true", "teammate_offsets=true", "density=0.4"});
  EXPECT_EQ(compare_rollout(all, 11, 150), 151);
}

// goal_dist_move_hints: per sector and move, the change in A* path length to the sector's nearest
// goal, against the fast path's BFS fields; with Euclidean and with path-length nearest goals.
TEST(NaiveEquivalence, GoalDistMoveHints) {
  ScenarioConfig hints = load_scenario("default", {"goal_dist_move_hints=true", "density=0.4"});
  EXPECT_EQ(make_spec(hints).goal_dist_size(), 8 + 32);
  EXPECT_EQ(compare_rollout(hints, 12, 150), 151);
  ScenarioConfig all =
      load_scenario("small", {"goal_dist_move_hints=true", "goal_dist_metric=geodesic",
                              "goal_dist_counts=true", "teammate_offsets=true"});
  EXPECT_EQ(compare_rollout(all, 13, 150), 151);
  // Paths inside the window: A* on the window cut out as a grid of its own.
  ScenarioConfig view = load_scenario(
      "default",
      {"goal_dist_move_hints=true", "move_hints_paths=view", "density=0.4", "n_goals=16"});
  EXPECT_EQ(compare_rollout(view, 14, 150), 151);
  ScenarioConfig small_view =
      load_scenario("small", {"goal_dist_move_hints=true", "move_hints_paths=view", "fov=5"});
  EXPECT_EQ(compare_rollout(small_view, 15, 150), 151);
}

// A* by hand on a walled 5x5 map with a pillar:
//   #####
//   #...#     (1,1) -> (3,3): 4;  (1,1) -> (2,3): 3;  (1,2) -> (3,2): 4 (around the pillar)
//   #.#.#
//   #...#
//   #####
TEST(Astar, HandComputedDistances) {
  const Grid g = grid_from_strings({"#####", "#...#", "#.#.#", "#...#", "#####"}, "t");
  EXPECT_EQ(astar_distance(g, {1, 1}, {3, 3}), 4);
  EXPECT_EQ(astar_distance(g, {1, 1}, {2, 3}), 3);
  EXPECT_EQ(astar_distance(g, {1, 2}, {3, 2}), 4);
  EXPECT_EQ(astar_distance(g, {1, 1}, {1, 1}), 0);
  EXPECT_EQ(astar_distance(g, {1, 1}, {2, 2}), -1);  // blocked goal
  EXPECT_EQ(astar_distance(g, {0, 0}, {1, 1}), -1);  // blocked start
  const Grid split = grid_from_strings({"..#..", "..#.."}, "t");
  EXPECT_EQ(astar_distance(split, {0, 0}, {1, 4}), -1);  // other component
  EXPECT_EQ(astar_distance(Grid(3, 3), {0, 0}, {2, 2}), 4);
}

// The env's BFS distance fields (GapEnv::geodesic) and bfs_distance_field against A* on
// generated maps of three scenarios (200 maps): every goal, 25 sampled cells per goal (free,
// blocked or in other components alike).
TEST(Astar, MatchesBfsFieldsOnGeneratedMaps) {
  int checked = 0, unreachable = 0;
  std::vector<int32_t> field, queue;
  for (const char* name : {"small", "default", "large"}) {
    ScenarioConfig c = load_scenario(name, {"density=[0.3, 0.5]"});
    GapEnv env(c);
    Rng pick(17);
    const int maps = std::string(name) == "large" ? 20 : 90;
    for (int m = 0; m < maps; ++m) {
      env.reset(derive_seed(31, 0, static_cast<uint64_t>(m)));
      const Grid& g = env.grid();
      for (int k = 0; k < c.n_goals; ++k) {
        bfs_distance_field(g, env.goal_cells()[k], field, queue);
        for (int q = 0; q < 25; ++q) {
          const int cell = static_cast<int>(pick.below(static_cast<uint64_t>(g.num_cells())));
          const int want = astar_distance(g, g.cell(cell), env.goal_cells()[k]);
          ASSERT_EQ(env.geodesic(cell, k), want) << name << " map " << m << " goal " << k;
          ASSERT_EQ(field[cell], want) << name << " map " << m << " goal " << k;
          ++checked;
          unreachable += want < 0;
        }
        // And every agent's distance, which is what the state uses.
        for (const Cell& a : env.agent_cells())
          ASSERT_EQ(env.geodesic(g.index(a), k), astar_distance(g, a, env.goal_cells()[k]));
      }
    }
  }
  EXPECT_EQ(checked, (90 * 4 + 90 * 10 + 20 * 20) * 25);
  EXPECT_GT(unreachable, 1000);  // walls and cut-off pockets are in the sample
}

}  // namespace
}  // namespace areq
