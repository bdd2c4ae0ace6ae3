// Loading and expanding episode records for replays (viz/replay_episodes.h):
// frames of a hand-built record, and errors that name the file, the line and the bad value.
#include "viz/replay_episodes.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "test_util.h"

namespace areq {
namespace {

using viz_test::contains;

std::string error_of(const EpisodeRecord& r) {
  try {
    validate_episode(r, "x.jsonl:7");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ReplayEpisodes, FramesFollowTheSteps) {
  const EpisodeRecord r = viz_test::hand_record();
  validate_episode(r, "hand");
  const std::vector<Frame> f = episode_frames(r);
  ASSERT_EQ(f.size(), 5u);
  EXPECT_EQ(f[0].t, 0);
  EXPECT_EQ(f[0].agents, r.agents);
  EXPECT_EQ(f[0].goal_alive, (std::vector<bool>{true, true, true}));
  EXPECT_EQ(f[0].reward, 0.0);
  EXPECT_EQ(f[2].agents, (std::vector<Cell>{{1, 3}, {3, 4}}));
  EXPECT_EQ(f[2].goal_alive, (std::vector<bool>{false, true, true}));
  EXPECT_EQ(f[2].goals_found, 1);
  EXPECT_EQ(f[3].collisions, std::vector<int>{0});
  EXPECT_EQ(f[3].reward, -2.0);
  EXPECT_EQ(f[4].goal_alive, (std::vector<bool>{false, true, false}));
  EXPECT_EQ(f[4].goals_found, 2);
  EXPECT_EQ(f[4].episode_return, -1.0 + 4.0 - 2.0 + 4.0);
  EXPECT_EQ(f[4].actions, (std::vector<int32_t>{3, 1}));
}

TEST(ReplayEpisodes, InconsistentRecordsAreRejectedWithTheReason) {
  EpisodeRecord r = viz_test::hand_record();
  r.steps[1].agents[1] = Cell{2, 5};  // (4,4) -> (2,5) is not one move
  std::string msg = error_of(r);
  EXPECT_TRUE(contains(msg, "x.jsonl:7: not a playable episode"));
  EXPECT_TRUE(contains(msg, "steps[1] (t=2): agent 1 jumps from [4, 4] to [2, 5]"));

  r = viz_test::hand_record();
  r.steps[3].collected = {5};
  EXPECT_TRUE(contains(error_of(r), "collected goal 5, expected a goal id in 0..2"));

  r = viz_test::hand_record();
  r.steps[3].collected = {0};  // already collected at t=2
  EXPECT_TRUE(contains(error_of(r), "steps[3] (t=4): goal 0 is collected a second time"));

  r = viz_test::hand_record();
  r.steps[0].collisions = {2};
  EXPECT_TRUE(contains(error_of(r), "collision of agent 2, expected an agent id in 0..1"));

  r = viz_test::hand_record();
  r.goals[1] = Cell{2, 3};
  EXPECT_TRUE(contains(error_of(r), "goal 1 is at [2, 3], a wall"));

  r = viz_test::hand_record();
  r.agents[0] = Cell{9, 1};
  EXPECT_TRUE(contains(error_of(r), "agent 0 is at [9, 1], outside the 6x7 grid"));

  r = viz_test::hand_record();
  r.steps[2].actions[1] = 7;
  EXPECT_TRUE(contains(error_of(r), "agent 1 has action 7, expected 0..4"));
}

TEST(ReplayEpisodes, LoadsEveryEpisodeWithItsLine) {
  const auto dir = viz_test::temp_dir();
  const std::string line = to_json_line(viz_test::hand_record());
  viz_test::write_text(dir / "ok.jsonl", line + "\n\n" + line + "\n");
  const std::vector<LoadedEpisode> eps = load_replay_episodes((dir / "ok.jsonl").string());
  ASSERT_EQ(eps.size(), 2u);
  EXPECT_EQ(eps[0].line, 1);
  EXPECT_EQ(eps[1].line, 3);  // the blank line 2 is skipped
  EXPECT_EQ(eps[1].record.steps.size(), 4u);
}

std::string load_error(const std::string& path) {
  try {
    load_replay_episodes(path);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ReplayEpisodes, TruncatedAndBadFilesNameTheLine) {
  const std::string truncated = std::string(AREQ_TEST_DATA_DIR) + "/replay_truncated.jsonl";
  EXPECT_TRUE(contains(load_error(truncated), "replay_truncated.jsonl:3: not a valid episode"));

  const auto dir = viz_test::temp_dir();
  EpisodeRecord bad = viz_test::hand_record();
  bad.steps[2].agents[0] = Cell{2, 3};  // into the wall
  viz_test::write_text(dir / "bad.jsonl",
                       to_json_line(viz_test::hand_record()) + "\n" + to_json_line(bad) + "\n");
  const std::string msg = load_error((dir / "bad.jsonl").string());
  EXPECT_TRUE(contains(msg, "bad.jsonl:2: not a playable episode"));
  EXPECT_TRUE(contains(msg, "steps[2] (t=3): agent 0 is at [2, 3], a wall"));

  viz_test::write_text(dir / "empty.jsonl", "\n \n");
  EXPECT_TRUE(contains(load_error((dir / "empty.jsonl").string()), "holds no episode"));
  EXPECT_TRUE(contains(load_error((dir / "missing.jsonl").string()), "cannot open"));
}

}  // namespace
}  // namespace areq
