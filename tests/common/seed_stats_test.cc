// Statistics over seeds (common/seed_stats.h) against closed forms computed by hand: the rank
// test's 1 / C(n_a + n_b, n_a), the incomplete beta function's binomial identity for integer
// parameters, and the F quantiles that have closed forms (d1 = 2, or d1 = d2 = 1).
#include "common/seed_stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace areq {
namespace {

// P(Binomial(n, x) >= k), summed term by term: for integers a, b, I_x(a, b) = P(Bin(a+b-1, x) >=
// a).
double binomial_tail(int n, int k, double x) {
  double total = 0;
  for (int j = k; j <= n; ++j) {
    double choose = 1;
    for (int i = 1; i <= j; ++i) choose = choose * (n - j + i) / i;
    total += choose * std::pow(x, j) * std::pow(1 - x, n - j);
  }
  return total;
}

TEST(SeedStats, MeanAndSampleVariance) {
  EXPECT_DOUBLE_EQ(mean_of({1, 2, 3, 4}), 2.5);
  // Deviations -1.5, -0.5, 0.5, 1.5: squares sum to 5, over n - 1 = 3.
  EXPECT_DOUBLE_EQ(sample_variance({1, 2, 3, 4}), 5.0 / 3.0);
  EXPECT_EQ(sample_variance({0.7}), 0);
  EXPECT_TRUE(std::isnan(mean_of({})));
}

TEST(SeedStats, SeparationPValueIsOneOverTheOrderings) {
  EXPECT_NEAR(separation_p_value(3, 3), 1.0 / 20, 1e-15);  // C(6, 3) = 20
  EXPECT_NEAR(separation_p_value(2, 2), 1.0 / 6, 1e-15);
  EXPECT_NEAR(separation_p_value(2, 3), 1.0 / 10, 1e-15);
  EXPECT_NEAR(separation_p_value(4, 4), 1.0 / 70, 1e-15);
  EXPECT_NEAR(separation_p_value(1, 4), 1.0 / 5, 1e-15);
  EXPECT_THROW(separation_p_value(0, 3), std::invalid_argument);
}

TEST(SeedStats, IncompleteBetaMatchesTheBinomialIdentity) {
  EXPECT_NEAR(regularized_incomplete_beta(0.37, 1, 1), 0.37, 1e-14);
  EXPECT_NEAR(regularized_incomplete_beta(0.3, 3, 1), 0.027, 1e-14);     // x^a
  EXPECT_NEAR(regularized_incomplete_beta(0.3, 1, 2), 1 - 0.49, 1e-14);  // 1-(1-x)^b
  EXPECT_NEAR(regularized_incomplete_beta(0.3, 2, 3), 0.2646 + 0.0756 + 0.0081, 1e-13);
  // Both sides of the continued fraction's switch at x = (a + 1) / (a + b + 2).
  for (double x : {0.1, 0.45, 0.6, 0.9})
    EXPECT_NEAR(regularized_incomplete_beta(x, 10, 5), binomial_tail(14, 10, x), 1e-12) << x;
  EXPECT_EQ(regularized_incomplete_beta(0, 2, 2), 0);
  EXPECT_EQ(regularized_incomplete_beta(1, 2, 2), 1);
  EXPECT_THROW(regularized_incomplete_beta(1.5, 2, 2), std::invalid_argument);
}

TEST(SeedStats, FQuantilesOfTheClosedForms) {
  // d1 = 2: P(F <= x) = 1 - (1 + 2x / d2)^(-d2 / 2), so x_p = d2 / 2 ((1 - p)^(-2 / d2) - 1).
  EXPECT_NEAR(f_quantile(0.95, 2, 2), 19.0, 1e-7);
  EXPECT_NEAR(f_quantile(0.95, 2, 4), 2 * (std::pow(0.05, -0.5) - 1), 1e-7);  // 6.944
  // d1 = d2 = 1: P(F <= x) = (2 / pi) atan(sqrt(x)).
  const double t = std::tan(0.95 * M_PI / 2);
  EXPECT_NEAR(f_quantile(0.95, 1, 1), t * t, 1e-6 * t * t);  // 161.45
  // The reciprocal relation x_p(d1, d2) = 1 / x_(1-p)(d2, d1).
  EXPECT_NEAR(f_quantile(0.95, 3, 5) * f_quantile(0.05, 5, 3), 1.0, 1e-8);
  EXPECT_NEAR(f_cdf(19.0, 2, 2), 0.95, 1e-12);
  EXPECT_EQ(f_cdf(0, 2, 2), 0);
  try {
    f_quantile(1.0, 2, 2);
    FAIL() << "p = 1 was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("p = 1.0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace areq
