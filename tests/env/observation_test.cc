// Observations and state of GapEnv::write_observations (paper §4.3-4.4, DESIGN §2), compared
// cell by cell with hand-written expectations, and the shapes of make_spec.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <queue>
#include <string>
#include <vector>

#include "env/distance_field.h"
#include "env/gap_env.h"
#include "env/grid.h"
#include "env/maze_generator.h"
#include "env/rng.h"

namespace areq {
namespace {

ScenarioConfig hand_config(int n_agents, int n_goals, int fov, int max_local_goals = 16) {
  ScenarioConfig c;
  c.name = "observation_test";
  c.n_agents = n_agents;
  c.n_goals = n_goals;
  c.fov = fov;
  c.max_local_goals = max_local_goals;
  return c;
}

// Buffers pre-filled with a sentinel, so a value the env forgets to write shows up.
struct Filled : ObsBuffers {
  explicit Filled(const EnvSpec& spec) : ObsBuffers(spec) {
    for (auto* v : {&local_map, &local_goals, &goal_dist, &state}) v->assign(v->size(), 77.0f);
    local_goals_count.assign(local_goals_count.size(), -7);
  }
};

// Compares fov x fov floats with a picture of '0'/'1' rows.
void expect_window(const float* got, const std::vector<std::string>& want,
                   const std::string& what) {
  const int F = static_cast<int>(want.size());
  for (int y = 0; y < F; ++y)
    for (int x = 0; x < F; ++x)
      EXPECT_EQ(got[y * F + x], want[y][x] == '1' ? 1.0f : 0.0f)
          << what << " at view row " << y << ", col " << x;
}

// A 4x5 map with no wall ring, FOV 5 (R = 2). Agent 0 sits in the top-left corner.
//   col 01234
//   0   .#...
//   1   .....
//   2   ..#..
//   3   .....
// Agent 0 (0,0) sees rows -2..2 and cols -2..2; rows -2, -1 and cols -2, -1 are off-grid (1).
// Agent 1 (1,1) sees rows -1..3, cols -1..3. Agent 2 (3,3) is outside agent 0's view (drow 3)
// and at (+2,+2) from agent 1, the view's corner.
TEST(Observation, LocalMapObstaclesOffGridAndOtherAgents) {
  const std::vector<std::string> map = {".#...", ".....", "..#..", "....."};
  GapEnv env(hand_config(3, 1, 5));
  env.reset_to(grid_from_strings(map, "t"), {{0, 0}, {1, 1}, {3, 3}}, {{3, 0}});
  Filled buf(env.spec());
  env.write_observations(buf.view());
  const int FF = 25;
  const float* a0 = buf.local_map.data();
  expect_window(a0, {"11111", "11111", "11010", "11000", "11001"}, "agent 0 obstacles");
  expect_window(a0 + FF, {"00000", "00000", "00000", "00010", "00000"}, "agent 0 agents");
  const float* a1 = buf.local_map.data() + 2 * FF;
  expect_window(a1, {"11111", "10100", "10000", "10010", "10000"}, "agent 1 obstacles");
  expect_window(a1 + FF, {"00000", "01000", "00000", "00000", "00001"}, "agent 1 agents");
  // Agent 2 (3,3): rows 1..5, cols 1..5; rows 4, 5 and col 5 off-grid; (2,2) is '#'.
  const float* a2 = buf.local_map.data() + 4 * FF;
  expect_window(a2, {"00001", "01001", "00001", "11111", "11111"}, "agent 2 obstacles");
  // Agent 1 (1,1) is at (-2,-2) from agent 2: the view's top-left corner.
  expect_window(a2 + FF, {"10000", "00000", "00000", "00000", "00000"}, "agent 2 agents");
}

// The default FOV 11 (R = 5) in a walled 5x5 map: agent at (2,2) sees the whole map at view
// rows/cols 3..7 and off-grid (1) elsewhere.
TEST(Observation, LocalMapFov11ShowsWholeSmallMap) {
  const std::vector<std::string> map = {"#####", "#...#", "#.#.#", "#...#", "#####"};
  GapEnv env(hand_config(2, 1, 11));
  env.reset_to(grid_from_strings(map, "t"), {{1, 2}, {3, 3}}, {{1, 1}});
  Filled buf(env.spec());
  env.write_observations(buf.view());
  // Agent 0 at (1,2): map row r is view row r + 4, map col c is view col c + 3.
  std::vector<std::string> want(11, std::string(11, '1'));
  std::vector<std::string> others(11, std::string(11, '0'));
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 5; ++c) want[r + 4][c + 3] = map[r][c] == '#' ? '1' : '0';
  others[3 + 4][3 + 3] = '1';
  expect_window(buf.local_map.data(), want, "obstacles");
  expect_window(buf.local_map.data() + 121, others, "agents");
}

// Local goals: agent at (5,5) of an open 11x11 map, FOV 5 (R = 2). Goals (offsets from the agent,
// squared distance):
//   g0 (+2,+2) 8   g1 (0,+1) 1   g2 (-1,0) 1   g3 (0,-3) outside   g4 (+1,+1) 2   g5 (-2,-2) 8
// Nearest first, ties by goal id: g1, g2, g4, g0, g5. Rows are (drow/2, dcol/2).
TEST(Observation, LocalGoalsNearestFirstTiesByIdCappedAndPadded) {
  const std::vector<std::string> map(11, std::string(11, '.'));
  const std::vector<Cell> goals = {{7, 7}, {5, 6}, {4, 5}, {5, 2}, {6, 6}, {3, 3}};
  const std::vector<float> all = {0.0f, 0.5f, -0.5f, 0.0f, 0.5f, 0.5f, 1.0f, 1.0f, -1.0f, -1.0f};
  for (const int K : {2, 3, 5, 8}) {
    SCOPED_TRACE("max_local_goals = " + std::to_string(K));
    GapEnv env(hand_config(1, 6, 5, K));
    env.reset_to(grid_from_strings(map, "t"), {{5, 5}}, goals);
    Filled buf(env.spec());
    env.write_observations(buf.view());
    const int shown = std::min(K, 5);
    EXPECT_EQ(buf.local_goals_count[0], shown);
    ASSERT_EQ(buf.local_goals.size(), static_cast<size_t>(2 * K));
    for (int q = 0; q < K; ++q) {
      EXPECT_EQ(buf.local_goals[2 * q], q < shown ? all[2 * q] : 0.0f) << "row " << q;
      EXPECT_EQ(buf.local_goals[2 * q + 1], q < shown ? all[2 * q + 1] : 0.0f) << "row " << q;
    }
  }
}

// A collected goal leaves the local goals: the agent steps right onto g1 (5,6); from (5,6) the
// remaining goals in view are g0 (+2,+1) 5, g2 (-1,-1) 2, g4 (+1,0) 1, g5 (-2,-3) outside:
// order g4, g2, g0.
TEST(Observation, LocalGoalsUpdateAfterCollection) {
  const std::vector<std::string> map(11, std::string(11, '.'));
  GapEnv env(hand_config(1, 6, 5, 4));
  env.reset_to(grid_from_strings(map, "t"), {{5, 5}},
               {{7, 7}, {5, 6}, {4, 5}, {5, 2}, {6, 6}, {3, 3}});
  const int32_t right = kRight;
  ASSERT_EQ(env.step(&right).goals_collected, 1);
  Filled buf(env.spec());
  env.write_observations(buf.view());
  EXPECT_EQ(buf.local_goals_count[0], 3);
  const std::vector<float> want = {0.5f, 0.0f, -0.5f, -0.5f, 1.0f, 0.5f, 0.0f, 0.0f};
  for (size_t q = 0; q < want.size(); ++q) EXPECT_EQ(buf.local_goals[q], want[q]) << q;
}

// Goal distribution on the sector boundaries. Agent at (10,10) of an open 21x21 map
// (diagonal sqrt(21^2 + 21^2) = 21 sqrt 2). Sector k covers [45k, 45k + 45) degrees of
// atan2(-drow, dcol), so a goal exactly on angle 45k lies in sector k:
//   0 deg   (0,+1)  -> s0, dist 1        45 deg  (-2,+2) -> s1, 2 sqrt2
//   90 deg  (-3,0)  -> s2, 3             135 deg (-4,-4) -> s3, 4 sqrt2
//   180 deg (0,-5)  -> s4, 5             225 deg (+6,-6) -> s5, 6 sqrt2
//   270 deg (+7,0)  -> s6, 7             315 deg (+8,+8) -> s7, 8 sqrt2
// Two farther goals, (0,+9) in s0 and (-9,0) in s2, must not replace the nearest ones.
TEST(Observation, GoalDistSectorBoundaries) {
  const std::vector<std::string> map(21, std::string(21, '.'));
  const Cell me{10, 10};
  const std::vector<std::pair<int, int>> offsets = {{0, 1},  {-2, 2}, {-3, 0}, {-4, -4}, {0, -5},
                                                    {6, -6}, {7, 0},  {8, 8},  {0, 9},   {-9, 0}};
  std::vector<Cell> goals;
  for (auto [dr, dc] : offsets) goals.push_back({me.row + dr, me.col + dc});
  GapEnv env(hand_config(1, static_cast<int>(goals.size()), 11));
  env.reset_to(grid_from_strings(map, "t"), {me}, goals);
  Filled buf(env.spec());
  env.write_observations(buf.view());
  const double diag = std::sqrt(21.0 * 21 + 21.0 * 21);
  const double s2 = std::sqrt(2.0);
  const double want[8] = {1, 2 * s2, 3, 4 * s2, 5, 6 * s2, 7, 8 * s2};
  for (int k = 0; k < 8; ++k)
    EXPECT_FLOAT_EQ(buf.goal_dist[k], static_cast<float>(want[k] / diag)) << "sector " << k;
}

// Just off the boundaries, and empty sectors. Agent at (10,10) of an open 21x21 map:
//   (-1,+3): 18.4 deg -> s0 (dist sqrt10)     (-3,+1): 71.6 deg  -> s1 (sqrt10)
//   (+1,-3): 198.4 deg -> s4 (sqrt10)        (+3,+1): 288.4 deg -> s6 (sqrt10)
// Sectors 2, 3, 5, 7 are empty (-1).
TEST(Observation, GoalDistInteriorAnglesAndEmptySectors) {
  const std::vector<std::string> map(21, std::string(21, '.'));
  GapEnv env(hand_config(1, 4, 11));
  env.reset_to(grid_from_strings(map, "t"), {{10, 10}}, {{9, 13}, {7, 11}, {11, 7}, {13, 11}});
  Filled buf(env.spec());
  env.write_observations(buf.view());
  const float d = static_cast<float>(std::sqrt(10.0) / std::sqrt(882.0));
  const float want[8] = {d, d, -1.0f, -1.0f, d, -1.0f, d, -1.0f};
  for (int k = 0; k < 8; ++k) EXPECT_FLOAT_EQ(buf.goal_dist[k], want[k]) << "sector " << k;
}

// Every offset of a 9x9 map around the agent at (4,4), one goal at a time: exactly one sector
// holds a value, the one an independent angle computation picks, with value |offset| / diag.
TEST(Observation, GoalDistEveryOffsetLandsInItsSector) {
  const std::vector<std::string> map(9, std::string(9, '.'));
  const Grid grid = grid_from_strings(map, "t");
  GapEnv env(hand_config(1, 1, 11));
  Filled buf(env.spec());
  for (int r = 0; r < 9; ++r)
    for (int c = 0; c < 9; ++c) {
      if (r == 4 && c == 4) continue;
      const int dr = r - 4, dc = c - 4;
      // Exact angle for the boundary directions, atan2 for the rest.
      double deg;
      if (dr == 0)
        deg = dc > 0 ? 0 : 180;
      else if (dc == 0)
        deg = dr < 0 ? 90 : 270;
      else if (dr == -dc)
        deg = dc > 0 ? 45 : 225;
      else if (dr == dc)
        deg = dc > 0 ? 315 : 135;
      else
        deg = std::fmod(std::atan2(-dr, dc) * 180.0 / M_PI + 360.0, 360.0);
      const int sector = static_cast<int>(deg / 45.0);
      env.reset_to(grid, {{4, 4}}, {{r, c}});
      env.write_observations(buf.view());
      for (int k = 0; k < 8; ++k) {
        const float want =
            k == sector
                ? static_cast<float>(std::sqrt(double(dr * dr + dc * dc)) / std::sqrt(162.0))
                : -1.0f;
        EXPECT_FLOAT_EQ(buf.goal_dist[k], want)
            << "offset (" << dr << "," << dc << ") sector " << k;
      }
    }
}

// A rectangular 3x7 map: the diagonal is sqrt(3^2 + 7^2) = sqrt 58. Agent (1,0), goal (1,6):
// distance 6, sector 0.
TEST(Observation, GoalDistUsesRectangularDiagonal) {
  GapEnv env(hand_config(1, 1, 3));
  env.reset_to(grid_from_strings({".......", ".......", "......."}, "t"), {{1, 0}}, {{1, 6}});
  Filled buf(env.spec());
  env.write_observations(buf.view());
  EXPECT_FLOAT_EQ(buf.goal_dist[0], static_cast<float>(6.0 / std::sqrt(58.0)));
  for (int k = 1; k < 8; ++k) EXPECT_EQ(buf.goal_dist[k], -1.0f);
}

// The goal_dist extras (not in the paper). An open 9x9 map (diagonal sqrt 162), 4 goals:
//   A0 (4,4): g0 (2,7) = (-2,+3) 33.7 deg s0; g1 (4,8) = (0,+4) s0; g2 (0,4) = (-4,0) s2;
//             g3 (7,1) = (+3,-3) 225 deg s5.  Counts /4: s0 .5, s2 .25, s5 .25.
//   A1 (1,7): g0 (+1,0) s6; g1 (+3,+1) 288.4 deg s6; g2 (-1,-3) 161.6 deg s3; g3 (+6,-6) s5.
//   A2 (8,0): see below. Teammate offsets, other agents in index order, / sqrt 162:
//   A0: A1 (-3,+3), A2 (+4,-4); A1: A0 (+3,-3), A2 (+7,-7).
// A1 steps down onto g0 and collects it: A0's s0 count drops to .25, A1 at (2,7) sees g1
// (+2,+1) s6, g2 (-2,-3) s3, g3 (+5,-6) 219.8 deg s4, and A0's offset to A1 is (-2,+3).
TEST(Observation, GoalDistExtrasCountsAndTeammateOffsets) {
  const Grid grid = grid_from_strings(std::vector<std::string>(9, std::string(9, '.')), "t");
  const std::vector<Cell> agents = {{4, 4}, {1, 7}, {8, 0}};
  const std::vector<Cell> goals = {{2, 7}, {4, 8}, {0, 4}, {7, 1}};
  ScenarioConfig c = hand_config(3, 4, 5);
  c.goal_dist_counts = true;
  c.teammate_offsets = true;
  GapEnv env(c);
  ASSERT_EQ(env.spec().goal_dist_size(), 8 + 8 + 4);
  env.reset_to(grid, agents, goals);
  Filled buf(env.spec());
  env.write_observations(buf.view());
  const float u = static_cast<float>(std::sqrt(162.0));
  auto expect_row = [&](int agent, const std::vector<float>& counts,
                        const std::vector<float>& offsets, const std::string& what) {
    const float* row = buf.goal_dist.data() + agent * 20;
    for (int k = 0; k < 8; ++k)
      EXPECT_FLOAT_EQ(row[8 + k], counts[k]) << what << " agent " << agent << " count " << k;
    for (size_t q = 0; q < offsets.size(); ++q)
      EXPECT_FLOAT_EQ(row[16 + q], offsets[q] / u) << what << " agent " << agent << " offset " << q;
  };
  expect_row(0, {.5f, 0, .25f, 0, 0, .25f, 0, 0}, {-3, 3, 4, -4}, "start");
  expect_row(1, {0, 0, 0, .25f, 0, .25f, .5f, 0}, {3, -3, 7, -7}, "start");
  // A2 (8,0): g0 (-6,+7) 40.6 deg s0, g1 (-4,+8) s0, g2 (-8,+4) 63.4 deg s1, g3 (-1,+1) s1.
  expect_row(2, {.5f, .5f, 0, 0, 0, 0, 0, 0}, {-4, 4, -7, 7}, "start");
  // The nearest distances still come first: A0's s0 holds g0 at sqrt 13.
  EXPECT_FLOAT_EQ(buf.goal_dist[0], static_cast<float>(std::sqrt(13.0) / std::sqrt(162.0)));

  const int32_t moves[3] = {0, 2, 0};  // A1 down onto g0
  ASSERT_EQ(env.step(moves).goals_collected, 1);
  env.write_observations(buf.view());
  expect_row(0, {.25f, 0, .25f, 0, 0, .25f, 0, 0}, {-2, 3, 4, -4}, "after g0");
  expect_row(1, {0, 0, 0, .25f, .25f, 0, .25f, 0}, {2, -3, 6, -7}, "after g0");

  // Offsets alone follow the 8 distances directly.
  ScenarioConfig only = hand_config(3, 4, 5);
  only.teammate_offsets = true;
  GapEnv plain(only);
  ASSERT_EQ(plain.spec().goal_dist_size(), 8 + 4);
  plain.reset_to(grid, agents, goals);
  Filled out(plain.spec());
  plain.write_observations(out.view());
  EXPECT_FLOAT_EQ(out.goal_dist[12 + 8], 3 / u);  // agent 1, first offset (A0's drow)
  EXPECT_FLOAT_EQ(out.goal_dist[12 + 11], -7 / u);
}

// goal_dist_move_hints (not in the paper): per sector, per move up/down/left/right, +1 when the
// move shortens the maze path to the sector's nearest goal, -1 when it lengthens it, 0 when it is
// blocked or the goal cannot be reached. A 5x8 map with a wall above the agent A (2,3):
//   r0 ........     g0 (0,3): (-2,0) sector 2, path 8 round either end of the wall (Manhattan 2)
//   r1 .#####..     g1 (4,0): (+2,-3) 213.7 deg sector 4, path 5
//   r2 ...A....     g2 (4,6): (+2,+3) 326.3 deg sector 7, walled in: unreachable
//   r3 ......#.
//   r4 .....#.#
// From A: up is the wall (0 for every goal); g0: down 9 (-1), left 7 (+1), right 7 (+1);
// g1: down 4 (+1), left 4 (+1), right 6 (-1); g2 is sector 7's nearest by Euclidean distance and
// gives 0s. After A steps left to (2,2): g0 (-2,+1) 63.4 deg is in sector 1, path 7: down 8 (-1),
// left 6 (+1), right 8 (-1); g1 (+2,-2) 225 deg is in sector 5, path 4: down 3 (+1), left 3 (+1),
// right 5 (-1).
TEST(Observation, GoalDistMoveHints) {
  const Grid grid =
      grid_from_strings({"........", ".#####..", "........", "......#.", ".....#.#"}, "t");
  ScenarioConfig c = hand_config(1, 3, 5);
  c.goal_dist_move_hints = true;
  GapEnv env(c);
  ASSERT_EQ(env.spec().goal_dist_size(), 8 + 32);
  env.reset_to(grid, {{2, 3}}, {{0, 3}, {4, 0}, {4, 6}});
  ASSERT_EQ(env.geodesic(grid.index(2, 3), 0), 8);
  ASSERT_EQ(env.geodesic(grid.index(2, 3), 2), kUnreachable);
  Filled buf(env.spec());
  auto expect_hints = [&](const std::vector<std::vector<float>>& want, const std::string& what) {
    for (int s = 0; s < 8; ++s)
      for (int a = 0; a < 4; ++a)
        EXPECT_FLOAT_EQ(buf.goal_dist[8 + 4 * s + a], want[s][a])
            << what << ": sector " << s << " move " << a + 1;
  };
  const std::vector<float> none = {0, 0, 0, 0};
  env.write_observations(buf.view());
  expect_hints({none, none, {0, -1, 1, 1}, none, {0, 1, 1, -1}, none, none, none}, "start");
  // The distances are unchanged: sector 7 holds the walled-in g2's Euclidean distance.
  EXPECT_FLOAT_EQ(buf.goal_dist[7], static_cast<float>(std::sqrt(13.0) / std::sqrt(89.0)));

  const int32_t left[1] = {3};
  env.step(left);
  env.write_observations(buf.view());
  expect_hints({none, {0, -1, 1, -1}, none, none, none, {0, 1, 1, -1}, none, none}, "after left");

  // By path length, the walled-in goal is no sector's nearest: sector 7 reads -1 and 0s.
  c.goal_dist_metric = "geodesic";
  GapEnv by_path(c);
  by_path.reset_to(grid, {{2, 3}}, {{0, 3}, {4, 0}, {4, 6}});
  by_path.write_observations(buf.view());
  EXPECT_FLOAT_EQ(buf.goal_dist[7], -1.0f);
  expect_hints({none, none, {0, -1, 1, 1}, none, {0, 1, 1, -1}, none, none, none}, "geodesic");

  // The hints come last, after the counts and the teammate offsets.
  c.goal_dist_metric = "euclidean";
  c.goal_dist_counts = true;
  c.teammate_offsets = true;
  c.n_agents = 2;
  GapEnv all(c);
  ASSERT_EQ(all.spec().goal_dist_size(), 8 + 8 + 2 + 32);
  all.reset_to(grid, {{2, 3}, {0, 0}}, {{0, 3}, {4, 0}, {4, 6}});
  ObsBuffers out(all.spec());
  all.write_observations(out.view());
  EXPECT_FLOAT_EQ(out.goal_dist[18 + 4 * 2 + 1], -1.0f);  // agent 0, sector 2, down
  EXPECT_FLOAT_EQ(out.goal_dist[18 + 4 * 4 + 3], -1.0f);  // agent 0, sector 4, right
  EXPECT_FLOAT_EQ(out.goal_dist[18 + 4 * 2 + 2], 1.0f);   // agent 0, sector 2, left
}

// move_hints_paths = view: the paths stay inside the agent's window, and a sector's goal is its
// nearest visible one by that path. The map above plus g3 (0,2) = (-2,-1) 116.6 deg, sector 2:
// farther than g0 by straight line (sqrt 5 against 2) but nearer by path (7 round the left end
// against 8). With fov 7 (R = 3) the window spans columns 0-6, both ends of the wall are inside:
//   sector 2: g3, down 8 (-1), left 6 (+1), right 8 round the right end (-1), up the wall (0);
//   sector 4: g1 (4,0) as before (0, +1, +1, -1); sector 7: g2 walled in, 0s.
// With fov 5 (R = 2, columns 1-5) the wall spans the window: g0 and g3 are cut off, g1 and g2
// are out of view, so every hint is 0, where the map's paths still give sector 2's g0 hints.
TEST(Observation, GoalDistMoveHintsInView) {
  const Grid grid =
      grid_from_strings({"........", ".#####..", "........", "......#.", ".....#.#"}, "t");
  const std::vector<Cell> goals = {{0, 3}, {4, 0}, {4, 6}, {0, 2}};
  auto hints_of = [&](int fov, const std::string& paths) {
    ScenarioConfig c = hand_config(1, 4, fov);
    c.goal_dist_move_hints = true;
    c.move_hints_paths = paths;
    GapEnv env(c);
    env.reset_to(grid, {{2, 3}}, goals);
    Filled buf(env.spec());
    env.write_observations(buf.view());
    return std::vector<float>(buf.goal_dist.begin() + 8, buf.goal_dist.begin() + 40);
  };
  auto expect = [](const std::vector<float>& got, const std::vector<std::vector<float>>& want,
                   const std::string& what) {
    for (int s = 0; s < 8; ++s)
      for (int a = 0; a < 4; ++a)
        EXPECT_FLOAT_EQ(got[4 * s + a], want[s][a]) << what << ": sector " << s << " move " << a;
  };
  const std::vector<float> none = {0, 0, 0, 0};
  expect(hints_of(7, "view"), {none, none, {0, -1, 1, -1}, none, {0, 1, 1, -1}, none, none, none},
         "view, fov 7");
  expect(hints_of(5, "view"), {none, none, none, none, none, none, none, none}, "view, fov 5");
  // The map's paths report goal_dist's goal, g0 (nearest by straight line), whatever the FOV.
  expect(hints_of(5, "map"), {none, none, {0, -1, 1, 1}, none, {0, 1, 1, -1}, none, none, none},
         "map, fov 5");
}

// goal_dist_unit: view_radius divides by R = fov / 2 instead of the diagonal. The sector test's
// goals with fov 11 (R = 5): distances 1, 2 sqrt2, ..., 8 sqrt2 over 5; fov 7 (R = 3) over 3.
TEST(Observation, GoalDistInViewRadii) {
  const std::vector<std::string> map(21, std::string(21, '.'));
  const Cell me{10, 10};
  const std::vector<std::pair<int, int>> offsets = {{0, 1},  {-2, 2}, {-3, 0}, {-4, -4},
                                                    {0, -5}, {6, -6}, {7, 0},  {8, 8}};
  std::vector<Cell> goals;
  for (auto [dr, dc] : offsets) goals.push_back({me.row + dr, me.col + dc});
  const double s2 = std::sqrt(2.0);
  const double dist[8] = {1, 2 * s2, 3, 4 * s2, 5, 6 * s2, 7, 8 * s2};
  for (const int fov : {11, 7}) {
    ScenarioConfig config = hand_config(1, static_cast<int>(goals.size()), fov);
    config.goal_dist_unit = "view_radius";
    GapEnv env(config);
    env.reset_to(grid_from_strings(map, "t"), {me}, goals);
    Filled buf(env.spec());
    env.write_observations(buf.view());
    const double radius = fov / 2;
    for (int k = 0; k < 8; ++k)
      EXPECT_FLOAT_EQ(buf.goal_dist[k], static_cast<float>(dist[k] / radius))
          << "fov " << fov << " sector " << k;
  }
  ScenarioConfig bad = hand_config(1, 1, 11);
  bad.goal_dist_unit = "cells";
  try {
    GapEnv env(bad);
    FAIL() << "goal_dist_unit 'cells' accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("goal_dist_unit = 'cells' is invalid: expected diagonal "
                                         "or view_radius"),
              std::string::npos)
        << e.what();
  }
}

