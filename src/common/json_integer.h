// Integers read out of parsed JSON files that may be damaged or hostile (DESIGN §8): nlohmann's
// get<int>() converts a JSON float with a plain cast, which is undefined behaviour once the value
// is outside the target type (1e300, -1.5e19), and truncates 2.5 silently. json_integer accepts
// only JSON integers inside [min, max] and otherwise throws std::invalid_argument naming the
// field, the value as written and the range expected.
#pragma once

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

namespace areq {

template <typename T>
T json_integer(const nlohmann::json& v, const std::string& what,
               T min = std::numeric_limits<T>::min(), T max = std::numeric_limits<T>::max()) {
  static_assert(std::is_integral_v<T> && sizeof(T) <= sizeof(int64_t));
  // Negative values compare as int64_t, the others as uint64_t: no conversion can wrap.
  bool fits = false;
  if (v.is_number_integer()) {
    if (!v.is_number_unsigned() && v.get<int64_t>() < 0) {
      if constexpr (std::is_signed_v<T>)
        fits = v.get<int64_t>() >= static_cast<int64_t>(min) &&
               v.get<int64_t>() <= static_cast<int64_t>(max);
    } else {
      const uint64_t u = v.get<uint64_t>();
      if constexpr (std::is_signed_v<T>)
        fits = max >= 0 && u <= static_cast<uint64_t>(max) &&
               (min <= 0 || u >= static_cast<uint64_t>(min));
      else
        fits = u >= min && u <= max;
    }
  }
  if (!fits)
    throw std::invalid_argument("'" + what + "' is " + v.dump().substr(0, 40) +
                                ", expected an integer in [" + std::to_string(min) + ", " +
                                std::to_string(max) + "]");
  return v.is_number_unsigned() ? static_cast<T>(v.get<uint64_t>())
                                : static_cast<T>(v.get<int64_t>());
}

// An array of such integers.
template <typename T>
std::vector<T> json_integers(const nlohmann::json& v, const std::string& what,
                             T min = std::numeric_limits<T>::min(),
                             T max = std::numeric_limits<T>::max()) {
  if (!v.is_array())
    throw std::invalid_argument("'" + what + "' is " + v.dump().substr(0, 40) +
                                ", expected an array of integers");
  std::vector<T> out;
  out.reserve(v.size());
  for (const nlohmann::json& x : v) out.push_back(json_integer<T>(x, what, min, max));
  return out;
}

}  // namespace areq
