// Fixed maps (parse_map, load_map_file, grid_from_strings in env/grid.h): the MovingAI and plain
// text formats, errors that name the line (before any memory is spent on the grid), and
// scenarios with a map_file.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "env/gap_env.h"
#include "env/grid.h"

namespace areq {
namespace {

const std::string kData = AREQ_TEST_DATA_DIR;

// The message of the std::invalid_argument that `f` throws ("" and a failure when none).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "no std::invalid_argument thrown";
  return "";
}

::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

// tests/data/good.map:
//   @@@@@@
//   @.GS.@      G and S are free
//   @.TOW@      T, O and W are blocked
//   @@@@@@
TEST(MapFile, MovingAiFileParses) {
  const Grid g = load_map_file(kData + "/good.map");
  ASSERT_EQ(g.rows(), 4);
  ASSERT_EQ(g.cols(), 6);
  EXPECT_TRUE(g.blocked(0, 0));
  EXPECT_FALSE(g.blocked(1, 1));
  EXPECT_FALSE(g.blocked(1, 2));  // G
  EXPECT_FALSE(g.blocked(1, 3));  // S
  EXPECT_TRUE(g.blocked(2, 2));   // T
  EXPECT_TRUE(g.blocked(2, 3));   // O
  EXPECT_TRUE(g.blocked(2, 4));   // W
  EXPECT_FALSE(g.blocked(2, 1));
  EXPECT_EQ(g.count_blocked(), 24 - 5);  // free: (1,1) (1,2) (1,3) (1,4) (2,1)
  EXPECT_EQ(g.to_strings(), (std::vector<std::string>{"######", "#....#", "#.####", "######"}));
}

// tests/data/pocket.txt (plain text, '@' and 'T' blocked too):
//   #########
//   #.....#.#
//   #.###.#.#
//   #...@.T.#
//   #########
TEST(MapFile, PlainTextFileParses) {
  const Grid g = load_map_file(kData + "/pocket.txt");
  ASSERT_EQ(g.rows(), 5);
  ASSERT_EQ(g.cols(), 9);
  EXPECT_TRUE(g.blocked(3, 4));   // @
  EXPECT_TRUE(g.blocked(3, 6));   // T
  EXPECT_TRUE(g.blocked(2, 2));   // #
  EXPECT_FALSE(g.blocked(3, 5));  // .
  EXPECT_FALSE(g.blocked(1, 7));
  // 45 cells, 14 free (11 left, 3 in the right pocket).
  EXPECT_EQ(g.count_blocked(), 45 - 14);
  EXPECT_EQ(largest_free_component(g).size(), 11u);
}

TEST(MapFile, CrLfAndTrailingBlankLinesAccepted) {
  const Grid g = parse_map("#..\r\n...\r\n\r\n\n  \n", "crlf");
  ASSERT_EQ(g.rows(), 2);
  ASSERT_EQ(g.cols(), 3);
  EXPECT_TRUE(g.blocked(0, 0));
  EXPECT_FALSE(g.blocked(1, 2));
  const Grid m = parse_map("type octile\r\nheight 1\r\nwidth 2\r\nmap\r\n.@\r\n", "crlf.map");
  EXPECT_EQ(m.to_strings(), (std::vector<std::string>{".#"}));
}

// tests/data/ragged.txt: line 3 has 6 characters where the first row has 7.
TEST(MapFile, RaggedRowNamesLine) {
  const std::string path = kData + "/ragged.txt";
  const std::string msg = error_of([&] { load_map_file(path); });
  EXPECT_TRUE(contains(msg, path + ":3:"));
  EXPECT_TRUE(contains(msg, "row has 6 characters, expected 7"));
  // A row longer than the first is ragged too.
  EXPECT_TRUE(contains(error_of([] { parse_map("...\n...\n....\n", "long"); }),
                       "long:3: row has 4 characters, expected 3"));
}

// tests/data/bad_char.txt: 'x' in line 2, column 4.
TEST(MapFile, BadCharacterNamesLineAndColumn) {
  const std::string path = kData + "/bad_char.txt";
  const std::string msg = error_of([&] { load_map_file(path); });
  EXPECT_TRUE(contains(msg, path + ":2:"));
  EXPECT_TRUE(contains(msg, "unexpected character 'x' in column 4"));
  // MovingAI does not accept '#'.
  const std::string moving_ai =
      error_of([] { parse_map("type octile\nheight 1\nwidth 2\nmap\n.#\n", "m.map"); });
  EXPECT_TRUE(contains(moving_ai, "m.map:5:"));
  EXPECT_TRUE(contains(moving_ai, "'#' in column 2"));
}

// tests/data/bad_header.map: "height abc" on line 2.
TEST(MapFile, BadHeaderNamesLine) {
  const std::string path = kData + "/bad_header.map";
  const std::string msg = error_of([&] { load_map_file(path); });
  EXPECT_TRUE(contains(msg, path + ":2:"));
  EXPECT_TRUE(contains(msg, "height abc"));
  EXPECT_TRUE(contains(error_of([] { parse_map("type x\nheight 2\nwidth 0\nmap\n", "w"); }),
                       "w:3: expected 'width <positive integer>'"));
  EXPECT_TRUE(contains(error_of([] { parse_map("type x\nheight 1\nwidth 1\nmop\n.\n", "k"); }),
                       "k:4: expected 'map', got 'mop'"));
  EXPECT_TRUE(contains(error_of([] { parse_map("type x\nheight 1\n", "short"); }),
                       "MovingAI header incomplete"));
}

// tests/data/missing_rows.map: height 5 but only 3 rows (lines 5-7); row 4 would be line 8.
TEST(MapFile, MissingRowsNamesLine) {
  const std::string path = kData + "/missing_rows.map";
  const std::string msg = error_of([&] { load_map_file(path); });
  EXPECT_TRUE(contains(msg, path + ":8:"));
  EXPECT_TRUE(contains(msg, "expected 5 map rows, the file ends after 3"));
  // One row too many: "extra line" on line 4 + height + 1.
  EXPECT_TRUE(contains(error_of([] { parse_map("type x\nheight 1\nwidth 1\nmap\n.\n.\n", "e"); }),
                       "e:6: extra line"));
}

// The process's peak resident memory in MB (ru_maxrss is in kB on Linux).
double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

// A header that claims far more rows than the file holds is refused before the grid is
// allocated: 20000 x 20000 cells would be 400 MB (the bound is 100000 x 100000: 10 GB).
TEST(MapFile, AHeaderClaimingMoreThanTheFileHoldsCostsNoMemory) {
  const double before = peak_rss_mb();
  const std::string row(20000, '.');
  EXPECT_TRUE(contains(error_of([&] {
                         parse_map("type octile\nheight 20000\nwidth 20000\nmap\n" + row + "\n",
                                   "big");
                       }),
                       "big:6: expected 20000 map rows, the file ends after 1"));
  EXPECT_TRUE(contains(
      error_of([] { parse_map("type octile\nheight 20000\nwidth 20000\nmap\n..\n", "narrow"); }),
      "narrow:5: row has 2 characters, expected 20000"));
  EXPECT_LT(peak_rss_mb() - before, 100.0) << "peak memory grew from " << before << " MB";
}

TEST(MapFile, EmptyAndMissingFiles) {
  EXPECT_TRUE(contains(error_of([] { parse_map("\n\n", "empty"); }), "empty: the map is empty"));
  EXPECT_TRUE(
      contains(error_of([&] { load_map_file(kData + "/no_such.map"); }), "cannot open map file"));
  EXPECT_TRUE(contains(error_of([] { grid_from_strings({"..", "."}, "rows"); }), "rows:2:"));
}

// A scenario with map_file plays on that map: 50 episodes of 2 agents + 3 goals on pocket.txt
// all spawn in the 11-cell left part, never in the 3-cell right pocket (column 7).
TEST(MapFile, ScenarioWithMapFileSpawnsOnThatMap) {
  ScenarioConfig c;
  c.n_agents = 2;
  c.n_goals = 3;
  c.map_file = kData + "/pocket.txt";
  GapEnv env(c);
  const Grid map = load_map_file(c.map_file);
  std::set<int> seen;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    env.reset(seed);
    ASSERT_EQ(env.grid(), map);
    std::vector<Cell> all = env.agent_cells();
    all.insert(all.end(), env.goal_cells().begin(), env.goal_cells().end());
    std::set<int> used;
    for (const Cell& cell : all) {
      ASSERT_FALSE(map.blocked(cell));
      ASSERT_LT(cell.col, 6) << "spawned in the small pocket, seed " << seed;
      ASSERT_TRUE(used.insert(map.index(cell)).second);
      seen.insert(map.index(cell));
    }
  }
  EXPECT_EQ(seen.size(), 11u);  // every cell of the big component gets used over 50 episodes
}

// 12 agents + goals do not fit the 11-cell component: reset fails naming the map.
TEST(MapFile, MapFileWithoutRoomFailsOnReset) {
  ScenarioConfig c;
  c.n_agents = 4;
  c.n_goals = 8;
  c.map_file = kData + "/pocket.txt";
  GapEnv env(c);
  try {
    env.reset(0);
    ADD_FAILURE() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), "holds only 11"));
    EXPECT_TRUE(contains(e.what(), "pocket.txt"));
  }
}

TEST(MapFile, MissingMapFileFailsInConstructor) {
  ScenarioConfig c;
  c.map_file = kData + "/no_such.map";
  EXPECT_TRUE(contains(error_of([&] { GapEnv env(c); }), "cannot open map file"));
}

}  // namespace
}  // namespace areq