// goal_dist_metric: geodesic reports each sector's nearest goal by maze path length. A 5x5 map
// with a wall in column 1 open only at row 0 (unit: the diagonal sqrt 50):
//   col 01234
//   0   .....        agent (4,0); g0 (4,2): sector 0, Euclidean 2, path 4 + 2 + 4 = 10
//   1   .#..g1       g1 (1,4): atan2(3, 4) = 36.9 deg, sector 0, Euclidean 5, path 4 + 4 + 1 = 9
//   2   .#...        g2 (0,0): sector 2, Euclidean 4 = path 4
//   3   .#...
//   4   A#g0.
// So sector 0 shows g0 at 2 by Euclid and g1 at 9 by path. After a step up to (3,0): g1 is
// (-2,+4), sector 0, path 8; g0 is (+1,+2), atan2(-1, 2) -> 333 deg, sector 7, path 3 + 2 + 4 = 9;
// g2 path 3.
TEST(Observation, GoalDistGeodesicTakesTheNearestByPath) {
  const auto grid = grid_from_strings({".....", ".#...", ".#...", ".#...", ".#..."}, "t");
  const std::vector<Cell> goals = {{4, 2}, {1, 4}, {0, 0}};
  const double unit = std::sqrt(50.0);
  auto expect_sectors = [&](const float* got, const std::vector<std::pair<int, double>>& want,
                            const std::string& what) {
    for (int k = 0; k < 8; ++k) {
      float expected = -1.0f;
      for (auto [sector, d] : want)
        if (sector == k) expected = static_cast<float>(d / unit);
      EXPECT_FLOAT_EQ(got[k], expected) << what << " sector " << k;
    }
  };
  // One agent at `me`, FOV 5: the observation with goal_dist_metric `metric`.
  auto observe = [](const std::string& metric, const Grid& map, Cell me,
                    const std::vector<Cell>& at) {
    ScenarioConfig c = hand_config(1, static_cast<int>(at.size()), 5);
    c.goal_dist_metric = metric;
    GapEnv e(c);
    e.reset_to(map, {me}, at);
    Filled out(e.spec());
    e.write_observations(out.view());
    return out;
  };
  const Filled plain_buf = observe("euclidean", grid, {4, 0}, goals);
  expect_sectors(plain_buf.goal_dist.data(), {{0, 2.0}, {2, 4.0}}, "euclidean");

  ScenarioConfig config = hand_config(1, 3, 5);
  config.goal_dist_metric = "geodesic";
  GapEnv env(config);
  env.reset_to(grid, {{4, 0}}, goals);
  Filled buf(env.spec());
  env.write_observations(buf.view());
  expect_sectors(buf.goal_dist.data(), {{0, 9.0}, {2, 4.0}}, "geodesic at (4,0)");
  // Everything else is the same as with the Euclidean metric.
  EXPECT_EQ(buf.local_map, plain_buf.local_map);
  EXPECT_EQ(buf.local_goals, plain_buf.local_goals);
  EXPECT_EQ(buf.state, plain_buf.state);

  const int32_t up = 1;
  ASSERT_EQ(env.step(&up).collisions, 0);
  env.write_observations(buf.view());
  expect_sectors(buf.goal_dist.data(), {{0, 8.0}, {2, 3.0}, {7, 9.0}}, "geodesic at (3,0)");

  // A goal behind a full wall (its own component) is left out, even when it comes after a
  // reachable goal of the same sector: from (2,0), g0 (2,1) and g1 (2,4) are both in sector 0;
  // g2 (0,0) is (-2, 0), sector 2, 2 either way; g3 (4,1) is (+2,+1), atan2(-2, 1) -> 296.6
  // deg, sector 6, Euclidean sqrt 5, path 2 + 1 = 3. (reset_to places goals where it is told;
  // the generator puts agents and goals in one component.)
  const auto split = grid_from_strings({"..#..", "..#..", "..#..", "..#..", "..#.."}, "t");
  const std::vector<Cell> behind = {{2, 1}, {2, 4}, {0, 0}, {4, 1}};
  expect_sectors(observe("euclidean", split, {2, 0}, behind).goal_dist.data(),
                 {{0, 1.0}, {2, 2.0}, {6, std::sqrt(5.0)}}, "euclidean, split map");
  expect_sectors(observe("geodesic", split, {2, 0}, behind).goal_dist.data(),
                 {{0, 1.0}, {2, 2.0}, {6, 3.0}}, "geodesic, split map");

  ScenarioConfig bad = hand_config(1, 1, 11);
  bad.goal_dist_metric = "manhattan";
  try {
    GapEnv rejected(bad);
    FAIL() << "goal_dist_metric 'manhattan' accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "goal_dist_metric = 'manhattan' is invalid: expected euclidean or geodesic"),
              std::string::npos)
        << e.what();
  }
}

