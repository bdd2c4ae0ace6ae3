// Per-preset summary of run folders (see run_summary.h).
#include "viz/run_summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "common/json_integer.h"
#include "viz/curves.h"
#include "viz/run_provenance.h"

namespace areq {

namespace {

struct RunFinal {
  double t_env = 0, success = 0, goals = 0, first_reach = -1, wall = -1, wall_to_reach = -1;
  int eval_episodes = 0;  // final_eval.json (0: none)
  double eval_success = 0, eval_goals = 0;
  std::string build;  // the build of provenance.json's last entry ("" without one)
};

void read_final_eval(const std::string& dir, RunFinal& f) {
  const std::filesystem::path path = std::filesystem::path(dir) / "final_eval.json";
  if (!std::filesystem::exists(path)) return;
  try {
    std::ifstream in(path);
    const nlohmann::json j = nlohmann::json::parse(in);
    f.eval_episodes = json_integer<int>(j.at("episodes"), "episodes", 0);
    f.eval_success = j.at("test_success_rate").get<double>();
    f.eval_goals = j.at("test_goals_found_mean").get<double>();
  } catch (const std::exception& e) {  // nlohmann's errors and json_integer's
    throw std::invalid_argument(path.string() +
                                ": not a final evaluation (expected episodes, test_success_rate, "
                                "test_goals_found_mean): " +
                                e.what());
  }
}

// The run's wall time at its end and at the first row at or after f.first_reach, from the
// file's wall_time_s column; a file without one (`eval --csv`'s eval_N.csv) takes both from the
// run's own metrics.csv, which logs every log_interval env steps.
void read_wall_times(const RunMetrics& run, RunFinal& f) {
  RunMetrics own;
  const RunMetrics* timed = &run;
  if (!run.has_column("wall_time_s")) {
    if (run.dir.empty() || !std::filesystem::exists(std::filesystem::path(run.dir) / "metrics.csv"))
      return;
    own = read_run(run.dir);
    if (!own.has_column("wall_time_s") || own.rows.empty()) return;
    timed = &own;
  }
  const size_t t = timed->column("t_env"), w = timed->column("wall_time_s");
  if (!std::isnan(timed->rows.back()[w])) f.wall = timed->rows.back()[w];
  if (f.first_reach < 0) return;
  for (const std::vector<double>& row : timed->rows)
    if (row[t] >= f.first_reach && !std::isnan(row[w])) {
      f.wall_to_reach = row[w];
      return;
    }
}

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
  read_wall_times(run, f);
  read_final_eval(run.dir, f);
  if (!run.dir.empty()) {
    const std::vector<nlohmann::json> provenance = read_provenance(run.dir);
    if (!provenance.empty()) f.build = build_text(provenance.back());
  }
  return f;
}

}  // namespace

