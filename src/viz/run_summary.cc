// Per-preset summary of run folders (see run_summary.h).
#include "viz/run_summary.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "viz/curves.h"

namespace areq {

namespace {

struct RunFinal {
  double t_env = 0, success = 0, goals = 0, first_reach = -1, wall = -1;
};

RunFinal final_values(const RunMetrics& run, double threshold) {
  if (run.rows.empty()) throw std::invalid_argument("run '" + run.dir + "' has no evaluations");
  const size_t t = run.column("t_env"), s = run.column("test_success_rate");
  const size_t g = run.column("test_goals_found_mean");
  RunFinal f;
  const std::vector<double>& last = run.rows.back();
  f.t_env = last[t], f.success = last[s], f.goals = last[g];
  if (std::isnan(f.success) || std::isnan(f.goals))
    throw std::invalid_argument("run '" + run.dir + "': the last row has no test metrics");
  for (const std::vector<double>& row : run.rows)
    if (!std::isnan(row[s]) && row[s] >= threshold) {
      f.first_reach = row[t];
      break;
    }
  for (size_t c = 0; c < run.columns.size(); ++c)
    if (run.columns[c] == "wall_time_s" && !std::isnan(last[c])) f.wall = last[c];
  return f;
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

}  // namespace

std::vector<PresetSummary> summarize_runs(const std::vector<RunMetrics>& runs, double threshold) {
  std::vector<std::string> order;
  std::vector<std::vector<RunFinal>> finals;
  for (const RunMetrics& run : runs) {
    size_t k = 0;
    while (k < order.size() && order[k] != run.preset) ++k;
    if (k == order.size()) order.push_back(run.preset), finals.emplace_back();
    finals[k].push_back(final_values(run, threshold));
  }
  std::vector<PresetSummary> out;
  for (size_t k = 0; k < order.size(); ++k) {
    PresetSummary p;
    p.preset = order[k];
    p.runs = static_cast<int>(finals[k].size());
    std::vector<double> success, goals, reach, t_env, wall;
    for (const RunFinal& f : finals[k]) {
      success.push_back(f.success), goals.push_back(f.goals), t_env.push_back(f.t_env);
      if (f.first_reach >= 0) reach.push_back(f.first_reach);
      if (f.wall >= 0) wall.push_back(f.wall);
    }
    double unused = 0;
    mean_and_std(success, p.success_mean, p.success_std);
    mean_and_std(goals, p.goals_mean, p.goals_std);
    mean_and_std(t_env, p.final_t_env_mean, unused);
    p.reached = static_cast<int>(reach.size());
    if (!reach.empty()) mean_and_std(reach, p.first_reach_mean, unused);
    if (wall.size() == finals[k].size()) mean_and_std(wall, p.wall_time_mean_s, unused);
    out.push_back(p);
  }
  return out;
}

std::string summary_markdown(const std::vector<PresetSummary>& rows, double threshold) {
  std::ostringstream s;
  const std::string th = fixed(threshold, 2);
  s << "| preset | runs | final t_env | test success (final) | goals found (final) | "
    << "runs reaching " << th << " | env steps to first " << th << " (mean) | wall time (mean) |\n"
    << "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const PresetSummary& p : rows) {
    s << "| " << p.preset << " | " << p.runs << " | " << fixed(p.final_t_env_mean, 0) << " | "
      << fixed(p.success_mean, 3) << " ± " << fixed(p.success_std, 3) << " | "
      << fixed(p.goals_mean, 2) << " ± " << fixed(p.goals_std, 2) << " | " << p.reached << "/"
      << p.runs << " | " << (p.reached > 0 ? fixed(p.first_reach_mean, 0) : std::string("—"))
      << " | "
      << (p.wall_time_mean_s >= 0 ? fixed(p.wall_time_mean_s / 60.0, 1) + " min" : std::string("—"))
      << " |\n";
  }
  return s.str();
}

std::string summary_json_lines(const std::vector<PresetSummary>& rows, double threshold) {
  std::ostringstream s;
  for (const PresetSummary& p : rows) {
    nlohmann::json j = {{"preset", p.preset},
                        {"runs", p.runs},
                        {"final_t_env_mean", p.final_t_env_mean},
                        {"test_success_rate_mean", p.success_mean},
                        {"test_success_rate_std", p.success_std},
                        {"test_goals_found_mean", p.goals_mean},
                        {"test_goals_found_std", p.goals_std},
                        {"threshold", threshold},
                        {"runs_reaching_threshold", p.reached},
                        {"wall_time_s_mean", nullptr},
                        {"t_env_first_reach_mean", nullptr}};
    if (p.reached > 0) j["t_env_first_reach_mean"] = p.first_reach_mean;
    if (p.wall_time_mean_s >= 0) j["wall_time_s_mean"] = p.wall_time_mean_s;
    s << j.dump() << "\n";
  }
  return s.str();
}

}  // namespace areq