// State layout on a walled 5x5 map (geodesic divisor rows + cols = 10), FOV 5 (R = 2),
// 2 agents, 3 goals:
//   #####     a0 (1,1), a1 (3,3); g0 (1,3), g1 (3,1), g2 (2,3)
//   #...#     geodesic a0: g0 2, g1 2, g2 3 (around the pillar (2,2) via (1,2),(1,3))
//   #.#.#              a1: g0 2, g1 2, g2 1
//   #...#
//   #####
// state = [2,2,3, 2,2,1]/10 then per agent [obstacles, agents, goals] 5x5 each.
TEST(Observation, StateLayoutGeodesicThenThreeChannelMaps) {
  const std::vector<std::string> map = {"#####", "#...#", "#.#.#", "#...#", "#####"};
  GapEnv env(hand_config(2, 3, 5));
  env.reset_to(grid_from_strings(map, "t"), {{1, 1}, {3, 3}}, {{1, 3}, {3, 1}, {2, 3}});
  const EnvSpec& s = env.spec();
  ASSERT_EQ(s.state_size(), 6 + 2 * 3 * 25);
  Filled buf(s);
  env.write_observations(buf.view());
  const std::vector<float> geo = {0.2f, 0.2f, 0.3f, 0.2f, 0.2f, 0.1f};
  for (int q = 0; q < 6; ++q) EXPECT_FLOAT_EQ(buf.state[q], geo[q]) << q;
  const float* m0 = buf.state.data() + 6;
  // a0 (1,1) sees rows -1..3, cols -1..3.
  expect_window(m0, {"11111", "11111", "11000", "11010", "11000"}, "a0 obstacles");
  expect_window(m0 + 25, {"00000", "00000", "00000", "00000", "00001"}, "a0 agents");
  expect_window(m0 + 50, {"00000", "00000", "00001", "00001", "00100"}, "a0 goals");
  // a1 (3,3) sees rows 1..5, cols 1..5.
  const float* m1 = m0 + 75;
  expect_window(m1, {"00011", "01011", "00011", "11111", "11111"}, "a1 obstacles");
  expect_window(m1 + 25, {"10000", "00000", "00000", "00000", "00000"}, "a1 agents");
  expect_window(m1 + 50, {"00100", "00100", "10000", "00000", "00000"}, "a1 goals");
  // The state's first two channels equal each agent's local map.
  for (int i = 0; i < 2; ++i)
    for (int q = 0; q < 50; ++q)
      EXPECT_EQ(buf.state[6 + i * 75 + q], buf.local_map[i * 50 + q]) << i << " " << q;

  // a1 moves up onto g2 (2,3). Geodesic a0: g0 2, g1 2, g2 collected (-1);
  // a1 (2,3): g0 1, g1 (2,3)->(3,3)->(3,2)->(3,1) 3, g2 -1.
  const int32_t actions[] = {kStay, kUp};
  ASSERT_EQ(env.step(actions).goals_collected, 1);
  env.write_observations(buf.view());
  const std::vector<float> geo2 = {0.2f, 0.2f, -1.f, 0.1f, 0.3f, -1.f};
  for (int q = 0; q < 6; ++q) EXPECT_FLOAT_EQ(buf.state[q], geo2[q]) << q;
  // a0 now sees a1 at (+1,+2) and no longer g2.
  expect_window(m0 + 25, {"00000", "00000", "00000", "00001", "00000"}, "a0 agents after");
  expect_window(m0 + 50, {"00000", "00000", "00001", "00000", "00100"}, "a0 goals after");
}

