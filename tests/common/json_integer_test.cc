// json_integer (common/json_integer.h): integers read out of damaged JSON files are checked
// against the target type's range, never cast from a float.
#include "common/json_integer.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <string>

namespace areq {
namespace {

using nlohmann::json;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

TEST(JsonInteger, ReadsIntegersInsideTheRange) {
  EXPECT_EQ(json_integer<int>(json::parse("2147483647"), "x"), 2147483647);
  EXPECT_EQ(json_integer<int>(json::parse("-2147483648"), "x"), -2147483647 - 1);
  EXPECT_EQ(json_integer<uint64_t>(json::parse("18446744073709551615"), "x"), UINT64_MAX);
  EXPECT_EQ(json_integer<int64_t>(json::parse("-9223372036854775808"), "x"), INT64_MIN);
  EXPECT_EQ(json_integer<uint32_t>(json::parse("4294967295"), "x"), 4294967295u);
  // A value built in memory from a signed type (number_integer, not number_unsigned).
  EXPECT_EQ(json_integer<uint32_t>(json(int64_t{7}), "x"), 7u);
  EXPECT_EQ(json_integer<int>(json::parse("5"), "x", 5, 5), 5);
}

TEST(JsonInteger, RefusesValuesOutsideTheRangeNamingThem) {
  EXPECT_EQ(error_of([] { json_integer<int>(json::parse("2147483648"), "rows"); }),
            "'rows' is 2147483648, expected an integer in [-2147483648, 2147483647]");
  EXPECT_EQ(error_of([] { json_integer<uint32_t>(json::parse("-1"), "crc"); }),
            "'crc' is -1, expected an integer in [0, 4294967295]");
  EXPECT_EQ(error_of([] { json_integer<int64_t>(json::parse("9223372036854775808"), "t"); }),
            "'t' is 9223372036854775808, expected an integer in [-9223372036854775808, "
            "9223372036854775807]");
  EXPECT_EQ(error_of([] { json_integer<int>(json::parse("4"), "n", 5, 9); }),
            "'n' is 4, expected an integer in [5, 9]");
  EXPECT_EQ(error_of([] { json_integer<int>(json::parse("10"), "n", 5, 9); }),
            "'n' is 10, expected an integer in [5, 9]");
  EXPECT_EQ(error_of([] { json_integer<int64_t>(json::parse("-3"), "n", 0); }),
            "'n' is -3, expected an integer in [0, 9223372036854775807]");
}

TEST(JsonInteger, RefusesFloatsStringsAndOtherTypes) {
  // 1e300 and -1.5e19 are where nlohmann's own get<> casts out of range (undefined behaviour).
  for (const char* text : {"1e300", "-1.5e19", "2.5", "3.0", "\"7\"", "true", "null", "[1]"})
    EXPECT_NE(error_of([&] { json_integer<uint64_t>(json::parse(text), "seed"); }).find("'seed'"),
              std::string::npos)
        << text;
  EXPECT_EQ(error_of([] { json_integer<int>(json::parse("1e300"), "seed"); }),
            "'seed' is 1e+300, expected an integer in [-2147483648, 2147483647]");
}

TEST(JsonInteger, ArraysAreCheckedElementByElement) {
  EXPECT_EQ(json_integers<int64_t>(json::parse("[1, -2, 3]"), "slots"),
            (std::vector<int64_t>{1, -2, 3}));
  EXPECT_TRUE(json_integers<int>(json::parse("[]"), "slots").empty());
  EXPECT_EQ(error_of([] { json_integers<int>(json::parse("[1, 2.5]"), "slots"); }),
            "'slots' is 2.5, expected an integer in [-2147483648, 2147483647]");
  EXPECT_EQ(error_of([] { json_integers<int>(json::parse("{\"a\": 1}"), "slots"); }),
            "'slots' is {\"a\":1}, expected an array of integers");
}

}  // namespace
}  // namespace areq
