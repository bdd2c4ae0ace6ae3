// Sweep descriptions: sweep YAML files and their expansion into runs (see sweep_spec.h;
// DESIGN §9).
#include "sweep/sweep_spec.h"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <filesystem>
#include <map>
#include <set>

#include "config/run_config.h"
#include "config/scenario_loader.h"
#include "config/yaml_values.h"
#include "env/scenario.h"
#include "env/strings.h"

namespace areq {

namespace fs = std::filesystem;

namespace {

// "key=value" for a YAML mapping entry (the value as one line of flow YAML).
std::string assignment(const std::string& key, const YAML::Node& value) {
  return key + "=" + yaml_text(value);
}

void check_keys(const YAML::Node& map, const std::set<std::string>& known,
                const std::string& where) {
  for (const auto& item : map) {
    const std::string key = yaml_key(item.first, where);
    if (!known.count(key)) {
      std::vector<std::string> names(known.begin(), known.end());
      throw ConfigError(where + ": unknown key '" + key + "' (known keys: " + join(names) + ")");
    }
  }
}

YAML::Node expect_map(const YAML::Node& node, const std::string& where) {
  if (!node.IsMap()) throw ConfigError(where + " = " + yaml_text(node) + ": expected a mapping");
  return node;
}

// A `set:` mapping -> "key=value" list.
std::vector<std::string> read_set_map(const YAML::Node& node, const std::string& where) {
  std::vector<std::string> out;
  for (const auto& item : expect_map(node, where))
    out.push_back(assignment(yaml_key(item.first, where), item.second));
  return out;
}

std::vector<int64_t> read_seeds(const YAML::Node& node, const std::string& where) {
  std::vector<int64_t> seeds;
  if (node.IsScalar()) {
    const int64_t n = yaml_int(node, where, "seeds");
    if (n < 1 || n > kMaxSweepSeeds)
      throw ConfigError(where + ": seeds = " + yaml_text(node) +
                        " is invalid: expected a count in [1, " + std::to_string(kMaxSweepSeeds) +
                        "] or a list of seeds");
    for (int64_t s = 0; s < n; ++s) seeds.push_back(s);
    return seeds;
  }
  if (!node.IsSequence() || node.size() == 0)
    throw ConfigError(where + ": seeds = " + yaml_text(node) +
                      " is invalid: expected a count >= 1 or a list of seeds");
  for (const auto& item : node) {
    const int64_t s = yaml_int(item, where, "seeds");
    if (s < 0)
      throw ConfigError(where + ": seeds: " + yaml_text(item) +
                        " is invalid: expected "
                        "a seed >= 0");
    seeds.push_back(s);
  }
  return seeds;
}

std::vector<std::pair<std::string, std::vector<std::string>>> read_grid(const YAML::Node& node,
                                                                        const std::string& where) {
  std::vector<std::pair<std::string, std::vector<std::string>>> grid;
  for (const auto& item : expect_map(node, where)) {
    const std::string key = yaml_key(item.first, where);
    if (!item.second.IsSequence() || item.second.size() == 0)
      throw ConfigError(where + "." + key + " = " + yaml_text(item.second) +
                        ": expected a non-empty list of values");
    std::vector<std::string> values;
    for (const auto& v : item.second) values.push_back(yaml_text(v));
    grid.emplace_back(key, values);
  }
  return grid;
}

std::vector<SweepFigure> read_figures(const YAML::Node& node, const std::string& where) {
  if (!node.IsSequence())
    throw ConfigError(where + " = " + yaml_text(node) + ": expected a list of figures");
  std::vector<SweepFigure> figures;
  for (size_t i = 0; i < node.size(); ++i) {
    const std::string at = where + "[" + std::to_string(i) + "]";
    const YAML::Node f = expect_map(node[i], at);
    check_keys(f, {"file", "title", "presets", "labels"}, at);
    SweepFigure fig;
    if (!f["file"] || !f["presets"]) throw ConfigError(at + ": needs file and presets");
    fig.file = yaml_string(f["file"], at, "file");
    if (fig.file.find('/') != std::string::npos)
      throw ConfigError(at + ": file = " + fig.file +
                        " is invalid: expected a file name (it is written in the sweep folder)");
    if (f["title"]) fig.title = yaml_string(f["title"], at, "title");
    fig.presets = yaml_string_list(f["presets"], at, "presets");
    if (f["labels"])
      for (const auto& l : expect_map(f["labels"], at + ".labels"))
        fig.labels.emplace_back(yaml_key(l.first, at + ".labels"),
                                yaml_string(l.second, at + ".labels", yaml_key(l.first, at)));
    figures.push_back(fig);
  }
  return figures;
}

// Folder-name text of an override value: letters, digits, '.', '-' kept, the rest '_'.
std::string name_part(const std::string& text) {
  std::string out;
  for (char c : text)
    out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-') ? c : '_';
  return out;
}

// A preset given as a file path is stored absolute, so tasks started elsewhere find it.
std::string absolute_if_path(const std::string& name_or_path) {
  if (name_or_path.empty() || !is_config_path(name_or_path)) return name_or_path;
  return fs::absolute(name_or_path).lexically_normal().string();
}

std::string preset_stem(const std::string& preset) {
  return is_config_path(preset) ? fs::path(preset).stem().string() : preset;
}

std::vector<SweepClaim> read_claims(const YAML::Node& node, const std::string& where,
                                    const std::vector<std::string>& presets) {
  if (!node.IsSequence())
    throw ConfigError(where + " = " + yaml_text(node) + ": expected a list of claims");
  std::vector<SweepClaim> claims;
  // A claim names run groups: a preset of the sweep, or PRESET__KEY-VALUE in a grid sweep.
  auto check_group = [&](const std::string& group, const std::string& at) {
    const std::string preset = group.substr(0, group.find("__"));
    for (const std::string& p : presets)
      if (preset_stem(p) == preset) return;
    throw ConfigError(at + " = " + group + " is not a run group of the sweep: expected one of [" +
                      join(presets) + "], or PRESET__KEY-VALUE in a grid sweep");
  };
  for (size_t i = 0; i < node.size(); ++i) {
    const std::string at = where + "[" + std::to_string(i) + "]";
    const YAML::Node c = expect_map(node[i], at);
    check_keys(c, {"claim", "higher", "steadier", "than", "same_steps"}, at);
    if (!c["claim"] || !c["than"] || (c["higher"] ? 1 : 0) + (c["steadier"] ? 1 : 0) != 1)
      throw ConfigError(at + ": needs claim, than, and one of higher or steadier");
    SweepClaim claim;
    claim.claim = yaml_string(c["claim"], at, "claim");
    claim.kind = c["higher"] ? "higher" : "steadier";
    claim.preset = yaml_string(c[claim.kind], at, claim.kind);
    check_group(claim.preset, at + "." + claim.kind);
    claim.than = yaml_string_list(c["than"], at, "than");
    if (claim.than.empty()) throw ConfigError(at + ": than is empty");
    for (const std::string& g : claim.than) check_group(g, at + ".than");
    if (c["same_steps"]) claim.same_steps = yaml_bool(c["same_steps"], at, "same_steps");
    claims.push_back(claim);
  }
  return claims;
}

}  // namespace

std::string eval_file_name(int64_t episodes) { return "eval_" + std::to_string(episodes) + ".csv"; }

std::string find_sweep_file(const std::string& name_or_path) {
  return find_config_file(name_or_path, "sweep", "sweeps", [] { return known_configs("sweeps"); });
}

SweepSpec load_sweep_file(const std::string& path, const std::string& scale) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError("cannot open sweep file '" + path + "'");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(path + ": expected a mapping of sweep keys");
  check_keys(root,
             {"name", "presets", "seeds", "scenario", "set", "grid", "scales", "default_scale",
              "figures", "claims", "eval_episodes"},
             path);
  SweepSpec spec;
  spec.name =
      root["name"] ? yaml_string(root["name"], path, "name") : fs::path(path).stem().string();
  if (!root["presets"]) throw ConfigError(path + ": needs presets (a list of preset names)");
  spec.presets = yaml_string_list(root["presets"], path, "presets");
  if (spec.presets.empty()) throw ConfigError(path + ": presets is empty");
  spec.seeds = root["seeds"] ? read_seeds(root["seeds"], path) : std::vector<int64_t>{0};
  if (root["scenario"]) spec.scenario = yaml_string(root["scenario"], path, "scenario");
  if (root["set"]) spec.overrides = read_set_map(root["set"], path + ": set");
  if (root["grid"]) spec.grid = read_grid(root["grid"], path + ": grid");
  if (root["figures"]) spec.figures = read_figures(root["figures"], path + ": figures");
  if (root["claims"]) spec.claims = read_claims(root["claims"], path + ": claims", spec.presets);
  auto read_eval_episodes = [](const YAML::Node& node, const std::string& where) {
    const int64_t n = yaml_int(node, where, "eval_episodes");
    if (n < 0)
      throw ConfigError(where + ": eval_episodes is " + std::to_string(n) +
                        ", expected an integer >= 0 (0: no extra evaluation)");
    return n;
  };
  if (root["eval_episodes"]) spec.eval_episodes = read_eval_episodes(root["eval_episodes"], path);