std::string decimal_text(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

namespace {

std::string minutes(double seconds) {
  return seconds >= 0 ? decimal_text(seconds / 60.0, 1) + " min" : std::string("—");
}

// "0.752 ± 0.025 (512 episodes)", with "k of n runs" when not every run has a final_eval.json.
std::string final_eval_cell(const PresetSummary& p) {
  if (p.final_eval_runs == 0) return "—";
  std::string cell = decimal_text(p.final_eval_success_mean, 3) + " ± " +
                     decimal_text(p.final_eval_success_std, 3);
  std::string notes = p.final_eval_episodes > 0
                          ? std::to_string(p.final_eval_episodes) + " episodes"
                          : std::string("episode counts differ");
  if (p.final_eval_runs < p.runs)
    notes += ", " + std::to_string(p.final_eval_runs) + " of " + std::to_string(p.runs) + " runs";
  return cell + " (" + notes + ")";
}

// "9a49ba101f Release (2), not recorded (1)": each build of the runs with its run count.
std::string builds_cell(const PresetSummary& p) {
  std::string cell;
  for (const auto& [build, count] : p.builds)
    cell += (cell.empty() ? "" : ", ") + build + " (" + std::to_string(count) + ")";
  return cell;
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
    std::vector<double> success, goals, reach, t_env, wall, wall_to_reach, eval_success, eval_goals;
    for (const RunFinal& f : finals[k]) {
      const std::string build = f.build.empty() ? "not recorded" : f.build;
      auto b = std::find_if(p.builds.begin(), p.builds.end(),
                            [&](const auto& x) { return x.first == build; });
      if (b == p.builds.end())
        p.builds.emplace_back(build, 1);
      else
        ++b->second;
      success.push_back(f.success), goals.push_back(f.goals), t_env.push_back(f.t_env);
      if (f.first_reach >= 0) reach.push_back(f.first_reach);
      if (f.wall_to_reach >= 0) wall_to_reach.push_back(f.wall_to_reach);
      if (f.wall >= 0) wall.push_back(f.wall);
      if (f.eval_episodes > 0) {
        eval_success.push_back(f.eval_success), eval_goals.push_back(f.eval_goals);
        if (p.final_eval_episodes == 0) p.final_eval_episodes = f.eval_episodes;
        if (p.final_eval_episodes != f.eval_episodes) p.final_eval_episodes = -1;
      }
    }
    double unused = 0;
    mean_and_std(success, p.success_mean, p.success_std);
    mean_and_std(goals, p.goals_mean, p.goals_std);
    mean_and_std(t_env, p.final_t_env_mean, unused);
    p.reached = static_cast<int>(reach.size());
    if (!reach.empty()) mean_and_std(reach, p.first_reach_mean, unused);
    if (wall.size() == finals[k].size()) mean_and_std(wall, p.wall_time_mean_s, unused);
    if (!reach.empty() && wall_to_reach.size() == reach.size())
      mean_and_std(wall_to_reach, p.wall_to_reach_mean_s, unused);
    p.final_eval_runs = static_cast<int>(eval_success.size());
    if (!eval_success.empty()) {
      mean_and_std(eval_success, p.final_eval_success_mean, p.final_eval_success_std);
      mean_and_std(eval_goals, p.final_eval_goals_mean, unused);
    }
    out.push_back(p);
  }
  return out;
}

std::string summary_markdown(const std::vector<PresetSummary>& rows, double threshold) {
  std::ostringstream s;
  const std::string th = decimal_text(threshold, 2);
  s << "| preset | runs | final t_env | test success (final) | goals found (final) | "
    << "runs reaching " << th << " | env steps to first " << th << " (mean) | wall time to first "
    << th << " (mean) | wall time (mean) | test success, final_eval.json | built by |\n"
    << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const PresetSummary& p : rows) {
    s << "| " << p.preset << " | " << p.runs << " | " << decimal_text(p.final_t_env_mean, 0)
      << " | " << decimal_text(p.success_mean, 3) << " ± " << decimal_text(p.success_std, 3)
      << " | " << decimal_text(p.goals_mean, 2) << " ± " << decimal_text(p.goals_std, 2) << " | "
      << p.reached << "/" << p.runs << " | "
      << (p.reached > 0 ? decimal_text(p.first_reach_mean, 0) : std::string("—")) << " | "
      << minutes(p.wall_to_reach_mean_s) << " | " << minutes(p.wall_time_mean_s) << " | "
      << final_eval_cell(p) << " | " << builds_cell(p) << " |\n";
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
                        {"wall_time_s_to_first_reach_mean", nullptr},
                        {"t_env_first_reach_mean", nullptr},
                        {"final_eval_runs", p.final_eval_runs},
                        {"builds", builds_cell(p)},
                        {"final_eval_episodes", p.final_eval_episodes},
                        {"final_eval_success_rate_mean", nullptr},
                        {"final_eval_success_rate_std", nullptr},
                        {"final_eval_goals_found_mean", nullptr}};
    if (p.final_eval_runs > 0) {
      j["final_eval_success_rate_mean"] = p.final_eval_success_mean;
      j["final_eval_success_rate_std"] = p.final_eval_success_std;
      j["final_eval_goals_found_mean"] = p.final_eval_goals_mean;
    }
    if (p.reached > 0) j["t_env_first_reach_mean"] = p.first_reach_mean;
    if (p.wall_time_mean_s >= 0) j["wall_time_s_mean"] = p.wall_time_mean_s;
    if (p.wall_to_reach_mean_s >= 0) j["wall_time_s_to_first_reach_mean"] = p.wall_to_reach_mean_s;
    s << j.dump() << "\n";
  }
  return s.str();
}

}  // namespace areq
