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

// The exact rank test of a separation: every value of `top` above every value of `bottom`.
struct Separation {
  bool separated = false;
  double p = 1.0;
};

Separation separation(const std::vector<double>& top, const std::vector<double>& bottom) {
  Separation s;
  s.separated =
      *std::min_element(top.begin(), top.end()) > *std::max_element(bottom.begin(), bottom.end());
  if (s.separated)
    s.p = separation_p_value(static_cast<int>(top.size()), static_cast<int>(bottom.size()));
  return s;
}

std::string p_text(const Separation& s, const GroupValues& top, const GroupValues& bottom) {
  std::string text = "every run of " + top.group + " above every run of " + bottom.group +
                     " (one-sided exact rank test, p = " + decimal_text(s.p, 3) + ")";
  if (s.p > kSignificance)
    text += ", more than " + decimal_text(kSignificance, 2) + " with " +
            std::to_string(top.values.size()) + " against " + std::to_string(bottom.values.size()) +
            " runs";
  return text;
}

// "areq 0.650-0.739": a group's lowest and highest value.
std::string range_text(const GroupValues& g) {
  const auto [low, high] = std::minmax_element(g.values.begin(), g.values.end());
  return g.group + " " + decimal_text(*low, 3) + "-" + decimal_text(*high, 3);
}

Comparison compare_higher(const GroupValues& a, const GroupValues& b) {
  Comparison c{b.group, Verdict::kNotSupported, ""};
  const std::string means = "mean " + a.group + " " + decimal_text(mean_of(a.values), 3) +
                            " against " + decimal_text(mean_of(b.values), 3);
  const Separation up = separation(a.values, b.values), down = separation(b.values, a.values);
  if (up.separated) {
    c.reason = means + "; " + p_text(up, a, b);
    if (up.p <= kSignificance) c.verdict = Verdict::kHolds;
  } else if (down.separated) {
    c.reason = means + "; " + p_text(down, b, a);
    if (down.p <= kSignificance) c.verdict = Verdict::kContradicted;
  } else {
    c.reason = means + "; the runs overlap (" + range_text(a) + ", " + range_text(b) + ")";
  }
  return c;
}

Comparison compare_steadier(const GroupValues& a, const GroupValues& b) {
  Comparison c{b.group, Verdict::kNotSupported, ""};
  const double var_a = sample_variance(a.values), var_b = sample_variance(b.values);
  const double d_a = static_cast<double>(a.values.size() - 1);
  const double d_b = static_cast<double>(b.values.size() - 1);
  const auto ratio_text = [](double top, double bottom) {
    if (top == 0 && bottom == 0) return std::string("undefined (both 0)");
    return bottom > 0 ? decimal_text(top / bottom, 1) : std::string("infinite");
  };
  const std::string stds = "std " + a.group + " " + decimal_text(std::sqrt(var_a), 3) +
                           " against " + decimal_text(std::sqrt(var_b), 3);
  if (var_b >= var_a) {  // the claim's direction: b's variance over a's
    const double critical = f_quantile(1 - kSignificance, d_b, d_a);
    c.reason = stds + "; variance ratio " + b.group + " / " + a.group + " " +
               ratio_text(var_b, var_a) + ", F(" + decimal_text(d_b, 0) + ", " +
               decimal_text(d_a, 0) + ") 0.95 quantile " + decimal_text(critical, 1);
    if (var_b > 0 && (var_a == 0 || var_b / var_a > critical))
      c.verdict = Verdict::kHolds;
    else
      c.reason += ": not above it";
  } else {  // the other way: a's variance over b's
    const double critical = f_quantile(1 - kSignificance, d_a, d_b);
    c.reason = stds + "; the other way, variance ratio " + a.group + " / " + b.group + " " +
               ratio_text(var_a, var_b) + ", F(" + decimal_text(d_a, 0) + ", " +
               decimal_text(d_b, 0) + ") 0.95 quantile " + decimal_text(critical, 1);
    if (var_b == 0 || var_a / var_b > critical)
      c.verdict = Verdict::kContradicted;
    else
      c.reason += ": not above it";
  }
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
    case Verdict::kContradicted:
      return "contradicted";
    case Verdict::kNotSupported:
      return "not supported";
    case Verdict::kNotYet:
      return "not yet";
  }
  return "?";
}

