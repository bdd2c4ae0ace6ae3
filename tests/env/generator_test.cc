// The PRIMAL2 maze generator (generate_maze, DESIGN §2 steps 1-3) and spawning (step 4):
// structural properties over many seeds and sizes, the drawn ranges, and the obstacle density
// of the default scenario.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include "env/gap_env.h"
#include "env/grid.h"
#include "env/maze_generator.h"
#include "env/rng.h"

namespace areq {
namespace {

MazeParams fixed_size(int size, double d_min, double d_max, int c_min, int c_max) {
  MazeParams p;
  p.size_min = p.size_max = size;
  p.density_min = d_min;
  p.density_max = d_max;
  p.wall_components_min = c_min;
  p.wall_components_max = c_max;
  return p;
}

// Independent flood fill: the component label of every free cell, -1 for walls.
std::vector<int> components(const Grid& g, std::vector<int>& sizes) {
  std::vector<int> label(static_cast<size_t>(g.num_cells()), -1);
  sizes.clear();
  for (int start = 0; start < g.num_cells(); ++start) {
    if (label[start] >= 0 || g.blocked(g.cell(start))) continue;
    const int id = static_cast<int>(sizes.size());
    std::vector<int> stack = {start};
    label[start] = id;
    int count = 0;
    while (!stack.empty()) {
      const Cell c = g.cell(stack.back());
      stack.pop_back();
      ++count;
      const Cell next[4] = {
          {c.row - 1, c.col}, {c.row + 1, c.col}, {c.row, c.col - 1}, {c.row, c.col + 1}};
      for (const Cell& n : next) {
        if (g.blocked(n) || label[g.index(n)] >= 0) continue;
        label[g.index(n)] = id;
        stack.push_back(g.index(n));
      }
    }
    sizes.push_back(count);
  }
  return label;
}

TEST(Generator, MazeSideFormula) {
  // S = 2*floor(size/2) + 3.
  EXPECT_EQ(maze_side(1), 3);
  EXPECT_EQ(maze_side(2), 5);
  EXPECT_EQ(maze_side(3), 5);
  EXPECT_EQ(maze_side(10), 13);
  EXPECT_EQ(maze_side(11), 13);
  EXPECT_EQ(maze_side(20), 23);
  EXPECT_EQ(maze_side(40), 43);
  EXPECT_EQ(maze_side(80), 83);
}

// For several sizes and 40 seeds each (280 maps): odd side, wall ring, every odd-odd cell free.
TEST(Generator, SideRingAndOddCellsOverSeedsAndSizes) {
  for (const int size : {1, 2, 5, 10, 17, 20, 40}) {
    const MazeParams p = fixed_size(size, 0.2, 0.6, 1, 8);
    const int side = maze_side(size);
    ASSERT_EQ(side % 2, 1);
    for (uint64_t seed = 0; seed < 40; ++seed) {
      Rng rng(derive_seed(7, static_cast<uint64_t>(size), seed));
      const Grid g = generate_maze(p, rng);
      ASSERT_EQ(g.rows(), side);
      ASSERT_EQ(g.cols(), side);
      for (int i = 0; i < side; ++i) {
        ASSERT_TRUE(g.blocked(0, i) && g.blocked(side - 1, i) && g.blocked(i, 0) &&
                    g.blocked(i, side - 1))
            << "ring open at " << i << ", size " << size << " seed " << seed;
      }
      for (int r = 1; r < side; r += 2)
        for (int c = 1; c < side; c += 2)
          ASSERT_FALSE(g.blocked(r, c)) << "(" << r << "," << c << ") size " << size;
    }
  }
}

// Density 0 places no wall seed (K = floor(S*S*0/c) = 0): only the ring, 4*(S-1) cells.
// Side 23: 88 blocked.
TEST(Generator, ZeroDensityGivesRingOnly) {
  Rng rng(5);
  const Grid g = generate_maze(fixed_size(20, 0.0, 0.0, 1, 8), rng);
  EXPECT_EQ(g.count_blocked(), 88);
}

// With wall_components = c fixed, each of the K = floor(S*S*d/c) seeds adds at most 1 + 2c
// walls (its cell, then a midpoint and a target per step). S = 23, d = 0.3, c = 1:
// K = floor(158.7) = 158, so at most 88 + 3*158 = 562 blocked cells.
TEST(Generator, WallCountBoundedBySeedsTimesWalkLength) {
  for (const int c : {1, 3, 8}) {
    const int K = static_cast<int>(23 * 23 * 0.3 / c);
    for (uint64_t seed = 0; seed < 30; ++seed) {
      Rng rng(seed);
      const Grid g = generate_maze(fixed_size(20, 0.3, 0.3, c, c), rng);
      EXPECT_LE(g.count_blocked(), 88 + K * (1 + 2 * c)) << "c " << c << " seed " << seed;
      EXPECT_GT(g.count_blocked(), 88) << "c " << c << " seed " << seed;
    }
  }
}

// The documented draw order (size, density, wall_components) lets the test recover the drawn
// values from a copy of the generator's Rng, and check them against the ranges and the map
// (its side, and its wall count against the bound the drawn density and walk length give).
TEST(Generator, DrawnParametersStayInRanges) {
  MazeParams q = fixed_size(0, 0.1, 0.5, 2, 6);
  q.size_min = 10;
  q.size_max = 30;
  std::set<int> sides;
  double d_lo = 1, d_hi = 0;
  int c_lo = 100, c_hi = 0;
  for (uint64_t seed = 0; seed < 300; ++seed) {
    Rng rng(seed), copy(seed);
    const Grid g = generate_maze(q, rng);
    const int size = static_cast<int>(copy.uniform_int(q.size_min, q.size_max));
    const double d = copy.uniform_real(q.density_min, q.density_max);
    const int comps =
        static_cast<int>(copy.uniform_int(q.wall_components_min, q.wall_components_max));
    ASSERT_GE(size, 10);
    ASSERT_LE(size, 30);
    ASSERT_EQ(g.rows(), maze_side(size));
    // The recovered density and walk length bound the walls: ring + K seeds of 1 + 2c cells.
    const int S = g.rows(), K = static_cast<int>(std::floor(S * S * d / comps));
    ASSERT_LE(g.count_blocked(), 4 * (S - 1) + K * (1 + 2 * comps)) << "seed " << seed;
    sides.insert(g.rows());
    d_lo = std::min(d_lo, d);
    d_hi = std::max(d_hi, d);
    c_lo = std::min(c_lo, comps);
    c_hi = std::max(c_hi, comps);
  }
  // Sizes 10..30 give the sides 13, 15, ..., 33: all 11 appear in 300 maps.
  EXPECT_EQ(sides.size(), 11u);
  EXPECT_EQ(*sides.begin(), 13);
  EXPECT_EQ(*sides.rbegin(), 33);
  EXPECT_GE(d_lo, 0.1);
  EXPECT_LT(d_hi, 0.5);
  EXPECT_LT(d_lo, 0.15);  // the draws spread over the range
  EXPECT_GT(d_hi, 0.45);
  EXPECT_EQ(c_lo, 2);
  EXPECT_EQ(c_hi, 6);
}

// Density raises the wall count: the mean blocked fraction over 100 maps grows strictly with d.
TEST(Generator, DensityIncreasesWallCountOnAverage) {
  double last = -1;
  for (const double d : {0.0, 0.1, 0.2, 0.3, 0.4, 0.6}) {
    double sum = 0;
    for (uint64_t seed = 0; seed < 100; ++seed) {
      Rng rng(derive_seed(11, 0, seed));
      const Grid g = generate_maze(fixed_size(20, d, d, 1, 8), rng);
      sum += static_cast<double>(g.count_blocked()) / g.num_cells();
    }
    const double mean = sum / 100;
    EXPECT_GT(mean, last) << "density " << d;
    last = mean;
  }
}

// go_straight = 1: a walker never turns, so with a single seed (S = 23, c = 8, d = 0.02:
// K = floor(529*0.02/8) = 1) every wall off the ring lies on one row or one column.
TEST(Generator, GoStraightOneWalksInALine) {
  MazeParams p = fixed_size(20, 0.02, 0.02, 8, 8);
  p.go_straight = 1.0;
  int lines = 0;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    Rng rng(seed);
    const Grid g = generate_maze(p, rng);
    std::set<int> rows, cols;
    for (int r = 1; r < 22; ++r)
      for (int c = 1; c < 22; ++c)
        if (g.blocked(r, c)) rows.insert(r), cols.insert(c);
    ASSERT_TRUE(rows.size() <= 1 || cols.size() <= 1) << "seed " << seed;
    lines += rows.size() + cols.size() > 2;  // a wall of length >= 2 cells
  }
  EXPECT_GT(lines, 20);
}

// The obstacle fraction (blocked / S*S, ring included) of the default scenario
// (configs/scenarios/default.yaml: size 20, density [0.2, 0.4], wall_components [1, 8]) over
// 500 seeds derive_seed(0, 0, i). Measured with this generator: mean 0.3844, min 0.2779,
// max 0.4499 (interior 21x21 only: mean 0.2615); five other seed streams gave means 0.3824 to
// 0.3860, minima down to 0.2628 and maxima up to 0.4575. The band leaves room around those.
TEST(Generator, DefaultScenarioObstacleFraction) {
  ScenarioConfig c;  // the defaults match default.yaml except the density range
  c.maze = fixed_size(20, 0.2, 0.4, 1, 8);
  double sum = 0, lo = 1, hi = 0, interior_sum = 0;
  for (uint64_t seed = 0; seed < 500; ++seed) {
    Rng rng(derive_seed(0, 0, seed));
    const Grid g = generate_maze(c.maze, rng);
    const double f = static_cast<double>(g.count_blocked()) / g.num_cells();
    interior_sum += static_cast<double>(g.count_blocked() - 88) / (21 * 21);
    sum += f;
    lo = std::min(lo, f);
    hi = std::max(hi, f);
  }
  const double mean = sum / 500;
  std::printf(
      "default obstacle fraction over 500 maps: mean %.4f min %.4f max %.4f "
      "(interior only: mean %.4f)\n",
      mean, lo, hi, interior_sum / 500);
  EXPECT_GT(mean, 0.375);
  EXPECT_LT(mean, 0.395);
  EXPECT_GT(lo, 0.24);
  EXPECT_LT(hi, 0.48);
}

// Generated mazes have a single free component. Every wall step blocks a midpoint and a target
// node that was free, so the walls (nodes = even-even cells, edges = blocked midpoints) form the
// ring plus a forest hanging off it and never close a cycle; the rooms (odd-odd cells) on the
// other side of that planar graph are therefore all connected. Checked over 280 maps including
// very dense ones. (So the "largest component" spawn rule only matters for map files; see
// MapFile.ScenarioWithMapFileSpawnsOnThatMap.)
TEST(Generator, GeneratedMazesHaveOneFreeComponent) {
  int maps = 0;
  for (const int size : {2, 5, 10, 20, 33})
    for (const double d : {0.3, 0.7, 1.0})
      for (uint64_t seed = 0; seed < (size == 33 ? 10u : 20u); ++seed, ++maps) {
        Rng rng(derive_seed(21, static_cast<uint64_t>(size * 10 + d * 10), seed));
        const Grid g = generate_maze(fixed_size(size, d, d, 1, 8), rng);
        std::vector<int> sizes;
        components(g, sizes);
        ASSERT_EQ(sizes.size(), 1u) << "size " << size << " density " << d << " seed " << seed;
      }
  EXPECT_EQ(maps, 4 * 3 * 20 + 3 * 10);
}

// Spawning (DESIGN §2 step 4) over 200 seeds of two scenarios: all agent and goal cells are free,
// distinct, and in the largest 4-connected free component (found by an independent flood fill).
TEST(Generator, SpawnsDistinctCellsInLargestComponent) {
  ScenarioConfig c;
  int maps = 0;
  for (const int size : {6, 20}) {
    c.maze = fixed_size(size, 0.3, 0.5, 1, 8);
    c.n_agents = size == 6 ? 3 : 4;
    c.n_goals = size == 6 ? 5 : 10;
    GapEnv env(c);
    for (uint64_t seed = 0; seed < 100; ++seed, ++maps) {
      env.reset(derive_seed(3, static_cast<uint64_t>(size), seed));
      const Grid& g = env.grid();
      ASSERT_EQ(g.rows(), maze_side(size));
      std::vector<int> sizes;
      const std::vector<int> label = components(g, sizes);
      const int largest =
          static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
      std::set<int> used;
      std::vector<Cell> all = env.agent_cells();
      all.insert(all.end(), env.goal_cells().begin(), env.goal_cells().end());
      ASSERT_EQ(all.size(), static_cast<size_t>(c.n_agents + c.n_goals));
      for (const Cell& cell : all) {
        ASSERT_TRUE(g.in_bounds(cell.row, cell.col));
        ASSERT_FALSE(g.blocked(cell));
        ASSERT_EQ(sizes[label[g.index(cell)]], sizes[largest]) << "seed " << seed;
        ASSERT_EQ(label[g.index(cell)], label[g.index(all[0])]) << "seed " << seed;
        ASSERT_TRUE(used.insert(g.index(cell)).second) << "shared cell, seed " << seed;
      }
    }
  }
  EXPECT_EQ(maps, 200);
}

// largest_free_component on hand maps (cell index = row * cols + col):
//   ..#      0 1 2     free: {0, 1, 4, 5, 8} (1-4 vertical, 4-5, 5-8) and {6}
//   #..      3 4 5
//   .#.      6 7 8
TEST(Generator, LargestFreeComponentHandMap) {
  EXPECT_EQ(largest_free_component(grid_from_strings({"..#", "#..", ".#."}, "t")),
            (std::vector<int>{0, 1, 4, 5, 8}));
  // "..#.." over a wall row: {0, 1} and {3, 4} tie; the one holding the smallest index wins.
  EXPECT_EQ(largest_free_component(grid_from_strings({"..#..", "#####"}, "t")),
            (std::vector<int>{0, 1}));
  // {1, 4, 5, 7} (4 cells) beats {12, 13} (2 cells).
  EXPECT_EQ(largest_free_component(grid_from_strings({"#.#", "#..", "#.#", "###", "..#"}, "t")),
            (std::vector<int>{1, 4, 5, 7}));
  EXPECT_TRUE(largest_free_component(grid_from_strings({"##", "##"}, "t")).empty());
}

// Too many agents and goals for the drawn maps: reset gives up after max_map_attempts with an
// error naming the count. Side 5 (size 2) has 9 interior cells, so 4 + 5 = 9 passes validation,
// but density 1 (K = 25 seeds of one step) blocks the centre (2,2) -- directly or by a walk in
// from the ring -- in all but a (7/9)^25 ~ 0.2% share of maps, leaving at most 8 free cells.
TEST(Generator, ResetFailsWhenNoMapHasRoom) {
  ScenarioConfig c;
  c.n_agents = 4;
  c.n_goals = 5;
  c.maze = fixed_size(2, 1.0, 1.0, 1, 1);
  c.max_map_attempts = 3;
  GapEnv env(c);
  try {
    env.reset(1);
    ADD_FAILURE() << "reset found room for 9 cells:\n" << render_ascii(env);
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("n_agents + n_goals = 9"), std::string::npos) << msg;
    EXPECT_NE(msg.find("after 3 generated maps"), std::string::npos) << msg;
  }
  // A side-3 maze (size 1) has one interior cell: validation rejects 1 agent + 1 goal up front.
  ScenarioConfig tiny;
  tiny.n_agents = 1;
  tiny.n_goals = 1;
  tiny.maze = fixed_size(1, 0.0, 0.0, 1, 1);
  EXPECT_THROW(GapEnv{tiny}, ConfigError);
}

}  // namespace
}  // namespace areq
