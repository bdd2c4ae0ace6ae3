// Scenario configs from YAML (DESIGN §2, STYLE 4 "declared, validated parameters"): named
// scenarios live in configs/scenarios/NAME.yaml; every key is declared here with its type, an
// unknown or mistyped key is an error naming the key and the file, and `--set key=value`
// overrides use the same declarations.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "env/scenario.h"

namespace YAML {
class Node;
}

namespace areq {

// The scenario keys, in the order they are documented and written.
const std::vector<std::string>& scenario_keys();

// Sets one key from a YAML value; `source` names where it came from in error messages.
// Range keys (size, density, wall_components) take a number or a two-element list [min, max].
void set_scenario_key(ScenarioConfig& config, const std::string& key, const YAML::Node& value,
                      const std::string& source);

// Applies "key=value" (value parsed as YAML, e.g. `size=[10,40]`).
void apply_scenario_override(ScenarioConfig& config, const std::string& assignment);

// Reads a scenario YAML file on top of the defaults of ScenarioConfig. A relative `map_file`
// is taken relative to the YAML file's folder.
ScenarioConfig load_scenario_file(const std::string& path);

// True when `name_or_path` names a file rather than a config: it contains '/' or ends in
// ".yaml" / ".yml". Anything else is a name looked up in the config folders, so a stray file
// called `areq` in the working directory (the binary, say) never hides the preset `areq`.
bool is_config_path(const std::string& name_or_path);

// Folders searched for named configs, in order: $AREQ_CONFIG_DIR, ./configs, the installed
// configs/ (set_installed_config_dir; an installed Python package's own copy), the source tree's
// configs/ (compiled in; none in a pip-built package).
std::vector<std::string> config_dirs();
// The installed copy of configs/ that config_dirs() lists third ("" for none, the default).
void set_installed_config_dir(const std::string& dir);
// Names of the YAML files in `subdir` of the config folders ("" for the folders themselves),
// sorted, each once.
std::vector<std::string> known_configs(const std::string& subdir);
// Names of the scenario files (configs/scenarios/*.yaml) in the config folders, sorted.
std::vector<std::string> known_scenarios();

// The YAML file that `name_or_path` names: the path itself when is_config_path() (a ConfigError
// "cannot open WHAT file '...'" when it is not a file), else NAME.yaml in `subdir` of the first
// config folder that has it (a ConfigError "unknown WHAT 'NAME': not a file, and not one of
// [...]" listing `known()` otherwise). Presets, scenarios and sweeps are all found this way.
std::string find_config_file(const std::string& name_or_path, const std::string& what,
                             const std::string& subdir,
                             const std::function<std::vector<std::string>()>& known);

// `name_or_path` is a YAML file path or the name of a file in configs/scenarios/. Unknown names
// are an error listing the known ones. The result is validated.
ScenarioConfig load_scenario(const std::string& name_or_path,
                             const std::vector<std::string>& overrides = {});

// The scenario as YAML text (every key), for run folders and `--help` output.
std::string scenario_to_yaml(const ScenarioConfig& config);

}  // namespace areq
