// trainer_state.json (DESIGN §5, §8).
#include "run/trainer_state.h"

#include <cmath>
#include <limits>
#include <utility>

#include "env/scenario.h"  // ConfigError

namespace areq {

using nlohmann::json;

json TrainerState::to_json() const {
  json episodes_json = json::array();
  for (const EpisodeStats& e : pending_episodes)
    episodes_json.push_back({e.episode_return, e.goals_found, e.success, e.length, e.collisions});
  std::vector<std::string> words;
  for (uint64_t w : act_rng) words.push_back(std::to_string(w));
  return {{"t_env", t_env},
          {"episodes", episodes},
          {"rounds", rounds},
          {"last_test_t", last_test_t},
          {"last_log_t", last_log_t},
          {"last_save_t", last_save_t},
          {"skipped_updates", skipped_updates},
          {"time_collect_s", time_collect_s},
          {"time_env_s", time_env_s},
          {"time_update_s", time_update_s},
          {"time_eval_s", time_eval_s},
          {"buffer_saved", buffer_saved},
          {"act_rng", words},
          {"pending_episodes", episodes_json},
          {"pending_learner",
           {{"loss", pending_learner.loss},
            {"td_error_abs", pending_learner.td_error_abs},
            {"q_taken_mean", pending_learner.q_taken_mean},
            {"target_mean", pending_learner.target_mean},
            {"grad_norm", pending_learner.grad_norm},
            {"count", pending_learner.count}}}};
}

namespace {

struct Reader {
  const json& j;
  const std::string& path;

  [[noreturn]] void fail(const std::string& key, const std::string& expected) const {
    throw ConfigError(path + ": '" + key + "' is " +
                      (j.contains(key) ? j.at(key).dump().substr(0, 60) : std::string("missing")) +
                      ", expected " + expected);
  }
  int64_t count(const char* key, int64_t min, bool optional = false, int64_t fallback = 0) const {
    if (!j.contains(key)) {
      if (optional) return fallback;
      fail(key, "an integer >= " + std::to_string(min));
    }
    const json& v = j.at(key);
    if (!v.is_number_integer() || (v.is_number_unsigned() && v.get<uint64_t>() > INT64_MAX) ||
        v.get<int64_t>() < min)
      fail(key, "an integer >= " + std::to_string(min));
    return v.get<int64_t>();
  }
  double seconds(const char* key, bool optional = false) const {
    if (!j.contains(key) && optional) return 0.0;
    if (!j.contains(key) || !j.at(key).is_number() || !(j.at(key).get<double>() >= 0) ||
        !std::isfinite(j.at(key).get<double>()))
      fail(key, "a finite number >= 0");
    return j.at(key).get<double>();
  }
};

double finite_number(const json& v, const std::string& path, const std::string& what) {
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    throw ConfigError(path + ": " + what + " is " + v.dump().substr(0, 60) +
                      ", expected a finite number");
  return v.get<double>();
}

int small_count(const json& v, const std::string& path, const std::string& what) {
  if (!v.is_number_integer() || v.get<int64_t>() < 0 ||
      v.get<int64_t>() > std::numeric_limits<int>::max())
    throw ConfigError(path + ": " + what + " is " + v.dump().substr(0, 60) +
                      ", expected an integer >= 0");
  return static_cast<int>(v.get<int64_t>());
}

}  // namespace

TrainerState TrainerState::parse(const std::string& text, const std::string& path) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw ConfigError(path + ": not valid JSON (" + std::string(e.what()) +
                      "); the checkpoint is damaged");
  }
  if (!j.is_object()) throw ConfigError(path + ": expected a JSON object");
  const Reader r{j, path};
  TrainerState s;
  s.t_env = r.count("t_env", 0);
  s.episodes = r.count("episodes", 0);
  s.rounds = r.count("rounds", 0);
  s.last_test_t = r.count("last_test_t", -1);
  s.last_log_t = r.count("last_log_t", 0);
  s.last_save_t = r.count("last_save_t", 0);
  // The schedules count from these: one past t_env would skip evaluations or saves silently.
  for (const auto& [key, value] : {std::pair<const char*, int64_t>{"last_test_t", s.last_test_t},
                                   {"last_log_t", s.last_log_t},
                                   {"last_save_t", s.last_save_t}})
    if (value > s.t_env) r.fail(key, "at most t_env (" + std::to_string(s.t_env) + ")");
  s.skipped_updates = r.count("skipped_updates", 0, /*optional=*/true);
  s.time_collect_s = r.seconds("time_collect_s");
  s.time_env_s = r.seconds("time_env_s", /*optional=*/true);
  s.time_update_s = r.seconds("time_update_s");
  s.time_eval_s = r.seconds("time_eval_s");
  if (!j.contains("buffer_saved") || !j.at("buffer_saved").is_boolean())
    r.fail("buffer_saved", "true or false");
  s.buffer_saved = j.at("buffer_saved").get<bool>();
  const json* rng = j.contains("act_rng") ? &j.at("act_rng") : nullptr;
  if (!rng || !rng->is_array() || rng->size() != 4) r.fail("act_rng", "4 decimal strings");
  for (size_t i = 0; i < 4; ++i) {
    const json& w = (*rng)[i];
    const std::string word = w.is_string() ? w.get<std::string>() : std::string();
    if (word.empty() || word.size() > 20 ||
        word.find_first_not_of("0123456789") != std::string::npos)
      r.fail("act_rng", "4 decimal strings of 64-bit words");
    try {
      s.act_rng[i] = std::stoull(word);
    } catch (const std::out_of_range&) {
      r.fail("act_rng", "4 decimal strings of 64-bit words");
    }
  }
  // xoshiro256's all-zero state only ever yields zeros: no generator reaches it, so a checkpoint
  // that holds it is damaged (resumed, its rejection sampling would never return).
  if (s.act_rng == std::array<uint64_t, 4>{}) r.fail("act_rng", "a generator state, not all zeros");
  if (j.contains("pending_episodes")) {
    const json& list = j.at("pending_episodes");
    if (!list.is_array()) r.fail("pending_episodes", "an array of episodes");
    for (const json& e : list) {
      if (!e.is_array() || e.size() != 5 || !e[2].is_boolean())
        r.fail("pending_episodes",
               "an array of [return, goals_found, success, length, collisions]");
      EpisodeStats t;
      t.episode_return = finite_number(e[0], path, "an episode's return");
      t.goals_found = small_count(e[1], path, "an episode's goals_found");
      t.success = e[2].get<bool>();
      t.length = small_count(e[3], path, "an episode's length");
      t.collisions = small_count(e[4], path, "an episode's collisions");
      s.pending_episodes.push_back(t);
    }
  }
  if (j.contains("pending_learner")) {
    const json& l = j.at("pending_learner");
    if (!l.is_object()) r.fail("pending_learner", "an object");
    const Reader lr{l, path};
    auto number = [&](const char* key) {
      if (!l.contains(key)) lr.fail(key, "a finite number");
      return finite_number(l.at(key), path, std::string("pending_learner.") + key);
    };
    s.pending_learner.loss = number("loss");
    s.pending_learner.td_error_abs = number("td_error_abs");
    s.pending_learner.q_taken_mean = number("q_taken_mean");
    s.pending_learner.target_mean = number("target_mean");
    s.pending_learner.grad_norm = number("grad_norm");
    s.pending_learner.count = lr.count("count", 0);
  }
  return s;
}

}  // namespace areq