// An unreachable goal (only possible through reset_to on a split map) is written as -1, like a
// collected one: no path to it.
// Map 3x5 with a wall column: agent (0,0), goal (0,4) on the other side.
TEST(Observation, UnreachableGoalGeodesic) {
  GapEnv env(hand_config(1, 2, 3));
  env.reset_to(grid_from_strings({"..#..", "..#..", "..#.."}, "t"), {{0, 0}}, {{0, 4}, {2, 1}});
  Filled buf(env.spec());
  env.write_observations(buf.view());
  EXPECT_EQ(env.geodesic(env.grid().index(0, 0), 0), -1);
  EXPECT_FLOAT_EQ(buf.state[0], -1.0f);
  EXPECT_FLOAT_EQ(buf.state[1], 3.0f / 8.0f);  // path length 3, divisor rows + cols = 3 + 5
}

// Null pointers skip parts; each part written alone equals the part of a full write.
TEST(Observation, PartialOutputsMatchFullWrite) {
  const std::vector<std::string> map = {"#####", "#...#", "#.#.#", "#...#", "#####"};
  GapEnv env(hand_config(2, 3, 5, 2));
  env.reset_to(grid_from_strings(map, "t"), {{1, 1}, {3, 3}}, {{1, 3}, {3, 1}, {2, 3}});
  Filled full(env.spec());
  env.write_observations(full.view());
  Filled part(env.spec());
  ObsOut only;
  only.state = part.state.data();
  env.write_observations(only);
  EXPECT_EQ(part.state, full.state);
  EXPECT_EQ(part.local_map, std::vector<float>(part.local_map.size(), 77.0f));
  ObsOut goals_only;
  goals_only.goal_dist = part.goal_dist.data();
  goals_only.local_goals_count = part.local_goals_count.data();
  env.write_observations(goals_only);
  EXPECT_EQ(part.goal_dist, full.goal_dist);
  EXPECT_EQ(part.local_goals_count, full.local_goals_count);
  EXPECT_EQ(part.local_goals, std::vector<float>(part.local_goals.size(), 77.0f));
}

