// `areq summary` (docs/results.md): one row per preset over its
// runs (seeds) — the final evaluation's test success rate and goals found (mean ± std across
// runs), the env steps at which each run first reached a success threshold (0.9 by default), and
// the wall time, and the success rate of final_eval.json (many test episodes) where runs have it —
// as a Markdown table or JSON lines.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "viz/run_metrics.h"

namespace areq {

struct PresetSummary {
  std::string preset;
  int runs = 0;
  double final_t_env_mean = 0;
  double success_mean = 0, success_std = 0;  // final evaluation; std: population, 0 for one run
  double goals_mean = 0, goals_std = 0;
  int reached = 0;               // runs whose test success ever reached the threshold
  double first_reach_mean = -1;  // mean env steps to the first such evaluation (-1: none)
  double wall_time_mean_s = -1;  // last row's wall_time_s (-1: column missing)
  // Mean wall_time_s at the first row at or after each reaching run's first reach (-1: none
  // reached, or a run has no wall times). Files without wall_time_s (eval_N.csv) take both wall
  // times from the run's metrics.csv.
  double wall_to_reach_mean_s = -1;
  // From RUN/final_eval.json (the final policy on final_test_nepisode test episodes), over the
  // runs that have one.
  int final_eval_runs = 0;
  int final_eval_episodes = 0;  // the runs' episode count; -1 when they differ
  double final_eval_success_mean = 0, final_eval_success_std = 0;
  double final_eval_goals_mean = 0;
  // The builds that trained the runs (provenance.json's last entry, viz/run_provenance.h), each
  // with its number of runs, in order of first appearance; "not recorded" for runs without one.
  std::vector<std::pair<std::string, int>> builds;
};

// Groups `runs` by preset (in order of first appearance). Throws std::invalid_argument naming the
// run when it has no rows or lacks test_success_rate / test_goals_found_mean, and naming the file
// when a final_eval.json is not the JSON the trainer writes.
std::vector<PresetSummary> summarize_runs(const std::vector<RunMetrics>& runs, double threshold);

std::string summary_markdown(const std::vector<PresetSummary>& rows, double threshold);
// A number with `digits` decimals, as the summary tables print them ("0.953").
std::string decimal_text(double v, int digits);
std::string summary_json_lines(const std::vector<PresetSummary>& rows, double threshold);

}  // namespace areq