namespace {

// One past the row a claim reads: the last row (at_t_env 0) or the first with t_env >= at_t_env;
// 0 when there is none.
size_t claim_row_end(const RunMetrics& run, int64_t at_t_env) {
  const size_t t = run.column("t_env");
  for (size_t i = 0; i < run.rows.size(); ++i) {
    const bool last = i + 1 == run.rows.size();
    if (at_t_env > 0 ? run.rows[i][t] >= static_cast<double>(at_t_env) : last) return i + 1;
  }
  return 0;
}

}  // namespace

double success_at(const RunMetrics& run, int64_t at_t_env) {
  const size_t end = claim_row_end(run, at_t_env);
  return end > 0 ? run.rows[end - 1][run.column("test_success_rate")]
                 : std::numeric_limits<double>::quiet_NaN();
}

double mean_success_before(const RunMetrics& run, int64_t at_t_env, int count) {
  const size_t end = claim_row_end(run, at_t_env), s = run.column("test_success_rate");
  if (count < 1 || end < static_cast<size_t>(count))
    return std::numeric_limits<double>::quiet_NaN();
  double sum = 0;
  for (size_t i = end - count; i < end; ++i) sum += run.rows[i][s];
  return sum / count;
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
      result.comparisons.push_back({other, Verdict::kNotSupported,
                                    runs_text(static_cast<int>(a.values.size())) + " of " +
                                        a.group + " and " +
                                        runs_text(static_cast<int>(b.values.size())) + " of " +
                                        other + ": a comparison over seeds needs two of each"});
      continue;
    }
    result.comparisons.push_back(claim.kind == "higher" ? compare_higher(a, b)
                                                        : compare_steadier(a, b));
  }
  bool all_hold = true, one_contradicted = false;
  for (const Comparison& c : result.comparisons) {
    all_hold &= c.verdict == Verdict::kHolds;
    one_contradicted |= c.verdict == Verdict::kContradicted;
  }
  result.verdict = !finished          ? Verdict::kNotYet
                   : one_contradicted ? Verdict::kContradicted
                   : all_hold         ? Verdict::kHolds
                                      : Verdict::kNotSupported;
  return result;
}

namespace {

void values_table(std::ostringstream& md, const ClaimResult& r) {
  md << "| group | finished | values | mean ± std |\n| --- | --- | --- | --- |\n";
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

}  // namespace

std::string claims_markdown(const std::vector<ClaimReport>& reports, const std::string& measure) {
  std::ostringstream md;
  md << "# Claims\n\nEach claim by the test of its kind (docs/cluster.md \"Claims\"): `higher` "
        "holds when every run lies above every run of each compared group with p <= 0.05; "
        "`steadier` holds when each compared group's variance over seeds is larger by more than "
        "the F test's 0.95 quantile. A claim is contradicted when the same test passes the other "
        "way, and not supported when neither passes. Values: "
     << measure
     << "; std over seeds with divisor n - 1. Robustness: the same test on each run's mean of "
        "its last three evaluations.\n";
  for (size_t i = 0; i < reports.size(); ++i) {
    const ClaimResult& r = reports[i].final_values;
    const ClaimResult& robust = reports[i].last_three;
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
       << ".\n\n";
    values_table(md, r);
    md << "\nRobustness, on the mean of each run's last three evaluations up to there: **"
       << verdict_text(robust.verdict) << "**\n\n";
    values_table(md, robust);
  }
  return md.str();
}

}  // namespace areq