// Shapes follow from the config alone (before any env): n = 3, g = 7, fov = 7, K = 4.
//   local_map 2*49 = 98, local_goals 2*4 = 8, goal_dist 8, s_geodesic 3*7 = 21,
//   s_map 3*3*49 = 441, state 462, R = 3.
TEST(Observation, SpecShapesFromConfig) {
  ScenarioConfig c = hand_config(3, 7, 7, 4);
  c.episode_limit = 33;
  const EnvSpec s = make_spec(c);
  EXPECT_EQ(s.n_agents, 3);
  EXPECT_EQ(s.n_goals, 7);
  EXPECT_EQ(s.fov, 7);
  EXPECT_EQ(s.view_radius, 3);
  EXPECT_EQ(s.max_local_goals, 4);
  EXPECT_EQ(s.episode_limit, 33);
  EXPECT_EQ(s.n_actions, 5);
  EXPECT_EQ(s.fov_cells(), 49);
  EXPECT_EQ(s.local_map_size(), 98);
  EXPECT_EQ(s.local_goals_size(), 8);
  EXPECT_EQ(s.goal_dist_size(), 8);
  EXPECT_EQ(s.state_geodesic_size(), 21);
  EXPECT_EQ(s.state_map_size(), 441);
  EXPECT_EQ(s.state_size(), 462);
  const ObsBuffers b(s);
  EXPECT_EQ(b.local_map.size(), 3u * 98);
  EXPECT_EQ(b.local_goals.size(), 3u * 8);
  EXPECT_EQ(b.local_goals_count.size(), 3u);
  EXPECT_EQ(b.goal_dist.size(), 3u * 8);
  EXPECT_EQ(b.state.size(), 462u);
  // The paper's default: 4 agents, 10 goals, FOV 11: state 40 + 4*3*121 = 1492.
  const EnvSpec d = make_spec(ScenarioConfig{});
  EXPECT_EQ(d.local_map_size(), 242);
  EXPECT_EQ(d.local_goals_size(), 32);
  EXPECT_EQ(d.state_size(), 1492);
  // The env reports the same spec.
  GapEnv env(c);
  EXPECT_EQ(env.spec().state_size(), 462);
}