  std::string chosen = scale;
  std::vector<std::string> scale_names;
  if (root["scales"])
    for (const auto& s : expect_map(root["scales"], path + ": scales"))
      scale_names.push_back(yaml_key(s.first, path + ": scales"));
  if (chosen.empty() && root["default_scale"])
    chosen = yaml_string(root["default_scale"], path, "default_scale");
  if (chosen.empty() && !scale_names.empty())
    throw ConfigError(path + ": choose a scale (--scale): one of [" + join(scale_names) + "]");
  if (!chosen.empty()) {
    if (!root["scales"] || !root["scales"][chosen])
      throw ConfigError(path + ": unknown scale '" + chosen + "' (scales: [" + join(scale_names) +
                        "])");
    const std::string at = path + ": scales." + chosen;
    const YAML::Node s = expect_map(root["scales"][chosen], at);
    check_keys(s, {"scenario", "set", "presets", "eval_episodes"}, at);
    if (s["eval_episodes"]) spec.eval_episodes = read_eval_episodes(s["eval_episodes"], at);
    if (s["scenario"]) spec.scenario = yaml_string(s["scenario"], at, "scenario");
    if (s["set"]) {
      const std::vector<std::string> sets = read_set_map(s["set"], at + ".set");
      spec.overrides.insert(spec.overrides.end(), sets.begin(), sets.end());
    }
    if (s["presets"])
      for (const auto& p : expect_map(s["presets"], at + ".presets")) {
        const std::string preset = yaml_key(p.first, at + ".presets");
        spec.preset_overrides.emplace_back(preset,
                                           read_set_map(p.second, at + ".presets." + preset));
      }
    spec.scale = chosen;
  }
  // Scenario names are looked up as configs; a relative path is taken from the file's folder.
  if (!spec.scenario.empty() && is_config_path(spec.scenario) &&
      fs::path(spec.scenario).is_relative())
    spec.scenario = (fs::path(path).parent_path() / spec.scenario).string();
  return spec;
}

