// Statistics over a handful of seeds, for the claim checks of a sweep report (sweep/claims.h,
// docs/cluster.md "Claims"): mean, sample variance, the one-sided p-value of a complete
// separation of two groups (the exact rank test), and quantiles of the F distribution (the
// variance-ratio test).
#pragma once

#include <vector>

namespace areq {

double mean_of(const std::vector<double>& xs);
// Sample variance (divisor n - 1); 0 for fewer than two values.
double sample_variance(const std::vector<double>& xs);

// The chance that, with no difference between two groups of n_a and n_b runs, every run of the
// first lies above every run of the second: 1 / C(n_a + n_b, n_a) (the exact one-sided
// Mann-Whitney p-value of U = n_a n_b). 3 runs against 3: 0.05.
double separation_p_value(int n_a, int n_b);

// I_x(a, b), the regularized incomplete beta function (a, b > 0, 0 <= x <= 1).
double regularized_incomplete_beta(double x, double a, double b);
// P(F <= x) for the F distribution with (d1, d2) degrees of freedom.
double f_cdf(double x, double d1, double d2);
// The x with f_cdf(x, d1, d2) = p (0 < p < 1), by bisection to a relative 1e-10.
double f_quantile(double p, double d1, double d2);

}  // namespace areq
