// Typed YAML scalar reads with named errors (STYLE 4).
#include "config/yaml_values.h"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>

#include "env/scenario.h"

namespace areq {

std::string yaml_text(const YAML::Node& v) {
  YAML::Emitter e;
  e << YAML::Flow << v;
  return e.c_str();
}

std::string shortest_double_text(double value) {
  char text[32];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, value);
    if (std::strtod(text, nullptr) == value) break;
  }
  std::string out = text;
  // 1e-05 -> 1.0e-05: YAML 1.1 readers (PyYAML) take an exponent without a '.' for a string.
  const size_t e = out.find('e');
  if (e != std::string::npos && out.find('.') == std::string::npos) out.insert(e, ".0");
  return out;
}

namespace {
[[noreturn]] void bad(const std::string& source, const std::string& key, const YAML::Node& v,
                      const std::string& expected) {
  throw ConfigError(source + ": " + key + " = " + yaml_text(v) + " is invalid: expected " +
                    expected);
}
}  // namespace

int64_t yaml_int(const YAML::Node& v, const std::string& source, const std::string& key) {
  if (v.IsScalar()) {
    const std::string& text = v.Scalar();
    char* end = nullptr;
    errno = 0;
    const long long value = std::strtoll(text.c_str(), &end, 10);
    if (!text.empty() && *end == '\0' && errno == 0) return value;
    // Allow integral floats written in scientific notation, e.g. 1.5e6.
    const double d = std::strtod(text.c_str(), &end);
    // The range first: converting a double outside int64's range is undefined behaviour.
    if (!text.empty() && *end == '\0' && d >= -9.0e18 && d <= 9.0e18 &&
        d == static_cast<double>(static_cast<int64_t>(d)))
      return static_cast<int64_t>(d);
  }
  bad(source, key, v, "an integer");
}

uint64_t yaml_uint(const YAML::Node& v, const std::string& source, const std::string& key) {
  if (v.IsScalar()) {
    const std::string& text = v.Scalar();
    char* end = nullptr;
    errno = 0;
    const unsigned long long value = std::strtoull(text.c_str(), &end, 10);
    // strtoull skips leading space and negates a '-' (" -1" would wrap to 2^64 - 1): digits only.
    if (!text.empty() && text[0] >= '0' && text[0] <= '9' && *end == '\0' && errno == 0)
      return value;
  }
  bad(source, key, v, "a non-negative integer");
}

double yaml_double(const YAML::Node& v, const std::string& source, const std::string& key) {
  if (v.IsScalar()) {
    const std::string& text = v.Scalar();
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (!text.empty() && *end == '\0') return value;
  }
  bad(source, key, v, "a number");
}

bool yaml_bool(const YAML::Node& v, const std::string& source, const std::string& key) {
  if (v.IsScalar()) {
    const std::string& t = v.Scalar();
    if (t == "true" || t == "True" || t == "yes" || t == "on") return true;
    if (t == "false" || t == "False" || t == "no" || t == "off") return false;
  }
  bad(source, key, v, "true or false");
}

std::string yaml_string(const YAML::Node& v, const std::string& source, const std::string& key) {
  if (!v.IsScalar()) bad(source, key, v, "a string");
  return v.Scalar();
}

std::string yaml_key(const YAML::Node& key, const std::string& source) {
  if (key.IsScalar()) return key.Scalar();
  throw ConfigError(source + ":" + std::to_string(key.Mark().line + 1) +
                    ": a key must be a plain name, not " +
                    (key.IsNull() ? std::string("an empty key") : yaml_text(key)));
}

std::vector<std::string> yaml_string_list(const YAML::Node& v, const std::string& source,
                                          const std::string& key) {
  if (!v.IsSequence()) bad(source, key, v, "a list of strings");
  std::vector<std::string> out;
  for (const auto& item : v) out.push_back(yaml_string(item, source, key));
  return out;
}

YAML::Node parse_set_value(const std::string& assignment, std::string& key_out) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set '" + assignment + "' is invalid: expected key=value");
  key_out = assignment.substr(0, eq);
  try {
    return YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set " + assignment + ": cannot parse the value: " + e.msg);
  }
}

}  // namespace areq
