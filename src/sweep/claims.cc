// The claim checks of a sweep report (see claims.h).
#include "sweep/claims.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "common/seed_stats.h"
#include "viz/run_summary.h"

namespace areq {

namespace {

constexpr double kSignificance = 0.05;

std::string runs_text(int n) { return std::to_string(n) + (n == 1 ? " run" : " runs"); }

Comparison compare_higher(const GroupValues& a, const GroupValues& b) {
  Comparison c{b.group, Verdict::kCannotTell, ""};
  const double mean_a = mean_of(a.values), mean_b = mean_of(b.values);
  const std::string means =
      a.group + " " + decimal_text(mean_a, 3) + " against " + decimal_text(mean_b, 3);
  if (mean_a <= mean_b) {
    c.verdict = Verdict::kDoesNotHold;
    c.reason = "mean " + means + ": not above";
    return c;
  }
  const double min_a = *std::min_element(a.values.begin(), a.values.end());
  const double max_b = *std::max_element(b.values.begin(), b.values.end());
  const int na = static_cast<int>(a.values.size()), nb = static_cast<int>(b.values.size());
  if (min_a <= max_b) {
    c.reason = "mean " + means + ", but the runs overlap (lowest of " + a.group + " " +
               decimal_text(min_a, 3) + ", highest of " + b.group + " " + decimal_text(max_b, 3) +
               ")";
    return c;
  }
  const double p = separation_p_value(na, nb);
  c.reason = "mean " + means + "; every run above every run of " + b.group +
             " (one-sided exact rank test, p = " + decimal_text(p, 3) + ")";
  if (p <= kSignificance)
    c.verdict = Verdict::kHolds;
  else
    c.reason += ", more than " + decimal_text(kSignificance, 2) + " with " + std::to_string(na) +
                " against " + std::to_string(nb) + " runs";
  return c;
}

Comparison compare_steadier(const GroupValues& a, const GroupValues& b) {
  Comparison c{b.group, Verdict::kCannotTell, ""};
  const double var_a = sample_variance(a.values), var_b = sample_variance(b.values);
  const std::string stds = "std " + a.group + " " + decimal_text(std::sqrt(var_a), 3) +
                           " against " + decimal_text(std::sqrt(var_b), 3);
  if (var_b <= var_a) {
    c.verdict = Verdict::kDoesNotHold;
    c.reason = stds + ": not below";
    return c;
  }
  const double d_b = static_cast<double>(b.values.size() - 1);
  const double d_a = static_cast<double>(a.values.size() - 1);
  const double critical = f_quantile(1 - kSignificance, d_b, d_a);
  const double ratio = var_a > 0 ? var_b / var_a : std::numeric_limits<double>::infinity();
  const std::string ratio_text = std::isinf(ratio) ? "infinite" : decimal_text(ratio, 1);
  c.reason = stds + "; variance ratio " + ratio_text + ", F(" + decimal_text(d_b, 0) + ", " +
             decimal_text(d_a, 0) + ") 0.95 quantile " + decimal_text(critical, 1);
  if (ratio > critical)
    c.verdict = Verdict::kHolds;
  else
    c.reason += ": not above it";
  return c;
}

const GroupValues& find_group(const std::vector<GroupValues>& groups, const std::string& name) {
  for (const GroupValues& g : groups)
    if (g.group == name) return g;
  throw std::invalid_argument("check_claim: no values for the run group '" + name + "'");
}

}  // namespace

std::string verdict_text(Verdict verdict) {
  switch (verdict) {
    case Verdict::kHolds:
      return "holds";
    case Verdict::kDoesNotHold:
      return "does not hold";
    case Verdict::kCannotTell:
      return "cannot tell";
    case Verdict::kNotYet:
      return "not yet";
  }
  return "?";
}

double success_at(const RunMetrics& run, int64_t at_t_env) {
  const size_t t = run.column("t_env"), s = run.column("test_success_rate");
  for (size_t i = 0; i < run.rows.size(); ++i) {
    const bool last = i + 1 == run.rows.size();
    if (at_t_env > 0 ? run.rows[i][t] >= static_cast<double>(at_t_env) : last)
      return run.rows[i][s];
  }
  return std::numeric_limits<double>::quiet_NaN();
}

ClaimResult check_claim(const SweepClaim& claim, const std::vector<GroupValues>& groups,
                        int64_t at_t_env) {
  ClaimResult result;
  result.claim = claim;
  result.at_t_env = at_t_env;
  const GroupValues& a = find_group(groups, claim.preset);
  result.groups.push_back(a);
  bool finished = a.finished_runs == a.expected_runs;
  for (const std::string& other : claim.than) {
    const GroupValues& b = find_group(groups, other);
    result.groups.push_back(b);
    finished &= b.finished_runs == b.expected_runs;
    if (a.values.size() < 2 || b.values.size() < 2) {
      result.comparisons.push_back({other, Verdict::kCannotTell,
                                    runs_text(static_cast<int>(a.values.size())) + " of " +
                                        a.group + " and " +
                                        runs_text(static_cast<int>(b.values.size())) + " of " +
                                        other + ": a comparison over seeds needs two of each"});
      continue;
    }
    result.comparisons.push_back(claim.kind == "higher" ? compare_higher(a, b)
                                                        : compare_steadier(a, b));
  }
  bool all_hold = true, one_fails = false;
  for (const Comparison& c : result.comparisons) {
    all_hold &= c.verdict == Verdict::kHolds;
    one_fails |= c.verdict == Verdict::kDoesNotHold;
  }
  result.verdict = !finished   ? Verdict::kNotYet
                   : one_fails ? Verdict::kDoesNotHold
                   : all_hold  ? Verdict::kHolds
                               : Verdict::kCannotTell;
  return result;
}

std::string claims_markdown(const std::vector<ClaimResult>& results, const std::string& measure) {
  std::ostringstream md;
  md << "# Claims\n\nEach claim by the rule of its kind (docs/cluster.md \"Claims\"): `higher` "
        "holds when every run lies above every run of each compared group with p <= 0.05; "
        "`steadier` holds when each compared group's variance over seeds is larger by more than "
        "the F test's 0.95 quantile. Values: "
     << measure << "; std over seeds with divisor n - 1.\n";
  for (size_t i = 0; i < results.size(); ++i) {
    const ClaimResult& r = results[i];
    md << "\n## " << i + 1 << ". \"" << r.claim.claim << "\": **" << verdict_text(r.verdict)
       << "**\n\n`" << r.claim.preset << "` " << r.claim.kind << " than " <<
        [&] {
          std::string s;
          for (size_t k = 0; k < r.claim.than.size(); ++k)
            s += (k ? ", `" : "`") + r.claim.than[k] + "`";
          return s;
        }()
       << ", at "
       << (r.at_t_env > 0 ? "each run's first evaluation at or after " +
                                std::to_string(r.at_t_env) + " env steps"
                          : std::string("each run's final evaluation"))
       << ".\n\n| group | finished | values | mean ± std |\n| --- | --- | --- | --- |\n";
    for (const GroupValues& g : r.groups) {
      std::string values;
      for (size_t k = 0; k < g.values.size(); ++k)
        values += (k ? " / " : "") + decimal_text(g.values[k], 3);
      md << "| " << g.group << " | " << g.finished_runs << " of " << g.expected_runs << " | "
         << (values.empty() ? "—" : values) << " | "
         << (g.values.empty() ? "—"
                              : decimal_text(mean_of(g.values), 3) + " ± " +
                                    decimal_text(std::sqrt(sample_variance(g.values)), 3))
         << " |\n";
    }
    md << "\n";
    for (const Comparison& c : r.comparisons)
      md << "- against `" << c.other << "`: " << (r.verdict == Verdict::kNotYet ? "so far " : "")
         << verdict_text(c.verdict) << " (" << c.reason << ")\n";
  }
  return md.str();
}

}  // namespace areq