std::vector<SweepRun> expand_sweep(const SweepSpec& spec,
                                   const std::vector<std::string>& thread_overrides) {
  if (spec.presets.empty()) throw ConfigError("a sweep needs at least one preset");
  if (spec.seeds.empty()) throw ConfigError("a sweep needs at least one seed");
  for (const auto& [preset, sets] : spec.preset_overrides) {
    bool listed = false;
    for (const std::string& p : spec.presets) listed |= p == preset;
    (void)sets;
    if (!listed)
      throw ConfigError("per-preset overrides for '" + preset +
                        "', which is not one of the sweep's presets [" + join(spec.presets) + "]");
  }
  // Grid combinations, the last key varying fastest.
  std::vector<std::vector<std::pair<std::string, std::string>>> combos = {{}};
  for (const auto& [key, values] : spec.grid) {
    std::vector<std::vector<std::pair<std::string, std::string>>> next;
    for (const auto& c : combos)
      for (const std::string& v : values) {
        auto e = c;
        e.emplace_back(key, v);
        next.push_back(e);
      }
    combos = next;
  }
  std::vector<SweepRun> runs;
  std::map<std::string, size_t> names;
  for (int64_t seed : spec.seeds) {
    for (const std::string& preset : spec.presets) {
      for (const auto& combo : combos) {
        SweepRun run;
        run.preset = absolute_if_path(preset);
        run.seed = seed;
        run.scenario = absolute_if_path(spec.scenario);
        run.overrides = thread_overrides;
        run.overrides.insert(run.overrides.end(), spec.overrides.begin(), spec.overrides.end());
        for (const auto& [p, sets] : spec.preset_overrides)
          if (p == preset) run.overrides.insert(run.overrides.end(), sets.begin(), sets.end());
        run.name = preset_stem(preset);
        for (const auto& [key, value] : combo) {
          run.overrides.push_back(key + "=" + value);
          run.name += "__" + name_part(key) + "-" + name_part(value);
        }
        run.name += "__seed" + std::to_string(seed);
        if (names.count(run.name))
          throw ConfigError("two runs of the sweep would share the folder '" + run.name +
                            "' (a preset or seed listed twice?)");
        names[run.name] = runs.size();
        ConfigRequest request;
        request.preset = run.preset;
        request.scenario = run.scenario;
        request.overrides = run.overrides;
        request.overrides.push_back("seed=" + std::to_string(seed));
        try {
          run.t_max = load_run_config(request).t_max;
        } catch (const ConfigError& e) {
          throw ConfigError("run " + run.name + ": " + e.what());
        }
        runs.push_back(run);
      }
    }
  }
  return runs;
}

bool is_resume_override(const std::string& assignment) {
  static const std::set<std::string> keys = {"device", "torch_threads", "blas_threads",
                                             "env_threads", "plot_curves"};
  const size_t eq = assignment.find('=');
  return eq != std::string::npos && keys.count(assignment.substr(0, eq));
}

}  // namespace areq