// An independent shortest-path search for the geodesic checks: Dijkstra with a binary heap over
// (row, col) pairs, neighbours by explicit bounds tests, returning -1 where unreachable.
std::vector<int> dijkstra_from(const std::vector<std::string>& rows, int sr, int sc) {
  const int R = static_cast<int>(rows.size()), C = static_cast<int>(rows[0].size());
  std::vector<int> dist(static_cast<size_t>(R * C), -1);
  if (rows[sr][sc] == '#') return dist;
  using Item = std::pair<int, std::pair<int, int>>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  dist[sr * C + sc] = 0;
  heap.push({0, {sr, sc}});
  const int dr[4] = {1, 0, -1, 0}, dc[4] = {0, 1, 0, -1};
  while (!heap.empty()) {
    const auto [d, rc] = heap.top();
    heap.pop();
    if (d > dist[rc.first * C + rc.second]) continue;
    for (int k = 0; k < 4; ++k) {
      const int r = rc.first + dr[k], c = rc.second + dc[k];
      if (r < 0 || r >= R || c < 0 || c >= C || rows[r][c] == '#') continue;
      int& slot = dist[r * C + c];
      if (slot < 0 || d + 1 < slot) {
        slot = d + 1;
        heap.push({d + 1, {r, c}});
      }
    }
  }
  return dist;
}

