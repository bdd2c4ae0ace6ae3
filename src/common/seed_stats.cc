// Statistics over a handful of seeds (see seed_stats.h). The incomplete beta function is the
// continued fraction of Abramowitz & Stegun 26.5.8, evaluated with the modified Lentz method.
#include "common/seed_stats.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace areq {

double mean_of(const std::vector<double>& xs) {
  if (xs.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0;
  for (double x : xs) sum += x;
  return sum / static_cast<double>(xs.size());
}

double sample_variance(const std::vector<double>& xs) {
  if (xs.size() < 2) return 0;
  const double m = mean_of(xs);
  double sum = 0;
  for (double x : xs) sum += (x - m) * (x - m);
  return sum / static_cast<double>(xs.size() - 1);
}

double separation_p_value(int n_a, int n_b) {
  if (n_a < 1 || n_b < 1)
    throw std::invalid_argument("separation_p_value: groups of " + std::to_string(n_a) + " and " +
                                std::to_string(n_b) + " runs, expected at least 1 each");
  double ways = 1;  // C(n_a + n_b, n_a), as a product of ratios
  for (int i = 1; i <= n_a; ++i) ways = ways * (n_b + i) / i;
  return 1.0 / ways;
}

namespace {

// The continued fraction of I_x(a, b) for x < (a + 1) / (a + b + 2).
double beta_continued_fraction(double x, double a, double b) {
  const double tiny = 1e-300;
  auto not_zero = [&](double v) { return std::fabs(v) < tiny ? tiny : v; };
  double c = 1, d = 1 / not_zero(1 - (a + b) * x / (a + 1));
  double h = d;
  // One term of the fraction: updates c and d, returns the factor it multiplies h by.
  auto lentz_step = [&](double num) {
    d = 1 / not_zero(1 + num * d);
    c = not_zero(1 + num / c);
    return d * c;
  };
  for (int m = 1; m <= 500; ++m) {
    const double m2 = 2.0 * m;
    // Even step: d_{2m} = m (b - m) x / ((a + 2m - 1)(a + 2m)).
    h *= lentz_step(m * (b - m) * x / ((a + m2 - 1) * (a + m2)));
    // Odd step: d_{2m+1} = -(a + m)(a + b + m) x / ((a + 2m)(a + 2m + 1)).
    const double step = lentz_step(-(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1)));
    h *= step;
    if (std::fabs(step - 1) < 1e-15) break;
  }
  return h;
}

}  // namespace

double regularized_incomplete_beta(double x, double a, double b) {
  if (!(a > 0) || !(b > 0) || !(x >= 0) || !(x <= 1))
    throw std::invalid_argument("regularized_incomplete_beta: x = " + std::to_string(x) +
                                ", a = " + std::to_string(a) + ", b = " + std::to_string(b) +
                                "; expected 0 <= x <= 1 and a, b > 0");
  if (x == 0 || x == 1) return x;
  const double log_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  if (x < (a + 1) / (a + b + 2)) return std::exp(log_front) * beta_continued_fraction(x, a, b) / a;
  return 1 - std::exp(log_front) * beta_continued_fraction(1 - x, b, a) / b;
}

double f_cdf(double x, double d1, double d2) {
  if (x <= 0) return 0;
  if (std::isinf(x)) return 1;
  return regularized_incomplete_beta(d1 * x / (d1 * x + d2), d1 / 2, d2 / 2);
}

double f_quantile(double p, double d1, double d2) {
  if (!(p > 0 && p < 1) || !(d1 > 0) || !(d2 > 0))
    throw std::invalid_argument("f_quantile: p = " + std::to_string(p) +
                                ", d1 = " + std::to_string(d1) + ", d2 = " + std::to_string(d2) +
                                "; expected 0 < p < 1 and positive degrees of freedom");
  double lo = 0, hi = 1;
  while (f_cdf(hi, d1, d2) < p) hi *= 2;
  while (hi - lo > 1e-10 * hi) {
    const double mid = (lo + hi) / 2;
    (f_cdf(mid, d1, d2) < p ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

}  // namespace areq
