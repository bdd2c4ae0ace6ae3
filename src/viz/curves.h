// Learning-curve aggregation for `areq plot`: one metric of several runs,
// grouped by preset, as a mean line and a ±1 std band across the seeds of each preset.
//
// Alignment: runs of one preset evaluate at slightly different t_env (an evaluation follows the
// round that crosses the test interval, and episodes end at different steps), so the runs are
// put on one grid: the union of their t_env values inside the range every run covers
// [max of the first t_env, min of the last t_env], each run interpolated linearly between its
// own evaluations. A run that went further than the others is cut at the shortest run's end.
// The std is the population std (divide by the number of runs, numpy's default), 0 for one run.
#pragma once

#include <string>
#include <vector>

#include "viz/run_metrics.h"

namespace areq {

// One run's metric: t_env increasing, rows with an empty value left out.
struct Series {
  std::vector<double> t, y;
};

struct CurveGroup {
  std::string preset;
  std::vector<std::string> dirs;  // the runs, in the order given
  std::vector<double> t, mean, std;
};

// Throws std::invalid_argument naming the run and metric when the run has no value for it.
Series run_series(const RunMetrics& run, const std::string& metric);
// Mean and population std (divide by the count) of a non-empty list; std 0 for one value.
void mean_and_std(const std::vector<double>& values, double& mean, double& std);
// Linear interpolation inside [t.front(), t.back()]; throws std::logic_error outside it.
double interpolate(const Series& s, double t);
// Mean and std across `series` on the common grid (see above).
CurveGroup aggregate(const std::string& preset, const std::vector<Series>& series);
// Groups `runs` by preset (in order of first appearance) and aggregates `metric` per group.
std::vector<CurveGroup> group_curves(const std::vector<RunMetrics>& runs,
                                     const std::string& metric);

}  // namespace areq
