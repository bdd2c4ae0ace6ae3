// Team reward, termination and truncation of GapEnv::step (paper §4.2, DESIGN §2) on
// hand-built episodes, and the errors of step().
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "env/gap_env.h"
#include "env/grid.h"

namespace areq {
namespace {

ScenarioConfig hand_config(int n_agents, int n_goals) {
  ScenarioConfig c;
  c.name = "reward_test";
  c.n_agents = n_agents;
  c.n_goals = n_goals;
  return c;
}

::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

// A corridor with two goals to the right of one agent.
const std::vector<std::string> kCorridor = {"#######",  //
                                            "#.....#",  //
                                            "#######"};

// The episode, by hand: agent at (1,1), goals 0 at (1,2) and 1 at (1,4).
//  t=1 right -> (1,2), collects goal 0:      -1 + 5      = 4
//  t=2 up into the wall, blocked:            -1     - 1  = -2
//  t=3 stay:                                 -1          = -1
//  t=4 right -> (1,3):                       -1          = -1
//  t=5 right -> (1,4), collects goal 1:      -1 + 5      = 4, terminated (all goals)
struct Expected {
  int32_t action;
  Cell cell;
  double reward;
  int goals, collisions;
  bool terminated;
};

void run_corridor(const ScenarioConfig& config, const std::vector<Expected>& steps) {
  GapEnv env(config);
  env.reset_to(grid_from_strings(kCorridor, "corridor"), {{1, 1}}, {{1, 2}, {1, 4}});
  for (size_t t = 0; t < steps.size(); ++t) {
    SCOPED_TRACE("t = " + std::to_string(t + 1));
    ASSERT_FALSE(env.done());
    const StepResult r = env.step(&steps[t].action);
    EXPECT_EQ(env.agent_cells()[0], steps[t].cell);
    EXPECT_DOUBLE_EQ(r.reward, steps[t].reward);
    EXPECT_EQ(r.goals_collected, steps[t].goals);
    EXPECT_EQ(r.collisions, steps[t].collisions);
    EXPECT_EQ(r.terminated, steps[t].terminated);
    EXPECT_FALSE(r.truncated);
    EXPECT_EQ(env.done(), steps[t].terminated);
    EXPECT_EQ(env.t(), static_cast<int>(t + 1));
  }
}

TEST(Reward, PaperWeightsOnHandBuiltEpisode) {
  run_corridor(hand_config(1, 2), {{kRight, {1, 2}, 4.0, 1, 0, false},
                                   {kUp, {1, 2}, -2.0, 0, 1, false},
                                   {kStay, {1, 2}, -1.0, 0, 0, false},
                                   {kRight, {1, 3}, -1.0, 0, 0, false},
                                   {kRight, {1, 4}, 4.0, 1, 0, true}});
}

// The same episode with reward_step -0.5, reward_goal 2, reward_collision -3:
//  goal step -0.5 + 2 = 1.5, collision step -0.5 - 3 = -3.5, plain step -0.5.
TEST(Reward, CustomWeightsFromConfig) {
  ScenarioConfig c = hand_config(1, 2);
  c.reward_step = -0.5;
  c.reward_goal = 2.0;
  c.reward_collision = -3.0;
  run_corridor(c, {{kRight, {1, 2}, 1.5, 1, 0, false},
                   {kUp, {1, 2}, -3.5, 0, 1, false},
                   {kStay, {1, 2}, -0.5, 0, 0, false},
                   {kRight, {1, 3}, -0.5, 0, 0, false},
                   {kRight, {1, 4}, 1.5, 1, 0, true}});
}

// Goals and collisions in one step add up: agents 0 (1,1) and 1 (1,3) step onto goals 0 (1,2)
// and 1 (1,4) while agent 2 (3,1) walks into the wall below: -1 + 2*5 - 1 = 8. Goal 2 remains.
TEST(Reward, SeveralGoalsAndCollisionsInOneStep) {
  const std::vector<std::string> map = {"#######",  //
                                        "#.....#",  //
                                        "#.....#",  //
                                        "#.....#",  //
                                        "#######"};
  GapEnv env(hand_config(3, 3));
  env.reset_to(grid_from_strings(map, "t"), {{1, 1}, {1, 3}, {3, 1}}, {{1, 2}, {1, 4}, {3, 5}});
  const int32_t actions[] = {kRight, kRight, kDown};
  const StepResult r = env.step(actions);
  EXPECT_DOUBLE_EQ(r.reward, 8.0);
  EXPECT_EQ(r.goals_collected, 2);
  EXPECT_EQ(r.collisions, 1);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(env.goals_remaining(), 1);
  EXPECT_EQ(env.last_collected(), (std::vector<int>{0, 1}));
  EXPECT_EQ(env.goal_collected(), (std::vector<uint8_t>{1, 1, 0}));
  // A collected goal does not pay again: agent 0 steps off (1,2) and back on it.
  const int32_t left[] = {kLeft, kStay, kStay};
  const int32_t right[] = {kRight, kStay, kStay};
  EXPECT_DOUBLE_EQ(env.step(left).reward, -1.0);
  const StepResult back = env.step(right);
  EXPECT_DOUBLE_EQ(back.reward, -1.0);
  EXPECT_EQ(back.goals_collected, 0);
  EXPECT_TRUE(env.last_collected().empty());
}

// Truncation: with episode_limit 3 and an agent that only stays, steps 1 and 2 continue and
// step 3 ends the episode as truncated (not terminated).
TEST(Reward, TruncatedExactlyAtEpisodeLimit) {
  ScenarioConfig c = hand_config(1, 2);
  c.episode_limit = 3;
  GapEnv env(c);
  env.reset_to(grid_from_strings(kCorridor, "corridor"), {{1, 1}}, {{1, 2}, {1, 4}});
  const int32_t stay = kStay;
  for (int t = 1; t <= 2; ++t) {
    const StepResult r = env.step(&stay);
    EXPECT_FALSE(r.truncated) << t;
    EXPECT_FALSE(r.terminated) << t;
    EXPECT_FALSE(env.done()) << t;
  }
  const StepResult last = env.step(&stay);
  EXPECT_TRUE(last.truncated);
  EXPECT_FALSE(last.terminated);
  EXPECT_DOUBLE_EQ(last.reward, -1.0);
  EXPECT_TRUE(env.done());
  EXPECT_EQ(env.t(), 3);
  EXPECT_THROW(env.step(&stay), std::logic_error);
}

// Collecting the last goal on the limit's step is termination, not truncation.
TEST(Reward, TerminationOnLastStepIsNotTruncation) {
  ScenarioConfig c = hand_config(1, 1);
  c.episode_limit = 1;
  GapEnv env(c);
  env.reset_to(grid_from_strings(kCorridor, "corridor"), {{1, 1}}, {{1, 2}});
  const int32_t right = kRight;
  const StepResult r = env.step(&right);
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_DOUBLE_EQ(r.reward, 4.0);
  EXPECT_TRUE(env.done());
}

TEST(Reward, StepAfterDoneThrowsLogicError) {
  GapEnv env(hand_config(1, 1));
  const int32_t stay = kStay;
  // Before any reset the env counts as done.
  EXPECT_THROW(env.step(&stay), std::logic_error);
  env.reset_to(grid_from_strings(kCorridor, "corridor"), {{1, 1}}, {{1, 2}});
  const int32_t right = kRight;
  ASSERT_TRUE(env.step(&right).terminated);
  try {
    env.step(&stay);
    ADD_FAILURE() << "step() after termination did not throw";
  } catch (const std::logic_error& e) {
    EXPECT_TRUE(contains(e.what(), "reset"));
  }
  // A new episode accepts steps again.
  env.reset_to(grid_from_strings(kCorridor, "corridor"), {{1, 1}}, {{1, 2}});
  EXPECT_NO_THROW(env.step(&stay));
}

// Out-of-range actions throw std::invalid_argument naming the agent and the value, and leave
// the episode untouched (agent 0's valid move is not applied, t stays 0).
TEST(Reward, OutOfRangeActionThrowsNamingAgentAndValue) {
  GapEnv env(hand_config(2, 1));
  env.reset_to(grid_from_strings(kCorridor, "corridor"), {{1, 1}, {1, 3}}, {{1, 5}});
  for (const int32_t bad : {5, -1, 7, 1000}) {
    const int32_t actions[] = {kRight, bad};
    try {
      env.step(actions);
      ADD_FAILURE() << "action " << bad << " did not throw";
    } catch (const std::invalid_argument& e) {
      EXPECT_TRUE(contains(e.what(), "agent 1"));
      EXPECT_TRUE(contains(e.what(), "is " + std::to_string(bad)));
    }
    EXPECT_EQ(env.t(), 0);
    EXPECT_EQ(env.agent_cells()[0], (Cell{1, 1}));
    EXPECT_FALSE(env.done());
  }
  const int32_t first_bad[] = {9, kStay};
  try {
    env.step(first_bad);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "agent 0"));
    EXPECT_TRUE(contains(e.what(), "9"));
  }
}

}  // namespace
}  // namespace areq
