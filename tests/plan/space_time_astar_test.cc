// Reservation table and space-time A* (plan/space_time_astar.h): each collision rule of
// the environment as a reservation rule, on hand-built maps.
#include "plan/space_time_astar.h"

#include <gtest/gtest.h>

#include <vector>

#include "env/distance_field.h"
#include "env/grid.h"

namespace areq {
namespace {

struct Fixture {
  explicit Fixture(const std::vector<std::string>& rows, int horizon = 30)
      : grid(grid_from_strings(rows, "test")),
        table(grid.num_cells(), horizon),
        search(grid, horizon) {}
  int at(int r, int c) const { return grid.index(r, c); }
  // The path to `goal` from (start, t0), as grid indices.
  std::vector<int> to(Cell start, Cell goal, int t0 = 0) {
    bfs_distance_field(grid, goal, field, queue);
    std::vector<int> path;
    search.to_goal(table, grid.index(start), t0, grid.index(goal), field.data(), path);
    return path;
  }
  std::vector<int> cells(const std::vector<Cell>& cs) const {
    std::vector<int> out;
    for (const Cell& c : cs) out.push_back(grid.index(c));
    return out;
  }
  Grid grid;
  ReservationTable table;
  SpaceTimeAStar search;
  std::vector<int32_t> field, queue;
};

TEST(SpaceTimeAStar, FreeMapGivesAShortestPath) {
  Fixture f({".....", ".###.", "....."});
  const std::vector<int> path = f.to({0, 0}, {2, 4});
  ASSERT_EQ(path.size(), 7u);  // 6 moves around the wall block
  EXPECT_EQ(path.front(), f.at(0, 0));
  EXPECT_EQ(path.back(), f.at(2, 4));
  for (size_t t = 1; t < path.size(); ++t) {
    const Cell a = f.grid.cell(path[t - 1]), b = f.grid.cell(path[t]);
    EXPECT_EQ(std::abs(a.row - b.row) + std::abs(a.col - b.col), 1) << t;
    EXPECT_FALSE(f.grid.blocked(b));
  }
}

// Vertex rule: another agent stands on (0,2) at t = 2 (it passes by, then leaves down a side
// branch); on the corridor the planned agent must wait one step: arrival at t = 5, not 4.
TEST(SpaceTimeAStar, WaitsForAnOccupiedCell) {
  Fixture f({".....", "##.##", "##.##"});
  // The other agent: (2,2) t0, (1,2) t1, (0,2) t2, (1,2) t3, (2,2) t4 and stays.
  f.table.reserve(0, f.cells({{2, 2}, {1, 2}, {0, 2}, {1, 2}, {2, 2}}));
  const std::vector<int> path = f.to({0, 0}, {0, 4});
  ASSERT_EQ(path.size(), 6u);
  EXPECT_NE(path[2], f.at(0, 2));
  EXPECT_EQ(path[3], f.at(0, 2));  // following the other agent down into the branch is allowed
  EXPECT_EQ(path.back(), f.at(0, 4));
}

// Swap rule: the other agent moves (0,1) -> (0,0) and parks there. Our agent on (0,0) must leave
// during step 0 (its cell is taken at t = 1), and its only exit is (0,1): a swap, which the env
// blocks. So there is no path.
TEST(SpaceTimeAStar, NeverSwapsCells) {
  Fixture f({"....", "#.##"});
  f.table.reserve(0, f.cells({{0, 1}, {0, 0}}));
  EXPECT_TRUE(f.to({0, 0}, {0, 3}).empty());
  // Without the swap (the other agent moves away down the pocket), the path exists.
  Fixture g({"....", "#.##"});
  g.table.reserve(0, g.cells({{0, 1}, {1, 1}}));
  EXPECT_EQ(g.to({0, 0}, {0, 3}).size(), 4u);
}

// Following rule: an agent may enter the cell another one leaves in the same step, so a queue
// moves as one: the follower reaches its goal in BFS time.
TEST(SpaceTimeAStar, FollowsAnAgentThatMovesAway) {
  Fixture f({"......"});
  f.table.reserve(0, f.cells({{0, 1}, {0, 2}, {0, 3}, {0, 4}, {0, 5}}));
  const std::vector<int> path = f.to({0, 0}, {0, 4});
  EXPECT_EQ(path, f.cells({{0, 0}, {0, 1}, {0, 2}, {0, 3}, {0, 4}}));
}

// An agent that has finished stays for ever: its cell is blocked at every later time.
TEST(SpaceTimeAStar, ParkedAgentsBlockForEver) {
  Fixture f({".....", ".###.", "....."});
  f.table.reserve(0, f.cells({{0, 2}}));  // parked on (0,2) from t = 0
  const std::vector<int> path = f.to({0, 0}, {0, 4});
  EXPECT_EQ(path.size(), 9u);  // around the block: 8 moves
  for (int cell : path) EXPECT_NE(cell, f.at(0, 2));
}

// Parking: the goal cell (0,2) is on another agent's later path, so after reaching it the agent
// must move to a cell nobody visits afterwards; the earliest such state is chosen.
TEST(SpaceTimeAStar, ParkingAvoidsCellsUsedLater) {
  Fixture f({".....", "##.##"});
  // The other agent walks the row from (0,4) to (0,0) during t = 0..4 and parks there.
  f.table.reserve(0, f.cells({{0, 4}, {0, 3}, {0, 2}, {0, 1}, {0, 0}}));
  EXPECT_FALSE(f.table.can_park(f.at(0, 2), 1));  // used at t = 2
  EXPECT_TRUE(f.table.can_park(f.at(0, 2), 3));
  EXPECT_FALSE(f.table.can_park(f.at(0, 0), 9));  // parked on
  std::vector<int> path;
  // From the pocket (1,2) at t = 0: staying there is fine at once.
  ASSERT_TRUE(f.search.to_parking(f.table, f.at(1, 2), 0, path));
  EXPECT_EQ(path, f.cells({{1, 2}}));
  // From (0,2) at t = 0 (the other agent comes through at t = 2): step into the pocket. The row
  // cells (0,1) and (0,3) are no good, the other agent uses them later.
  ASSERT_TRUE(f.search.to_parking(f.table, f.at(0, 2), 0, path));
  EXPECT_EQ(path, f.cells({{0, 2}, {1, 2}}));
}

TEST(ReservationTable, RejectsPathsBeyondTheHorizon) {
  ReservationTable table(4, 2);
  EXPECT_THROW(table.reserve(0, {0, 1, 2, 3}), std::logic_error);
  EXPECT_THROW(table.reserve(0, {}), std::logic_error);
}

}  // namespace
}  // namespace areq
