// The claim checks of a sweep report (docs/cluster.md "Claims"; ICCAS 2023 §6 for the four
// claims of configs/sweeps/fig3.yaml): each claim of the sweep file compares the test success of
// one run group with that of others, over seeds, by a test fixed before the runs end, with three
// outcomes:
//   higher:   holds when every run of the group lies above every run of each other group and the
//             exact one-sided rank test of that separation gives p <= 0.05 (3 seeds against 3:
//             p = 0.05); contradicted when the same test passes the other way (every run of the
//             other group above every run of the group, p <= 0.05).
//   steadier: holds when each other group's sample variance over seeds exceeds the group's by
//             more than the F distribution's 0.95 quantile (3 seeds against 3: a ratio of 19);
//             contradicted when the group's variance exceeds the other's by as much.
// Otherwise, or with fewer than two runs in a group, the claim is not supported (which is not
// contradicted). A claim holds when each of its comparisons holds, is contradicted when one of
// them is, and is not supported otherwise; until every run of its groups has finished it is
// "not yet". The report checks each claim twice: at the runs' final (or the claim's) evaluation,
// and, as a robustness check, on each run's mean of its last three evaluations up to that point.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sweep/sweep_spec.h"
#include "viz/run_metrics.h"

namespace areq {

enum class Verdict { kHolds, kContradicted, kNotSupported, kNotYet };
// "holds", "contradicted", "not supported", "not yet"
std::string verdict_text(Verdict verdict);

// A run's test_success_rate at its last row (at_t_env 0) or at its first row with t_env >=
// at_t_env; NaN when it has no such row.
double success_at(const RunMetrics& run, int64_t at_t_env);
// The mean test_success_rate of the `count` rows that end at success_at's row; NaN when the run
// has fewer rows up to there.
double mean_success_before(const RunMetrics& run, int64_t at_t_env, int count);

// The values of one run group.
struct GroupValues {
  std::string group;
  int expected_runs = 0;       // the sweep's runs of the group
  int finished_runs = 0;       // those finished
  std::vector<double> values;  // the test success of the finished runs that have an evaluation
                               // at or after at_t_env
};

struct Comparison {
  std::string other;
  Verdict verdict = Verdict::kNotSupported;  // by the numbers so far, also when not yet
  std::string reason;                        // the numbers behind the verdict, one sentence
};

struct ClaimResult {
  SweepClaim claim;
  int64_t at_t_env = 0;  // where the values were read (0: each run's final evaluation)
  Verdict verdict = Verdict::kNotSupported;
  std::vector<GroupValues> groups;  // claim.preset first, then claim.than
  std::vector<Comparison> comparisons;
};

// `groups` (read at `at_t_env`, see success_at) must hold claim.preset and every group of
// claim.than (std::invalid_argument naming the missing one otherwise).
ClaimResult check_claim(const SweepClaim& claim, const std::vector<GroupValues>& groups,
                        int64_t at_t_env);

// A claim checked on the final values and, for robustness, on the last-three-evaluation means.
struct ClaimReport {
  ClaimResult final_values;
  ClaimResult last_three;
};

// The report's claims.md: one section per claim with its values, comparisons and verdict, and
// the robustness check's. `measure` says what the values are, e.g. "test success on 512
// episodes".
std::string claims_markdown(const std::vector<ClaimReport>& reports, const std::string& measure);

}  // namespace areq
