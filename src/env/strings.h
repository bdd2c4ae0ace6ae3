// Small text helpers shared by every layer (env is the base every other layer links).
#pragma once

#include <string>
#include <vector>

namespace areq {

// "a, b, c" for {"a", "b", "c"}; the separator is configurable (e.g. " | ").
inline std::string join(const std::vector<std::string>& items, const std::string& sep = ", ") {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : sep) + item;
  return out;
}

}  // namespace areq
