// Typed reads of YAML scalars with errors that name the source, the key and the bad value
// (STYLE 4). Shared by every config loader.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace areq {

std::string yaml_text(const YAML::Node& value);  // the value as one line of flow YAML

// The shortest %g text that reads back (strtod) as exactly `value`: 0.99, not yaml-cpp's
// 0.98999999999999999. An exponent gets a '.' (1.0e-05), which YAML 1.1 readers need to see a
// number. For writing resolved configs people read.
std::string shortest_double_text(double value);

// Each throws ConfigError "<source>: <key> = <value> is invalid: expected <what>".
int64_t yaml_int(const YAML::Node& value, const std::string& source, const std::string& key);
uint64_t yaml_uint(const YAML::Node& value, const std::string& source, const std::string& key);
double yaml_double(const YAML::Node& value, const std::string& source, const std::string& key);
bool yaml_bool(const YAML::Node& value, const std::string& source, const std::string& key);
std::string yaml_string(const YAML::Node& value, const std::string& source, const std::string& key);
std::vector<std::string> yaml_string_list(const YAML::Node& value, const std::string& source,
                                          const std::string& key);

// A mapping key as a name; a key that is not a plain scalar (`? [a, b]: 1`, `? : 1`) is a
// ConfigError "<source>:<line>: a key must be a plain name, not <key>".
std::string yaml_key(const YAML::Node& key, const std::string& source);

// Parses the value part of a `--set key=value` (as YAML, so `[1, 2]` is a list).
YAML::Node parse_set_value(const std::string& assignment, std::string& key_out);

}  // namespace areq
