// Collision rules of GapEnv::step (DESIGN §2, gap_env.h), one test per rule on hand-built maps,
// plus a brute-force comparison with an independent resolver written below.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "env/gap_env.h"
#include "env/grid.h"
#include "env/rng.h"

namespace areq {
namespace {

ScenarioConfig hand_config(int n_agents, int n_goals) {
  ScenarioConfig c;
  c.name = "collision_test";
  c.n_agents = n_agents;
  c.n_goals = n_goals;
  return c;
}

std::string cells_str(const std::vector<Cell>& cells) {
  std::ostringstream out;
  for (size_t i = 0; i < cells.size(); ++i)
    out << (i ? " " : "") << "(" << cells[i].row << "," << cells[i].col << ")";
  return out.str();
}

std::string ids_str(const std::vector<int>& ids) {
  std::ostringstream out;
  for (size_t i = 0; i < ids.size(); ++i) out << (i ? " " : "") << ids[i];
  return out.str();
}

// One step on a hand-built map; the goals are placed out of the way.
struct Outcome {
  StepResult result;
  std::string cells;       // positions after the step
  std::string collisions;  // last_collisions()
};

Outcome step_once(const std::vector<std::string>& map, const std::vector<Cell>& agents,
                  const std::vector<Cell>& goals, const std::vector<int32_t>& actions) {
  GapEnv env(hand_config(static_cast<int>(agents.size()), static_cast<int>(goals.size())));
  env.reset_to(grid_from_strings(map, "collision_test"), agents, goals);
  Outcome o;
  o.result = env.step(actions.data());
  o.cells = cells_str(env.agent_cells());
  o.collisions = ids_str(env.last_collisions());
  // Every test also checks the count in StepResult against the list.
  EXPECT_EQ(o.result.collisions, static_cast<int>(env.last_collisions().size()));
  return o;
}

// Rule 1: obstacle. Agent 0 at (1,2) moves down into the wall at (2,2): blocked. Agent 1 at (3,1)
// moves right into the free (3,2) and is not affected.
TEST(Collision, MoveIntoObstacleIsBlocked) {
  const std::vector<std::string> map = {"#####",  //
                                        "#...#",  //
                                        "#.#.#",  //
                                        "#...#",  //
                                        "#####"};
  const Outcome o = step_once(map, {{1, 2}, {3, 1}}, {{1, 3}}, {kDown, kRight});
  EXPECT_EQ(o.cells, "(1,2) (3,2)");
  EXPECT_EQ(o.collisions, "0");
  EXPECT_EQ(o.result.collisions, 1);
  EXPECT_DOUBLE_EQ(o.result.reward, -1.0 - 1.0);  // step + one collision
}

// Rule 1: the grid's edge on a map without a wall ring. Four agents in the corners of an open
// 3x3 map each move off the grid (up, right, left, down): all four blocked.
TEST(Collision, MoveOffGridIsBlocked) {
  const std::vector<std::string> map = {"...", "...", "..."};
  const Outcome o =
      step_once(map, {{0, 0}, {0, 2}, {2, 0}, {2, 2}}, {{1, 1}}, {kUp, kRight, kLeft, kDown});
  EXPECT_EQ(o.cells, "(0,0) (0,2) (2,0) (2,2)");
  EXPECT_EQ(o.collisions, "0 1 2 3");
  EXPECT_EQ(o.result.collisions, 4);
  // The other two edge directions of the same corners move into the map.
  const Outcome in =
      step_once(map, {{0, 0}, {0, 2}, {2, 0}, {2, 2}}, {{1, 1}}, {kLeft, kUp, kDown, kRight});
  EXPECT_EQ(in.cells, "(0,0) (0,2) (2,0) (2,2)");
  EXPECT_EQ(in.collisions, "0 1 2 3");
}

// Rule 2: agents 0 (1,0) right and 1 (1,2) left both target (1,1): both blocked, one collision
// each. The goal on (1,1) stays uncollected.
TEST(Collision, TwoAgentsIntoSameCellAreBothBlocked) {
  GapEnv env(hand_config(2, 2));
  env.reset_to(grid_from_strings({"...", "...", "..."}, "t"), {{1, 0}, {1, 2}}, {{1, 1}, {0, 0}});
  const int32_t actions[] = {kRight, kLeft};
  const StepResult r = env.step(actions);
  EXPECT_EQ(cells_str(env.agent_cells()), "(1,0) (1,2)");
  EXPECT_EQ(ids_str(env.last_collisions()), "0 1");
  EXPECT_EQ(r.collisions, 2);
  EXPECT_EQ(r.goals_collected, 0);
  EXPECT_EQ(env.goals_remaining(), 2);
  EXPECT_DOUBLE_EQ(r.reward, -1.0 - 2.0);
}

// Rule 2 with three claimants of (1,1) from the left, right and top: all three blocked.
TEST(Collision, ThreeAgentsIntoSameCellAreAllBlocked) {
  const Outcome o =
      step_once({"...", "...", "..."}, {{1, 0}, {1, 2}, {0, 1}}, {{2, 2}}, {kRight, kLeft, kDown});
  EXPECT_EQ(o.cells, "(1,0) (1,2) (0,1)");
  EXPECT_EQ(o.collisions, "0 1 2");
  EXPECT_EQ(o.result.collisions, 3);
}

// Rule 3: agents 0 (0,1) right and 1 (0,2) left swap cells: both blocked.
TEST(Collision, SwapIsBlocked) {
  const Outcome o = step_once({"....."}, {{0, 1}, {0, 2}}, {{0, 4}}, {kRight, kLeft});
  EXPECT_EQ(o.cells, "(0,1) (0,2)");
  EXPECT_EQ(o.collisions, "0 1");
  EXPECT_EQ(o.result.collisions, 2);
}

// Rule 3 vertically, with the higher id on top.
TEST(Collision, VerticalSwapIsBlocked) {
  const Outcome o = step_once({"..", "..", ".."}, {{2, 0}, {1, 0}}, {{0, 1}}, {kUp, kDown});
  EXPECT_EQ(o.cells, "(2,0) (1,0)");
  EXPECT_EQ(o.collisions, "0 1");
}

// Rule 4: agent 0 (0,0) moves right into (0,1) where agent 1 stays: 0 blocked, 1 not colliding.
TEST(Collision, MoveIntoStayingOccupantIsBlocked) {
  const Outcome o = step_once({"...."}, {{0, 0}, {0, 1}}, {{0, 3}}, {kRight, kStay});
  EXPECT_EQ(o.cells, "(0,0) (0,1)");
  EXPECT_EQ(o.collisions, "0");
  EXPECT_EQ(o.result.collisions, 1);
}

// Rule 4 to a fixpoint: head at (0,1) moves left into the wall; three followers at (0,2), (0,3),
// (0,4) move left behind it. The ids run from the tail (0) to the head (3), so one pass in id
// order would let the tail through; the fixpoint blocks all four.
TEST(Collision, CascadeBehindBlockedHeadBlocksWholeQueue) {
  const Outcome o = step_once({"#......"}, {{0, 4}, {0, 3}, {0, 2}, {0, 1}}, {{0, 6}},
                              {kLeft, kLeft, kLeft, kLeft});
  EXPECT_EQ(o.cells, "(0,4) (0,3) (0,2) (0,1)");
  EXPECT_EQ(o.collisions, "0 1 2 3");
  EXPECT_EQ(o.result.collisions, 4);
  EXPECT_DOUBLE_EQ(o.result.reward, -1.0 - 4.0);
  // Same queue with the ids from head (0) to tail (3).
  const Outcome o2 = step_once({"#......"}, {{0, 1}, {0, 2}, {0, 3}, {0, 4}}, {{0, 6}},
                               {kLeft, kLeft, kLeft, kLeft});
  EXPECT_EQ(o2.cells, "(0,1) (0,2) (0,3) (0,4)");
  EXPECT_EQ(o2.collisions, "0 1 2 3");
}

// A queue blocked by a head that stays: the stayer does not collide, the 3 followers do.
TEST(Collision, CascadeBehindStayingHead) {
  const Outcome o = step_once({"......"}, {{0, 4}, {0, 3}, {0, 2}, {0, 1}}, {{0, 5}},
                              {kLeft, kLeft, kLeft, kStay});
  EXPECT_EQ(o.cells, "(0,4) (0,3) (0,2) (0,1)");
  EXPECT_EQ(o.collisions, "0 1 2");
  EXPECT_EQ(o.result.collisions, 3);
}

// Following an agent that moves away is allowed: a train of 3 at (0,1), (0,2), (0,3) moves right
// as a whole into (0,2), (0,3), (0,4). Tail id 0 so the tail is resolved before its leader.
TEST(Collision, TrainOfThreeFollowingMovesTogether) {
  const Outcome o =
      step_once({"......"}, {{0, 1}, {0, 2}, {0, 3}}, {{0, 5}}, {kRight, kRight, kRight});
  EXPECT_EQ(o.cells, "(0,2) (0,3) (0,4)");
  EXPECT_EQ(o.collisions, "");
  EXPECT_EQ(o.result.collisions, 0);
  EXPECT_DOUBLE_EQ(o.result.reward, -1.0);
  // An L-shaped train: 0 (1,0) up to (0,0), 1 (0,0) right to (0,1), 2 (0,1) right to (0,2).
  const Outcome l =
      step_once({"...", "...", "..."}, {{1, 0}, {0, 0}, {0, 1}}, {{2, 2}}, {kUp, kRight, kRight});
  EXPECT_EQ(l.cells, "(0,0) (0,1) (0,2)");
  EXPECT_EQ(l.collisions, "");
}

// A closed rotation of 4 agents filling a 2x2 block, clockwise: (0,0) right, (0,1) down,
// (1,1) left, (1,0) up. Every target's occupant moves away and no two targets coincide, so all
// four move: positions become (0,1) (1,1) (1,0) (0,0).
TEST(Collision, FourAgentRotationAround2x2BlockMoves) {
  const Outcome o = step_once({"...", "...", "..."}, {{0, 0}, {0, 1}, {1, 1}, {1, 0}}, {{2, 2}},
                              {kRight, kDown, kLeft, kUp});
  EXPECT_EQ(o.cells, "(0,1) (1,1) (1,0) (0,0)");
  EXPECT_EQ(o.collisions, "");
  EXPECT_EQ(o.result.collisions, 0);
  // Counter-clockwise too.
  const Outcome ccw = step_once({"...", "...", "..."}, {{0, 0}, {1, 0}, {1, 1}, {0, 1}}, {{2, 2}},
                                {kDown, kRight, kUp, kLeft});
  EXPECT_EQ(ccw.cells, "(1,0) (1,1) (0,1) (0,0)");
  EXPECT_EQ(ccw.collisions, "");
}

// Eight agents on the ring around a pillar at (1,1) rotate clockwise as a whole; agent k moves
// to ring cell k+1 (the goal sits on an extra bottom row).
TEST(Collision, EightAgentRingAroundPillarMoves) {
  const std::vector<Cell> ring = {{0, 0}, {0, 1}, {0, 2}, {1, 2}, {2, 2}, {2, 1}, {2, 0}, {1, 0}};
  const Outcome o = step_once({"...", ".#.", "...", "..."}, ring, {{3, 0}},
                              {kRight, kRight, kDown, kDown, kLeft, kLeft, kUp, kUp});
  EXPECT_EQ(o.cells, "(0,1) (0,2) (1,2) (2,2) (2,1) (2,0) (1,0) (0,0)");
  EXPECT_EQ(o.collisions, "");
}

// No 3-agent rotation exists: the 4-connected grid is bipartite (colour (row + col) % 2), so a
// closed walk of adjacent cells has even length and 3 agents cannot cycle through 3 cells.
// The nearest attempt on an L of cells: A (0,0) -> B's cell (0,1), B (0,1) -> C's cell (1,1),
// and C (1,1) cannot reach A's cell, which is diagonal to it. What C can do instead:
//  - up into (0,1): A and C claim the same cell (both blocked), then B's target (1,1) holds
//    the blocked C (B blocked): all three collide;
//  - stay: B moves into a stayer (blocked), then A moves into the blocked B (blocked);
//  - left into (1,0), beside A's cell: a train of three, not a rotation (A's cell is left empty).
TEST(Collision, ThreeAgentRotationAttemptEndsInConflict) {
  const std::vector<std::string> map = {"...", "...", "..."};
  const std::vector<Cell> l = {{0, 0}, {0, 1}, {1, 1}};
  const Outcome up = step_once(map, l, {{2, 2}}, {kRight, kDown, kUp});
  EXPECT_EQ(up.cells, "(0,0) (0,1) (1,1)");
  EXPECT_EQ(up.collisions, "0 1 2");
  const Outcome stay = step_once(map, l, {{2, 2}}, {kRight, kDown, kStay});
  EXPECT_EQ(stay.cells, "(0,0) (0,1) (1,1)");
  EXPECT_EQ(stay.collisions, "0 1");
  const Outcome left = step_once(map, l, {{2, 2}}, {kRight, kDown, kLeft});
  EXPECT_EQ(left.cells, "(0,1) (1,1) (1,0)");
  EXPECT_EQ(left.collisions, "");
}

// Brute force over every placement of 3 agents on an open 3x3 map and all 125 joint actions:
// no outcome is a 3-cycle (every agent moved, onto the start cells of the others), and no two
// agents ever share a cell.
TEST(Collision, NoThreeCycleInAnyOutcome) {
  const std::vector<std::string> map = {"...", "...", "..."};
  const Grid grid = grid_from_strings(map, "t");
  GapEnv env(hand_config(3, 1));
  int outcomes = 0, all_moved_permutations = 0;
  for (int a = 0; a < 9; ++a)
    for (int b = 0; b < 9; ++b)
      for (int c = 0; c < 9; ++c) {
        if (a == b || b == c || a == c) continue;
        int goal = 0;
        while (goal == a || goal == b || goal == c) ++goal;
        const std::vector<Cell> start = {grid.cell(a), grid.cell(b), grid.cell(c)};
        for (int act = 0; act < 125; ++act) {
          const int32_t actions[3] = {act % 5, (act / 5) % 5, act / 25};
          env.reset_to(grid, start, {grid.cell(goal)});
          env.step(actions);
          const auto& end = env.agent_cells();
          ++outcomes;
          ASSERT_NE(end[0], end[1]);
          ASSERT_NE(end[1], end[2]);
          ASSERT_NE(end[0], end[2]);
          bool all_moved = true, permutation = true;
          for (int i = 0; i < 3; ++i) {
            all_moved = all_moved && end[i] != start[i];
            permutation =
                permutation && std::find(start.begin(), start.end(), end[i]) != start.end();
          }
          if (all_moved && permutation) ++all_moved_permutations;
        }
      }
  EXPECT_EQ(outcomes, 9 * 8 * 7 * 125);
  EXPECT_EQ(all_moved_permutations, 0);
}

// An agent that chooses `stay` never collides, even when others bump into it and it stands
// next to a wall.
TEST(Collision, StayingAgentNeverCollides) {
  // 0 stays at (0,1) beside the wall; 1 (0,2) moves left into it: only 1 collides.
  const Outcome o = step_once({"#...."}, {{0, 1}, {0, 2}}, {{0, 4}}, {kStay, kLeft});
  EXPECT_EQ(o.cells, "(0,1) (0,2)");
  EXPECT_EQ(o.collisions, "1");
  // 0 and 2 both move into the staying 1 at (0,2), from both sides: 0 and 2 collide.
  const Outcome o2 =
      step_once({"....."}, {{0, 1}, {0, 2}, {0, 3}}, {{0, 4}}, {kRight, kStay, kLeft});
  EXPECT_EQ(o2.cells, "(0,1) (0,2) (0,3)");
  EXPECT_EQ(o2.collisions, "0 2");
  EXPECT_EQ(o2.result.collisions, 2);
  // All stay: nothing happens, the reward is the step cost only.
  const Outcome o3 = step_once({"....."}, {{0, 1}, {0, 2}}, {{0, 4}}, {kStay, kStay});
  EXPECT_EQ(o3.collisions, "");
  EXPECT_EQ(o3.result.collisions, 0);
  EXPECT_DOUBLE_EQ(o3.result.reward, -1.0);
}

// A mover blocked by a same-target conflict blocks its follower: 1 (1,1) right and 2 (0,2) down
// both claim (1,2) (both blocked); 0 (1,0) follows 1 to the right into (1,1), which 1 keeps, so
// 0 is blocked too (rule 4 after rule 2).
TEST(Collision, SameTargetConflictBlocksFollower) {
  const Outcome o = step_once({"....", "....", "...."}, {{1, 0}, {1, 1}, {0, 2}}, {{2, 3}},
                              {kRight, kRight, kDown});
  EXPECT_EQ(o.cells, "(1,0) (1,1) (0,2)");
  EXPECT_EQ(o.collisions, "0 1 2");
  EXPECT_EQ(o.result.collisions, 3);
}

// A swap blocks the queue behind it: 1 (0,2) and 2 (0,3) swap (blocked), 0 (0,1) follows 1.
TEST(Collision, SwapBlocksFollower) {
  const Outcome o =
      step_once({"......"}, {{0, 1}, {0, 2}, {0, 3}}, {{0, 5}}, {kRight, kRight, kLeft});
  EXPECT_EQ(o.cells, "(0,1) (0,2) (0,3)");
  EXPECT_EQ(o.collisions, "0 1 2");
}

// An independent resolver for the rules of DESIGN §2, written as "block until nothing changes"
// over all rules at once (the env applies them in stages).
std::vector<Cell> reference_resolve(const Grid& grid, const std::vector<Cell>& start,
                                    const std::vector<int32_t>& actions,
                                    std::vector<int>& blocked) {
  static const int dr[5] = {0, -1, 1, 0, 0}, dc[5] = {0, 0, 0, -1, 1};
  const size_t n = start.size();
  std::vector<Cell> target(n);
  std::vector<bool> moving(n), attempted(n);
  for (size_t i = 0; i < n; ++i) {
    target[i] = {start[i].row + dr[actions[i]], start[i].col + dc[actions[i]]};
    attempted[i] = actions[i] != kStay;
    moving[i] = attempted[i] && !grid.blocked(target[i]);
  }
  // Same target among all agents whose target is a free cell (rule 2 looks at attempts).
  std::vector<bool> contested(n, false);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j)
      if (i != j && moving[i] && moving[j] && target[i] == target[j]) contested[i] = true;
  for (size_t i = 0; i < n; ++i)
    if (contested[i]) moving[i] = false;
  for (bool changed = true; changed;) {
    changed = false;
    for (size_t i = 0; i < n; ++i) {
      if (!moving[i]) continue;
      for (size_t j = 0; j < n; ++j) {
        if (j == i || start[j] != target[i]) continue;
        const bool swap = moving[j] && target[j] == start[i];
        if (!moving[j] || swap) {
          moving[i] = false;
          if (swap) moving[j] = false;
          changed = true;
        }
      }
    }
  }
  std::vector<Cell> end(n);
  blocked.clear();
  for (size_t i = 0; i < n; ++i) {
    end[i] = moving[i] ? target[i] : start[i];
    if (attempted[i] && !moving[i]) blocked.push_back(static_cast<int>(i));
  }
  return end;
}

// Crowded random steps (6 agents on a 4x4 map without a wall ring, with two pillars): the env
// agrees with the reference resolver on positions, collisions and the reward every step.
TEST(Collision, MatchesReferenceResolverOnCrowdedRandomSteps) {
  const Grid grid = grid_from_strings({"....", ".#..", "...#", "...."}, "t");
  const int n = 6;
  GapEnv env(hand_config(n, 1));
  Rng rng(12345);
  std::vector<int> free_cells;
  for (int c = 0; c < grid.num_cells(); ++c)
    if (!grid.blocked(grid.cell(c))) free_cells.push_back(c);
  int total_blocked = 0, total_moved = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<int> cells = free_cells;
    for (int i = 0; i <= n; ++i)
      std::swap(cells[i], cells[i + rng.below(cells.size() - static_cast<size_t>(i))]);
    std::vector<Cell> start;
    for (int i = 0; i < n; ++i) start.push_back(grid.cell(cells[i]));
    std::vector<int32_t> actions(n);
    for (auto& a : actions) a = static_cast<int32_t>(rng.below(5));
    env.reset_to(grid, start, {grid.cell(cells[n])});
    const StepResult r = env.step(actions.data());
    std::vector<int> blocked;
    const std::vector<Cell> expected = reference_resolve(grid, start, actions, blocked);
    ASSERT_EQ(cells_str(env.agent_cells()), cells_str(expected)) << "trial " << trial;
    ASSERT_EQ(ids_str(env.last_collisions()), ids_str(blocked)) << "trial " << trial;
    ASSERT_EQ(r.collisions, static_cast<int>(blocked.size()));
    const double goal =
        std::find(expected.begin(), expected.end(), grid.cell(cells[n])) != expected.end() ? 5.0
                                                                                           : 0.0;
    ASSERT_DOUBLE_EQ(r.reward, -1.0 + goal - static_cast<double>(blocked.size()));
    total_blocked += static_cast<int>(blocked.size());
    for (int i = 0; i < n; ++i) total_moved += expected[i] != start[i];
  }
  // The sample exercises both outcomes plenty.
  EXPECT_GT(total_blocked, 3000);
  EXPECT_GT(total_moved, 3000);
}

}  // namespace
}  // namespace areq
