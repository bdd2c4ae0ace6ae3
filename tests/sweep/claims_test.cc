// The claim checks of a sweep report (sweep/claims.h): the values read from a run's rows, and
// each test's three outcomes on hand-made seed values whose means, spreads and orderings decide
// them.
#include "sweep/claims.h"

#include <gtest/gtest.h>

#include <cmath>

namespace areq {
namespace {

GroupValues group(const std::string& name, std::vector<double> values, int expected = -1) {
  GroupValues g;
  g.group = name;
  g.values = std::move(values);
  g.finished_runs = static_cast<int>(g.values.size());
  g.expected_runs = expected < 0 ? g.finished_runs : expected;
  return g;
}

SweepClaim claim(const std::string& kind, const std::vector<std::string>& than) {
  SweepClaim c;
  c.claim = "A beats the others";
  c.kind = kind;
  c.preset = "a";
  c.than = than;
  return c;
}

TEST(Claims, SuccessAtTheFinalOrTheFirstEvaluationAtOrAfterAStep) {
  RunMetrics run;
  run.columns = {"t_env", "test_success_rate"};
  run.rows = {{100, 0.1}, {200, 0.5}, {300, 0.7}};
  EXPECT_DOUBLE_EQ(success_at(run, 0), 0.7);
  EXPECT_DOUBLE_EQ(success_at(run, 150), 0.5);
  EXPECT_DOUBLE_EQ(success_at(run, 200), 0.5);
  EXPECT_TRUE(std::isnan(success_at(run, 301)));
}

TEST(Claims, MeanOfTheLastEvaluationsUpToTheClaimsPoint) {
  RunMetrics run;
  run.columns = {"t_env", "test_success_rate"};
  run.rows = {{100, 0.1}, {200, 0.5}, {300, 0.7}, {400, 0.9}};
  EXPECT_DOUBLE_EQ(mean_success_before(run, 0, 3), (0.5 + 0.7 + 0.9) / 3);
  EXPECT_DOUBLE_EQ(mean_success_before(run, 250, 3), (0.1 + 0.5 + 0.7) / 3);  // rows to 300
  EXPECT_DOUBLE_EQ(mean_success_before(run, 0, 1), 0.9);
  EXPECT_TRUE(std::isnan(mean_success_before(run, 200, 3)));  // only two rows up to 200
  EXPECT_TRUE(std::isnan(mean_success_before(run, 401, 3)));
}

TEST(Claims, HigherHoldsOnlyOnASeparationWithPAtMostFivePercent) {
  const auto b = group("b", {0.50, 0.60, 0.65});
  // Every run of a above every run of b, 3 against 3: p = 1/20.
  ClaimResult r = check_claim(claim("higher", {"b"}), {group("a", {0.70, 0.72, 0.74}), b}, 0);
  EXPECT_EQ(r.verdict, Verdict::kHolds);
  EXPECT_NE(r.comparisons[0].reason.find("p = 0.050"), std::string::npos)
      << r.comparisons[0].reason;
  // A higher mean (0.700 against 0.583) with overlapping runs (0.60 < 0.65): not supported.
  r = check_claim(claim("higher", {"b"}), {group("a", {0.70, 0.60, 0.80}), b}, 0);
  EXPECT_EQ(r.verdict, Verdict::kNotSupported);
  EXPECT_NE(r.comparisons[0].reason.find("overlap"), std::string::npos);
  // Separated, but 2 runs against 3 give p = 1/10.
  r = check_claim(claim("higher", {"b"}), {group("a", {0.70, 0.72}), b}, 0);
  EXPECT_EQ(r.verdict, Verdict::kNotSupported);
  EXPECT_NE(r.comparisons[0].reason.find("p = 0.100"), std::string::npos);
  // A lower mean with overlapping runs is not supported either: not a contradiction.
  r = check_claim(claim("higher", {"b"}), {group("a", {0.55, 0.58, 0.62}), b}, 0);
  EXPECT_EQ(r.verdict, Verdict::kNotSupported);
  // Every run of b above every run of a, p = 1/20: contradicted.
  r = check_claim(claim("higher", {"b"}), {group("a", {0.30, 0.35, 0.40}), b}, 0);
  EXPECT_EQ(r.verdict, Verdict::kContradicted);
  EXPECT_NE(r.comparisons[0].reason.find("every run of b above every run of a"), std::string::npos)
      << r.comparisons[0].reason;
  // The same the other way with 2 runs against 3 (p = 1/10): not supported.
  r = check_claim(claim("higher", {"b"}), {group("a", {0.30, 0.35}), b}, 0);
  EXPECT_EQ(r.verdict, Verdict::kNotSupported);
  // One run of a: no comparison over seeds.
  r = check_claim(claim("higher", {"b"}), {group("a", {0.99}), b}, 0);
  EXPECT_EQ(r.verdict, Verdict::kNotSupported);
  EXPECT_NE(r.comparisons[0].reason.find("needs two of each"), std::string::npos);
}

TEST(Claims, SteadierComparesTheVarianceRatioWithTheFQuantile) {
  const auto a = group("a", {0.70, 0.71, 0.72});  // sample variance 1e-4
  // Variance 0.04: a ratio of 400 against F(2, 2)'s 0.95 quantile, 19.
  ClaimResult r = check_claim(claim("steadier", {"b"}), {a, group("b", {0.5, 0.7, 0.9})}, 0);
  EXPECT_EQ(r.verdict, Verdict::kHolds);
  EXPECT_NE(r.comparisons[0].reason.find("variance ratio b / a 400.0"), std::string::npos)
      << r.comparisons[0].reason;
  EXPECT_NE(r.comparisons[0].reason.find("quantile 19.0"), std::string::npos);
  // Variance 9e-4: a ratio of 9, below 19.
  r = check_claim(claim("steadier", {"b"}), {a, group("b", {0.68, 0.71, 0.74})}, 0);
  EXPECT_EQ(r.verdict, Verdict::kNotSupported);
  // b varies less than a, by a ratio of 4 (variance 2.5e-5): not supported, not contradicted.
  r = check_claim(claim("steadier", {"b"}), {a, group("b", {0.705, 0.71, 0.715})}, 0);
  EXPECT_EQ(r.verdict, Verdict::kNotSupported);
  EXPECT_NE(r.comparisons[0].reason.find("the other way, variance ratio a / b 4.0"),
            std::string::npos)
      << r.comparisons[0].reason;
  // b varies less than a by a ratio of 100 (variance 1e-6), above 19: contradicted.
  r = check_claim(claim("steadier", {"b"}), {a, group("b", {0.709, 0.71, 0.711})}, 0);
  EXPECT_EQ(r.verdict, Verdict::kContradicted);
  // No spread in either group: nothing to tell.
  r = check_claim(claim("steadier", {"b"}),
                  {group("a", {0.5, 0.5, 0.5}), group("b", {0.25, 0.25, 0.25})}, 0);
  EXPECT_EQ(r.verdict, Verdict::kNotSupported);
}

TEST(Claims, SeveralComparisonsAndUnfinishedGroups) {
  const auto a = group("a", {0.70, 0.72, 0.74});
  const auto below = group("b", {0.50, 0.60, 0.65});
  const auto above = group("c", {0.80, 0.85, 0.90});
  const auto overlapping = group("d", {0.60, 0.71, 0.65});
  EXPECT_EQ(check_claim(claim("higher", {"b", "c"}), {a, below, above}, 0).verdict,
            Verdict::kContradicted);
  EXPECT_EQ(check_claim(claim("higher", {"b", "d"}), {a, below, overlapping}, 0).verdict,
            Verdict::kNotSupported);
  // A group with a run not finished: not yet, with the comparison so far.
  const ClaimResult r =
      check_claim(claim("higher", {"b"}), {a, group("b", {0.50, 0.60, 0.65}, 4)}, 0);
  EXPECT_EQ(r.verdict, Verdict::kNotYet);
  EXPECT_EQ(r.comparisons[0].verdict, Verdict::kHolds);
  EXPECT_THROW(check_claim(claim("higher", {"e"}), {a}, 0), std::invalid_argument);
}

TEST(Claims, MarkdownListsValuesComparisonsAndVerdicts) {
  ClaimResult done =
      check_claim(claim("higher", {"b"}),
                  {group("a", {0.7, 0.72, 0.74}), group("b", {0.5, 0.6, 0.65})}, 1500000);
  ClaimResult done_robust =
      check_claim(claim("higher", {"b"}),
                  {group("a", {0.6, 0.7, 0.74}), group("b", {0.5, 0.6, 0.65})}, 1500000);
  ClaimResult pending =
      check_claim(claim("higher", {"b"}), {group("a", {0.7, 0.72, 0.74}), group("b", {0.5}, 3)}, 0);
  const std::string md =
      claims_markdown({{done, done_robust}, {pending, pending}}, "test success on 512 episodes");
  EXPECT_NE(md.find("## 1. \"A beats the others\": **holds**"), std::string::npos) << md;
  EXPECT_NE(md.find("first evaluation at or after 1500000 env steps"), std::string::npos);
  EXPECT_NE(md.find("| a | 3 of 3 | 0.700 / 0.720 / 0.740 | 0.720 ± 0.020 |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("last three evaluations up to there: **not supported**"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| a | 3 of 3 | 0.600 / 0.700 / 0.740 |"), std::string::npos) << md;
  EXPECT_NE(md.find("## 2. \"A beats the others\": **not yet**"), std::string::npos);
  EXPECT_NE(md.find("| b | 1 of 3 | 0.500 |"), std::string::npos);
  EXPECT_NE(md.find("- against `b`: so far not supported"), std::string::npos) << md;
  EXPECT_NE(md.find("test success on 512 episodes"), std::string::npos);
}

}  // namespace
}  // namespace areq
