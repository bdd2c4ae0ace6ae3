// Learning-curve aggregation (see curves.h).
#include "viz/curves.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace areq {

Series run_series(const RunMetrics& run, const std::string& metric) {
  const size_t t_col = run.column("t_env"), m_col = run.column(metric);
  Series s;
  for (const auto& row : run.rows) {
    if (std::isnan(row[m_col])) continue;
    s.t.push_back(row[t_col]);
    s.y.push_back(row[m_col]);
  }
  if (s.t.empty())
    throw std::invalid_argument(run.path + ": no row has a value for '" + metric + "'");
  return s;
}

double interpolate(const Series& s, double t) {
  if (s.t.empty() || t < s.t.front() || t > s.t.back())
    throw std::logic_error("interpolate: t_env " + std::to_string(t) + " is outside the series");
  const size_t hi = static_cast<size_t>(std::lower_bound(s.t.begin(), s.t.end(), t) - s.t.begin());
  if (s.t[hi] == t) return s.y[hi];
  const size_t lo = hi - 1;
  const double w = (t - s.t[lo]) / (s.t[hi] - s.t[lo]);
  return s.y[lo] + w * (s.y[hi] - s.y[lo]);
}

CurveGroup aggregate(const std::string& preset, const std::vector<Series>& series) {
  if (series.empty()) throw std::logic_error("aggregate: no series for '" + preset + "'");
  double lo = series[0].t.front(), hi = series[0].t.back();
  for (const Series& s : series) {
    lo = std::max(lo, s.t.front());
    hi = std::min(hi, s.t.back());
  }
  CurveGroup g;
  g.preset = preset;
  if (lo > hi)
    throw std::invalid_argument("the runs of '" + preset +
                                "' share no t_env range (one ends before another starts)");
  for (const Series& s : series)
    for (double t : s.t)
      if (t >= lo && t <= hi) g.t.push_back(t);
  std::sort(g.t.begin(), g.t.end());
  g.t.erase(std::unique(g.t.begin(), g.t.end()), g.t.end());
  std::vector<double> values(series.size());
  for (double t : g.t) {
    for (size_t i = 0; i < series.size(); ++i) values[i] = interpolate(series[i], t);
    double mean = 0, std = 0;
    mean_and_std(values, mean, std);
    g.mean.push_back(mean);
    g.std.push_back(std);
  }
  return g;
}

void mean_and_std(const std::vector<double>& values, double& mean, double& std) {
  const double n = static_cast<double>(values.size());
  double sum = 0.0;
  for (double v : values) sum += v;
  mean = sum / n;
  double sq = 0.0;
  for (double v : values) sq += (v - mean) * (v - mean);
  std = std::sqrt(sq / n);
}

std::vector<CurveGroup> group_curves(const std::vector<RunMetrics>& runs,
                                     const std::string& metric) {
  std::vector<std::string> presets;
  for (const RunMetrics& r : runs)
    if (std::find(presets.begin(), presets.end(), r.preset) == presets.end())
      presets.push_back(r.preset);
  std::vector<CurveGroup> out;
  for (const std::string& p : presets) {
    std::vector<Series> series;
    std::vector<std::string> dirs;
    for (const RunMetrics& r : runs)
      if (r.preset == p) {
        series.push_back(run_series(r, metric));
        dirs.push_back(r.dir);
      }
    CurveGroup g = aggregate(p, series);
    g.dirs = dirs;
    out.push_back(std::move(g));
  }
  return out;
}

}  // namespace areq
