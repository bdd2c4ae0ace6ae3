// trainer_state.json (run/trainer_state.h; DESIGN §5, §8): the round trip keeps every counter,
// the acting RNG and the pending episodes and learner sums exactly; a file of the first format
// (without the later keys) still loads; a damaged file is a ConfigError naming it and the key.
#include "run/trainer_state.h"

#include <gtest/gtest.h>

#include <string>

#include "env/scenario.h"

namespace areq {
namespace {

TrainerState sample_state() {
  TrainerState s;
  s.t_env = 123456;
  s.episodes = 3000;
  s.rounds = 375;
  s.last_test_t = 120000;
  s.last_log_t = 120001;
  s.last_save_t = 100000;
  s.skipped_updates = 2;
  s.time_collect_s = 12.5;
  s.time_env_s = 1.25;
  s.time_update_s = 300.0625;
  s.time_eval_s = 4.0;
  s.buffer_saved = true;
  s.act_rng = {1, 18446744073709551615ull, 42, 7};
  s.pending_episodes = {{-31.0, 9, false, 50, 3}, {12.0, 10, true, 23, 0}};
  s.pending_learner = {0.1 + 0.2, 1.0 / 3.0, -2.5, 7.0, 1e-300, 17};
  return s;
}

std::string error_of(const std::string& text) {
  try {
    TrainerState::parse(text, "ckpt/trainer_state.json");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(TrainerState, RoundTripIsExact) {
  const TrainerState s = sample_state();
  const TrainerState back = TrainerState::parse(s.to_json().dump(2), "x");
  EXPECT_EQ(back.to_json(), s.to_json());
  EXPECT_EQ(back.act_rng[1], 18446744073709551615ull);
  EXPECT_EQ(back.pending_learner.loss, 0.1 + 0.2);  // doubles survive to the last bit
  EXPECT_EQ(back.pending_learner.td_error_abs, 1.0 / 3.0);
  EXPECT_EQ(back.pending_learner.grad_norm, 1e-300);
  ASSERT_EQ(back.pending_episodes.size(), 2u);
  EXPECT_EQ(back.pending_episodes[1].length, 23);
  EXPECT_TRUE(back.pending_episodes[1].success);
}

TEST(TrainerState, TheFirstFormatStillLoads) {
  nlohmann::json j = sample_state().to_json();
  for (const char* key : {"skipped_updates", "time_env_s", "pending_episodes", "pending_learner"})
    j.erase(key);
  const TrainerState back = TrainerState::parse(j.dump(), "x");
  EXPECT_EQ(back.t_env, 123456);
  EXPECT_EQ(back.skipped_updates, 0);
  EXPECT_TRUE(back.pending_episodes.empty());
  EXPECT_EQ(back.pending_learner.count, 0);
}

TEST(TrainerState, DamageIsNamed) {
  const nlohmann::json good = sample_state().to_json();
  auto with = [&](const char* key, const nlohmann::json& value) {
    nlohmann::json j = good;
    j[key] = value;
    return j.dump();
  };
  auto without = [&](const char* key) {
    nlohmann::json j = good;
    j.erase(key);
    return j.dump();
  };
  EXPECT_NE(error_of("{\"t_env\": 1").find("ckpt/trainer_state.json: not valid JSON"),
            std::string::npos);
  EXPECT_NE(error_of("[1]").find("expected a JSON object"), std::string::npos);
  EXPECT_NE(error_of(without("rounds")).find("'rounds' is missing, expected an integer >= 0"),
            std::string::npos);
  EXPECT_NE(error_of(with("t_env", -5)).find("'t_env' is -5, expected an integer >= 0"),
            std::string::npos);
  EXPECT_NE(error_of(with("t_env", 1.5)).find("'t_env' is 1.5"), std::string::npos);
  EXPECT_NE(error_of(with("time_eval_s", "x")).find("'time_eval_s' is \"x\""), std::string::npos);
  EXPECT_NE(error_of(with("act_rng", {"1", "2", "3"})).find("'act_rng'"), std::string::npos);
  EXPECT_NE(error_of(with("act_rng", {"1", "2", "3", "18446744073709551616"})).find("'act_rng'"),
            std::string::npos);
  EXPECT_NE(error_of(with("act_rng", {"0", "0", "0", "0"})).find("not all zeros"),
            std::string::npos);
  EXPECT_NE(error_of(with("pending_episodes", {{1.0, 2}})).find("'pending_episodes'"),
            std::string::npos);
  EXPECT_NE(error_of(with("pending_learner", {{"loss", 1.0}})).find("'td_error_abs' is missing"),
            std::string::npos);
  EXPECT_NE(error_of(with("last_test_t", 200000))
                .find("'last_test_t' is 200000, expected at most t_env (123456)"),
            std::string::npos);
  EXPECT_NE(error_of(with("last_save_t", 123457)).find("'last_save_t' is 123457"),
            std::string::npos);
  EXPECT_EQ(error_of(good.dump()), "no error");
}

}  // namespace
}  // namespace areq
