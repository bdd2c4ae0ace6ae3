// Helpers shared by the viz tests (tests/viz/): message matching, per-test temp paths, a
// hand-built episode record.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "common/files.h"
#include "env/episode_record.h"

namespace areq::viz_test {

inline ::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

// A fresh, empty folder in the test temp dir unique to the running test.
inline std::filesystem::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) /
      (std::string("areq_viz_") + info->test_suite_name() + "_" + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

using test::read_text;
using test::write_text;

// A 6x7 room (walls on the border and at (2,3)), two agents, three goals, four steps:
//   t=1: agent 0 right (1,1)->(1,2); agent 1 left (4,5)->(4,4).         reward -1
//   t=2: agent 0 right -> (1,3), collects goal 0; agent 1 up -> (3,4).   reward +4
//   t=3: agent 0 down into the wall at (2,3): blocked, a collision;
//        agent 1 stays.                                                  reward -2
//   t=4: agent 0 left -> (1,2); agent 1 up -> (2,4), collects goal 2.    reward +4
// Goal 1 at (4,1) is never collected.
inline EpisodeRecord hand_record() {
  EpisodeRecord r;
  r.seed = 42;
  r.grid = {"#######", "#.....#", "#..#..#", "#.....#", "#.....#", "#######"};
  r.agents = {Cell{1, 1}, Cell{4, 5}};
  r.goals = {Cell{1, 3}, Cell{4, 1}, Cell{2, 4}};
  auto step = [](std::vector<int32_t> a, std::vector<Cell> pos, std::vector<int> got,
                 std::vector<int> coll, double reward) {
    StepRecord s;
    s.actions = std::move(a);
    s.agents = std::move(pos);
    s.collected = std::move(got);
    s.collisions = std::move(coll);
    s.reward = reward;
    return s;
  };
  r.steps = {step({4, 3}, {{1, 2}, {4, 4}}, {}, {}, -1), step({4, 1}, {{1, 3}, {3, 4}}, {0}, {}, 4),
             step({2, 0}, {{1, 3}, {3, 4}}, {}, {0}, -2),
             step({3, 1}, {{1, 2}, {2, 4}}, {2}, {}, 4)};
  r.terminated = false;
  return r;
}

}  // namespace areq::viz_test