// bfs_distance_field against Dijkstra on hand-checked and random maps, including rectangular
// maps without a wall ring (the BFS must not wrap around row ends) and blocked sources.
TEST(Geodesic, BfsFieldMatchesDijkstraOnRandomRectangularMaps) {
  // Hand check: 3x4, source (0,0); the wall at (0,1),(1,1) forces the path down and around.
  //   .#..     0 - 6 7
  //   .#..     1 - 5 6
  //   ....     2 3 4 5
  std::vector<int32_t> dist, queue;
  const Grid hand = grid_from_strings({".#..", ".#..", "...."}, "t");
  bfs_distance_field(hand, {0, 0}, dist, queue);
  EXPECT_EQ(dist, (std::vector<int32_t>{0, -1, 6, 7, 1, -1, 5, 6, 2, 3, 4, 5}));
  bfs_distance_field(hand, {0, 1}, dist, queue);  // a blocked source reaches nothing
  EXPECT_EQ(dist, std::vector<int32_t>(12, kUnreachable));

  Rng rng(2024);
  for (int trial = 0; trial < 200; ++trial) {
    const int R = 1 + static_cast<int>(rng.below(12)), C = 1 + static_cast<int>(rng.below(12));
    std::vector<std::string> rows(static_cast<size_t>(R), std::string(static_cast<size_t>(C), '.'));
    for (auto& row : rows)
      for (auto& ch : row) ch = rng.uniform01() < 0.3 ? '#' : '.';
    const Grid grid = grid_from_strings(rows, "random");
    const int source = static_cast<int>(rng.below(static_cast<uint64_t>(R * C)));
    bfs_distance_field(grid, grid.cell(source), dist, queue);
    const std::vector<int> want = dijkstra_from(rows, source / C, source % C);
    ASSERT_EQ(dist.size(), want.size());
    for (int c = 0; c < R * C; ++c)
      ASSERT_EQ(dist[c], want[c]) << "trial " << trial << " " << R << "x" << C << " cell " << c;
  }
}

