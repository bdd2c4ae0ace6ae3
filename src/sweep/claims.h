// The claim checks of a sweep report (docs/cluster.md "Claims"; ICCAS 2023 §6 for the four
// claims of configs/sweeps/fig3.yaml): each claim of the sweep file compares the test success of
// one run group with that of others, over seeds, by a rule fixed before the runs end:
//   higher:   holds when every run of the group lies above every run of each other group and the
//             exact one-sided rank test of that separation gives p <= 0.05 (3 seeds against 3:
//             p = 0.05); does not hold when the group's mean is not above the other's.
//   steadier: holds when each other group's sample variance over seeds exceeds the group's by
//             more than the F distribution's 0.95 quantile (3 seeds against 3: a ratio of 19);
//             does not hold when the other's variance is not above the group's.
// Otherwise, or with fewer than two runs in a group, it cannot tell. A claim holds when each of
// its comparisons holds and does not hold when one of them does not; until every run of its
// groups has finished it is "not yet".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sweep/sweep_spec.h"
#include "viz/run_metrics.h"

namespace areq {

enum class Verdict { kHolds, kDoesNotHold, kCannotTell, kNotYet };
std::string verdict_text(Verdict verdict);  // "holds", "does not hold", "cannot tell", "not yet"

// A run's test_success_rate at its last row (at_t_env 0) or at its first row with t_env >=
// at_t_env; NaN when it has no such row.
double success_at(const RunMetrics& run, int64_t at_t_env);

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
  Verdict verdict = Verdict::kCannotTell;  // by the numbers so far, also when the claim is not yet
  std::string reason;                      // the numbers behind the verdict, one sentence
};

struct ClaimResult {
  SweepClaim claim;
  int64_t at_t_env = 0;  // where the values were read (0: each run's final evaluation)
  Verdict verdict = Verdict::kCannotTell;
  std::vector<GroupValues> groups;  // claim.preset first, then claim.than
  std::vector<Comparison> comparisons;
};

// `groups` (read at `at_t_env`, see success_at) must hold claim.preset and every group of
// claim.than (std::invalid_argument naming the missing one otherwise).
ClaimResult check_claim(const SweepClaim& claim, const std::vector<GroupValues>& groups,
                        int64_t at_t_env);

// The report's claims.md: one section per claim with its values, comparisons and verdict.
// `measure` says what the values are, e.g. "test success on 512 episodes".
std::string claims_markdown(const std::vector<ClaimResult>& results, const std::string& measure);

}  // namespace areq
