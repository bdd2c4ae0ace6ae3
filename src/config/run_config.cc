// Run configs: declared keys, YAML layering, validation (DESIGN §4; STYLE 4).
#include "config/run_config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <set>
#include <sstream>

#include "config/scenario_loader.h"
#include "config/yaml_values.h"
#include "env/strings.h"

namespace areq {

namespace fs = std::filesystem;

namespace {

// One declared key: how to read it into a RunConfig and how to write it back.
struct Field {
  std::string key;
  std::function<void(RunConfig&, const YAML::Node&, const std::string&)> read;
  std::function<void(const RunConfig&, YAML::Emitter&)> write;
};

void read_value(int& out, const YAML::Node& v, const std::string& s, const std::string& k) {
  const int64_t x = yaml_int(v, s, k);
  if (x < -2147483647LL || x > 2147483647LL)
    throw ConfigError(s + ": " + k + " = " + yaml_text(v) +
                      " is invalid: expected a 32-bit integer");
  out = static_cast<int>(x);
}
void read_value(int64_t& out, const YAML::Node& v, const std::string& s, const std::string& k) {
  out = yaml_int(v, s, k);
}
void read_value(uint64_t& out, const YAML::Node& v, const std::string& s, const std::string& k) {
  out = yaml_uint(v, s, k);
}
void read_value(double& out, const YAML::Node& v, const std::string& s, const std::string& k) {
  out = yaml_double(v, s, k);
}
void read_value(bool& out, const YAML::Node& v, const std::string& s, const std::string& k) {
  out = yaml_bool(v, s, k);
}
void read_value(std::string& out, const YAML::Node& v, const std::string& s, const std::string& k) {
  out = yaml_string(v, s, k);
}
void read_value(std::vector<std::string>& out, const YAML::Node& v, const std::string& s,
                const std::string& k) {
  out = yaml_string_list(v, s, k);
}

void write_value(YAML::Emitter& e, const std::vector<std::string>& v) { e << YAML::Flow << v; }
void write_value(YAML::Emitter& e, double v) { e << shortest_double_text(v); }
template <typename T>
void write_value(YAML::Emitter& e, const T& v) {
  e << v;
}

template <typename T>
Field field(const char* key, T RunConfig::*member) {
  return Field{key,
               [member, key](RunConfig& c, const YAML::Node& v, const std::string& src) {
                 read_value(c.*member, v, src, key);
               },
               [member](const RunConfig& c, YAML::Emitter& e) { write_value(e, c.*member); }};
}

const std::vector<Field>& fields() {
  static const std::vector<Field> all = {
      field("name", &RunConfig::name),
      field("scenario", &RunConfig::scenario),
      field("seed", &RunConfig::seed),
      field("device", &RunConfig::device),
      field("agent", &RunConfig::agent),
      field("embed_dim", &RunConfig::embed_dim),
      field("ensemble_size", &RunConfig::ensemble_size),
      field("ensemble_subset", &RunConfig::ensemble_subset),
      field("rnn_hidden_dim", &RunConfig::rnn_hidden_dim),
      field("obs_agent_id", &RunConfig::obs_agent_id),
      field("obs_last_action", &RunConfig::obs_last_action),
      field("agent_map_goals", &RunConfig::agent_map_goals),
      field("mixer", &RunConfig::mixer),
      field("state_parts", &RunConfig::state_parts),
      field("mixing_embed_dim", &RunConfig::mixing_embed_dim),
      field("hypernet_embed", &RunConfig::hypernet_embed),
      field("qplex_num_kernel", &RunConfig::qplex_num_kernel),
      field("gamma", &RunConfig::gamma),
      field("optimizer", &RunConfig::optimizer),
      field("lr", &RunConfig::lr),
      field("optim_alpha", &RunConfig::optim_alpha),
      field("optim_eps", &RunConfig::optim_eps),
      field("grad_norm_clip", &RunConfig::grad_norm_clip),
      field("target_update_interval", &RunConfig::target_update_interval),
      field("double_q", &RunConfig::double_q),
      field("td_lambda", &RunConfig::td_lambda),
      field("pack_episodes", &RunConfig::pack_episodes),
      field("nan_policy", &RunConfig::nan_policy),
      field("buffer_size", &RunConfig::buffer_size),
      field("batch_size", &RunConfig::batch_size),
      field("batch_size_run", &RunConfig::batch_size_run),
      field("utd", &RunConfig::utd),
      field("t_max", &RunConfig::t_max),
      field("epsilon_start", &RunConfig::epsilon_start),
      field("epsilon_finish", &RunConfig::epsilon_finish),
      field("epsilon_anneal_time", &RunConfig::epsilon_anneal_time),
      field("test_interval", &RunConfig::test_interval),
      field("test_nepisode", &RunConfig::test_nepisode),
      field("final_test_nepisode", &RunConfig::final_test_nepisode),
      field("stop_success", &RunConfig::stop_success),
      field("log_interval", &RunConfig::log_interval),
      field("save_interval", &RunConfig::save_interval),
      field("save_buffer", &RunConfig::save_buffer),
      field("keep_checkpoints", &RunConfig::keep_checkpoints),
      field("plot_curves", &RunConfig::plot_curves),
      field("results_dir", &RunConfig::results_dir),
      field("torch_threads", &RunConfig::torch_threads),
      field("blas_threads", &RunConfig::blas_threads),
      field("env_threads", &RunConfig::env_threads),
  };
  return all;
}

const Field* find_field(const std::string& key) {
  for (const Field& f : fields())
    if (f.key == key) return &f;
  return nullptr;
}

[[noreturn]] void unknown_key(const std::string& source, const std::string& key) {
  std::vector<std::string> known;
  for (const Field& f : fields()) known.push_back(f.key);
  throw ConfigError(source + ": unknown key '" + key + "' (known keys: env, " + join(known) +
                    "; scenario keys go under env: or as --set env.KEY=VALUE)");
}

YAML::Node load_yaml_file(const std::string& path) {
  try {
    YAML::Node root = YAML::LoadFile(path);
    if (!root.IsNull() && !root.IsMap())
      throw ConfigError(path + ": expected a mapping of config keys");
    return root;
  } catch (const YAML::BadFile&) {
    throw ConfigError("cannot open config file '" + path + "'");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

// configs/default.yaml, by name in the config folders.
std::string default_config_file() {
  return find_config_file("default", "config", "", [] { return std::vector<std::string>{}; });
}

// Applies an env: mapping to a scenario.
void apply_env_map(ScenarioConfig& env, const YAML::Node& map, const std::string& source) {
  if (!map || map.IsNull()) return;
  if (!map.IsMap()) throw ConfigError(source + ": env must be a mapping of scenario keys");
  for (const auto& item : map)
    set_scenario_key(env, yaml_key(item.first, source), item.second, source + " env");
}

void read_all_fields(RunConfig& config, const YAML::Node& merged,
                     const std::vector<std::string>& sources, const std::string& where) {
  for (const Field& f : fields()) {
    const YAML::Node v = merged[f.key];
    if (!v)
      throw ConfigError(where + ": the key '" + f.key +
                        "' has no value (default.yaml must set it)");
    const std::string& src = sources.empty() ? where : sources[&f - fields().data()];
    f.read(config, v, src);
  }
}

}  // namespace

std::vector<std::string> known_presets() {
  std::vector<std::string> out = known_configs("");
  out.erase(std::remove(out.begin(), out.end(), "default"), out.end());
  return out;
}

RunConfig load_run_config(const ConfigRequest& request) {
  const std::string default_path = default_config_file();
  const YAML::Node base = load_yaml_file(default_path);
  YAML::Node merged;
  std::vector<std::string> sources(fields().size(), default_path);
  std::vector<std::pair<YAML::Node, std::string>> env_layers;  // (env map, source)
  for (const auto& item : base) {
    const std::string key = yaml_key(item.first, default_path);
    if (key == "env") {
      env_layers.emplace_back(item.second, default_path);
      continue;
    }
    if (!find_field(key)) unknown_key(default_path, key);
    merged[key] = item.second;
  }
  auto set_key = [&](const std::string& key, const YAML::Node& value, const std::string& src) {
    const Field* f = find_field(key);
    if (!f) unknown_key(src, key);
    merged[key] = value;
    sources[f - fields().data()] = src;
  };

  if (!request.preset.empty()) {
    const std::string path = find_config_file(request.preset, "preset", "", known_presets);
    const YAML::Node preset = load_yaml_file(path);
    for (const auto& item : preset) {
      const std::string key = yaml_key(item.first, path);
      if (key == "env")
        env_layers.emplace_back(item.second, path);
      else
        set_key(key, item.second, path);
    }
  }
  std::vector<std::string> env_sets;
  for (const std::string& o : request.overrides) {
    std::string key;
    const YAML::Node value = parse_set_value(o, key);
    if (key.rfind("env.", 0) == 0)
      env_sets.push_back(o.substr(4));
    else
      set_key(key, value, "--set");
  }
  if (!request.scenario.empty()) set_key("scenario", YAML::Node(request.scenario), "--scenario");

  RunConfig config;
  read_all_fields(config, merged, sources, default_path);
  // The scenario layer, then every env: mapping, then --set env.KEY=VALUE.
  const std::string scenario_path =
      find_config_file(config.scenario, "scenario", "scenarios", known_scenarios);
  config.env = load_scenario_file(scenario_path);
  for (const auto& [map, src] : env_layers) apply_env_map(config.env, map, src);
  for (const std::string& o : env_sets) apply_scenario_override(config.env, o);
  bool env_changed = !env_sets.empty();
  for (const auto& layer : env_layers) env_changed |= layer.first.IsMap() && layer.first.size() > 0;
  validate_scenario(config.env,
                    scenario_path + (env_changed ? " (with env: / --set env.* overrides)" : ""));
  validate_run_config(config, request.preset.empty() ? default_path : request.preset);
  return config;
}

RunConfig load_resolved_config(const std::string& path,
                               std::vector<std::string>* keys_from_defaults) {
  const YAML::Node root = load_yaml_file(path);
  YAML::Node merged;
  RunConfig config;
  for (const auto& item : root) {
    const std::string key = yaml_key(item.first, path);
    if (key == "env")
      apply_env_map(config.env, item.second, path);
    else if (!find_field(key))
      unknown_key(path, key);
    else
      merged[key] = item.second;
  }
  // A run folder written before a key existed: that key takes default.yaml's value, which by
  // rule (docs/training.md) trains as the builds before the key did.
  std::vector<Field const*> missing;
  for (const Field& f : fields())
    if (!merged[f.key]) missing.push_back(&f);
  if (!missing.empty()) {
    const YAML::Node base = load_yaml_file(default_config_file());
    for (const Field* f : missing) {
      merged[f->key] = base[f->key];
      if (keys_from_defaults) keys_from_defaults->push_back(f->key);
    }
  }
  read_all_fields(config, merged, {}, path);
  validate_scenario(config.env, path);
  validate_run_config(config, path);
  return config;
}

RunConfig load_run_folder_config(const std::string& run_dir) {
  const std::string path = (fs::path(run_dir) / "config.yaml").string();
  std::vector<std::string> defaulted;
  RunConfig config = load_resolved_config(path, &defaulted);
  for (const std::string& key : defaulted)
    std::cerr << "note: " << path << " has no " << key
              << " (written by an older build); using default.yaml's value\n";
  return config;
}

void apply_resume_overrides(const std::vector<std::string>& overrides, RunConfig& config) {
  // A new budget, the settings that change how fast the run goes, not what it learns, how many
  // checkpoints it keeps, and what a non-finite loss does (nothing, unless the run diverges).
  static const std::set<std::string> allowed = {
      "t_max",       "device",           "torch_threads", "blas_threads",  "env_threads",
      "plot_curves", "keep_checkpoints", "nan_policy",    "pack_episodes", "stop_success"};
  for (const std::string& o : overrides) {
    std::string key;
    const YAML::Node value = parse_set_value(o, key);
    if (!allowed.count(key))
      throw ConfigError("--set " + o +
                        ": --resume accepts only --set t_max=N (a new budget for the run it "
                        "continues), device, the thread settings torch_threads, blas_threads, "
                        "env_threads, and plot_curves, keep_checkpoints, nan_policy, pack_episodes "
                        "and stop_success; '" +
                        key + "' would change that run");
    find_field(key)->read(config, value, "--set");
    validate_run_config(config, "--set");
  }
}

std::string run_config_to_yaml(const RunConfig& config) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  for (const Field& f : fields()) {
    e << YAML::Key << f.key << YAML::Value;
    f.write(config, e);
  }
  e << YAML::Key << "env" << YAML::Value << YAML::Load(scenario_to_yaml(config.env));
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

void validate_run_config(const RunConfig& c, const std::string& src) {
  auto fail = [&](const std::string& key, const std::string& value, const std::string& expected) {
    throw ConfigError(src + ": " + key + " = " + value + " is invalid: expected " + expected);
  };
  auto one_of = [&](const std::string& key, const std::string& value,
                    const std::vector<std::string>& allowed) {
    if (std::find(allowed.begin(), allowed.end(), value) != allowed.end()) return;
    fail(key, value, "one of " + join(allowed, " | "));
  };
  auto positive = [&](const std::string& key, double value) {
    if (!(value > 0) || std::isinf(value)) {  // inf parses as a number, and NaN fails > 0
      std::ostringstream v;
      v << value;
      fail(key, v.str(), "a positive finite number");
    }
  };
  one_of("device", c.device, {"cpu", "cuda"});
  one_of("agent", c.agent, {"attention", "fc", "rnn"});
  one_of("mixer", c.mixer, {"qmix", "vdn", "qplex"});
  one_of("optimizer", c.optimizer, {"adam", "rmsprop"});
  one_of("nan_policy", c.nan_policy, {"stop", "skip_update"});
  for (const auto& part : c.state_parts) one_of("state_parts", part, {"geodesic", "map"});
  if (c.state_parts.empty() && c.mixer != "vdn")
    fail("state_parts", "[]", "at least one of geodesic, map for the " + c.mixer + " mixer");
  positive("embed_dim", c.embed_dim);
  positive("ensemble_size", c.ensemble_size);
  if (c.ensemble_subset < 1 || c.ensemble_subset > c.ensemble_size)
    fail("ensemble_subset", std::to_string(c.ensemble_subset),
         "an integer in [1, ensemble_size = " + std::to_string(c.ensemble_size) + "]");
  positive("rnn_hidden_dim", c.rnn_hidden_dim);
  if (c.agent_map_goals && c.agent == "rnn")
    fail("agent_map_goals", "true",
         "false for agent = rnn (it has no local-map CNN; the goals are in its flat input)");
  positive("mixing_embed_dim", c.mixing_embed_dim);
  positive("hypernet_embed", c.hypernet_embed);
  positive("qplex_num_kernel", c.qplex_num_kernel);
  if (!(c.gamma >= 0 && c.gamma <= 1)) fail("gamma", std::to_string(c.gamma), "a number in [0, 1]");
  if (!(c.td_lambda >= 0 && c.td_lambda <= 1))
    fail("td_lambda", std::to_string(c.td_lambda), "a number in [0, 1]");
  if (!(c.optim_alpha >= 0 && c.optim_alpha < 1))  // RMSprop's smoothing constant
    fail("optim_alpha", std::to_string(c.optim_alpha), "a number in [0, 1)");
  positive("lr", c.lr);
  positive("optim_eps", c.optim_eps);
  positive("grad_norm_clip", c.grad_norm_clip);
  positive("target_update_interval", c.target_update_interval);
  positive("buffer_size", c.buffer_size);
  positive("batch_size", c.batch_size);
  if (c.batch_size > c.buffer_size)
    fail("batch_size", std::to_string(c.batch_size),
         "at most buffer_size = " + std::to_string(c.buffer_size));
  positive("batch_size_run", c.batch_size_run);
  if (c.utd < 0) fail("utd", std::to_string(c.utd), "an integer >= 0");
  positive("t_max", static_cast<double>(c.t_max));
  if (!(c.epsilon_start >= 0 && c.epsilon_start <= 1))
    fail("epsilon_start", std::to_string(c.epsilon_start), "a number in [0, 1]");
  if (!(c.epsilon_finish >= 0 && c.epsilon_finish <= 1))
    fail("epsilon_finish", std::to_string(c.epsilon_finish), "a number in [0, 1]");
  if (c.epsilon_anneal_time < 0)
    fail("epsilon_anneal_time", std::to_string(c.epsilon_anneal_time), "an integer >= 0");
  positive("test_interval", static_cast<double>(c.test_interval));
  if (c.test_nepisode < 1)
    fail("test_nepisode", std::to_string(c.test_nepisode), "an integer >= 1");
  if (c.final_test_nepisode < 0)
    fail("final_test_nepisode", std::to_string(c.final_test_nepisode), "an integer >= 0");
  if (!(c.stop_success >= 0 && c.stop_success <= 1))
    fail("stop_success", std::to_string(c.stop_success), "a number in [0, 1] (0: off)");
  positive("log_interval", static_cast<double>(c.log_interval));
  if (c.save_interval < 0)
    fail("save_interval", std::to_string(c.save_interval), "an integer >= 0");
  if (c.keep_checkpoints < 0)
    fail("keep_checkpoints", std::to_string(c.keep_checkpoints), "an integer >= 0 (0: keep all)");
  positive("torch_threads", c.torch_threads);
  positive("env_threads", c.env_threads);
  if (c.blas_threads < 0) fail("blas_threads", std::to_string(c.blas_threads), "an integer >= 0");
  if (c.results_dir.empty()) fail("results_dir", "''", "a folder path");
}

}  // namespace areq