// GapEnv::geodesic after reset_to on random rectangular maps without a wall ring (1x1 up to
// 12x12, 30% walls, so many cells are cut off): every cell against Dijkstra from every goal.
TEST(Geodesic, EnvFieldsMatchDijkstraOnMapsWithoutWallRing) {
  Rng rng(77);
  int maps = 0;
  while (maps < 200) {
    const int R = 1 + static_cast<int>(rng.below(12)), C = 1 + static_cast<int>(rng.below(12));
    std::vector<std::string> rows(static_cast<size_t>(R), std::string(static_cast<size_t>(C), '.'));
    std::vector<Cell> free_cells;
    for (int r = 0; r < R; ++r)
      for (int c = 0; c < C; ++c) {
        if (rng.uniform01() < 0.3)
          rows[r][c] = '#';
        else
          free_cells.push_back({r, c});
      }
    if (free_cells.size() < 3) continue;
    for (size_t i = 0; i < 3; ++i)
      std::swap(free_cells[i], free_cells[i + rng.below(free_cells.size() - i)]);
    GapEnv env(hand_config(1, 2, 3));
    env.reset_to(grid_from_strings(rows, "random"), {free_cells[0]},
                 {free_cells[1], free_cells[2]});
    for (int k = 0; k < 2; ++k) {
      const std::vector<int> want =
          dijkstra_from(rows, free_cells[1 + k].row, free_cells[1 + k].col);
      for (int cell = 0; cell < R * C; ++cell)
        ASSERT_EQ(env.geodesic(cell, k), want[cell])
            << "map " << maps << " " << R << "x" << C << " goal " << k << " cell " << cell;
    }
    ++maps;
  }
}

// GapEnv::geodesic after reset on generated maps (three sizes, 200 maps in all) equals Dijkstra
// from each goal, for every cell, and the state's s_geodesic is that distance / (rows + cols).
TEST(Geodesic, EnvFieldsMatchDijkstraOnGeneratedMaps) {
  ScenarioConfig c;
  c.n_agents = 3;
  c.n_goals = 5;
  int maps = 0;
  for (const int size : {6, 14, 24}) {
    c.maze.size_min = c.maze.size_max = size;
    c.maze.density_min = 0.2;
    c.maze.density_max = 0.45;
    GapEnv env(c);
    ObsBuffers buf(env.spec());
    for (uint64_t seed = 0; seed < (size == 24 ? 40u : 80u); ++seed, ++maps) {
      env.reset(derive_seed(99, static_cast<uint64_t>(size), seed));
      const std::vector<std::string> rows = env.grid().to_strings();
      for (int k = 0; k < c.n_goals; ++k) {
        const Cell g = env.goal_cells()[k];
        const std::vector<int> want = dijkstra_from(rows, g.row, g.col);
        for (int cell = 0; cell < env.grid().num_cells(); ++cell)
          ASSERT_EQ(env.geodesic(cell, k), want[cell])
              << "size " << size << " seed " << seed << " goal " << k << " cell " << cell;
      }
      env.write_observations(buf.view());
      const float scale = static_cast<float>(env.grid().rows() + env.grid().cols());
      for (int i = 0; i < c.n_agents; ++i)
        for (int k = 0; k < c.n_goals; ++k) {
          const int d =
              dijkstra_from(rows, env.goal_cells()[k].row,
                            env.goal_cells()[k].col)[env.grid().index(env.agent_cells()[i])];
          ASSERT_GE(d, 0);  // spawned in one component, so always reachable
          ASSERT_EQ(buf.state[i * c.n_goals + k], static_cast<float>(d) / scale);
        }
    }
  }
  EXPECT_EQ(maps, 200);
}

}  // namespace
}  // namespace areq
