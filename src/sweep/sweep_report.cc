// Figures and summary.md of a sweep's finished runs (see sweep_report.h).
#include "sweep/sweep_report.h"
#include "common/file_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/scenario_loader.h"
#include "sweep/claims.h"
#include "sweep/run_folder.h"
#include "viz/gnuplot_curves.h"
#include "viz/run_metrics.h"
#include "viz/run_summary.h"

namespace areq {

namespace fs = std::filesystem;

namespace {

std::string preset_name(const SweepRun& run) {
  return is_config_path(run.preset) ? fs::path(run.preset).stem().string() : run.preset;
}

std::string with_scale(std::string title, const std::string& scale) {
  const std::string key = "{scale}";
  for (size_t at = title.find(key); at != std::string::npos; at = title.find(key))
    title.replace(at, key.size(), scale);
  return title;
}

// The row and curve of each run: its name without the seed, i.e. the preset, plus the grid
// point when the sweep has a grid (areq_hints__env.size-16__seed1 -> areq_hints__env.size-16).
std::vector<std::string> run_groups(const std::vector<std::string>& run_dirs) {
  std::vector<std::string> groups;
  for (const std::string& d : run_dirs) groups.push_back(run_name_without_seed(d));
  return groups;
}

// The values of `group` for a claim: its runs in the sweep and, of the finished ones, the test
// success at the claim's point.
// With `last` > 1, each run's value is its mean over the `last` evaluations up to there.
GroupValues group_values(const SweepFile& sweep, const std::vector<RunMetrics>& finished,
                         const std::string& group, int64_t at_t_env, int last = 1) {
  GroupValues g;
  g.group = group;
  for (const SweepRun& r : sweep.runs) g.expected_runs += run_name_without_seed(r.name) == group;
  for (const RunMetrics& run : finished) {
    if (run.preset != group) continue;
    ++g.finished_runs;
    const double value =
        last > 1 ? mean_success_before(run, at_t_env, last) : success_at(run, at_t_env);
    if (std::isnan(value)) continue;
    g.values.push_back(value);
  }
  return g;
}

// A grid sweep's summary as a table of grid points (rows) by presets (columns), each cell the
// final test success, mean ± std over the finished runs (population std, as summary.md), e.g.
// map_size.yaml's size × observation table. Empty when the sweep has no grid.
std::string grid_table_markdown(const SweepFile& sweep, const std::vector<PresetSummary>& rows) {
  std::vector<std::string> presets, points;
  auto add_once = [](std::vector<std::string>& list, const std::string& x) {
    if (std::find(list.begin(), list.end(), x) == list.end()) list.push_back(x);
  };
  for (const SweepRun& r : sweep.runs) {
    const std::string group = run_name_without_seed(r.name), preset = preset_name(r);
    if (group.size() <= preset.size() + 2) continue;  // no grid point
    add_once(presets, preset);
    add_once(points, group.substr(preset.size() + 2));
  }
  if (points.empty()) return "";
  std::ostringstream md;
  md << "\n## Final test success by grid point\n\n| grid point |";
  for (const std::string& p : presets) md << " " << p << " |";
  md << "\n| --- |";
  for (size_t i = 0; i < presets.size(); ++i) md << " --- |";
  md << "\n";
  for (const std::string& point : points) {
    md << "| " << point << " |";
    for (const std::string& preset : presets) {
      const std::string group = preset + "__" + point;
      std::string cell = "—";
      for (const PresetSummary& row : rows) {
        if (row.preset != group) continue;
        cell = decimal_text(row.success_mean, 3) +
               (row.runs > 1 ? " ± " + decimal_text(row.success_std, 3) : "") + " (" +
               std::to_string(row.runs) + (row.runs == 1 ? " run)" : " runs)");
      }
      md << " " << cell << " |";
    }
    md << "\n";
  }
  return md.str();
}

}  // namespace

std::vector<std::string> finished_runs(const std::string& sweep_dir, const SweepFile& sweep,
                                       const std::vector<std::string>& presets) {
  std::vector<std::string> dirs;
  // Grouped by the listed preset order, as the figure's legend lists them.
  std::vector<std::string> order = presets;
  if (order.empty())
    for (const SweepRun& r : sweep.runs) {
      bool seen = false;
      for (const std::string& p : order) seen |= p == preset_name(r);
      if (!seen) order.push_back(preset_name(r));
    }
  for (const std::string& p : order)
    for (const SweepRun& r : sweep.runs) {
      const std::string dir = run_dir_of(sweep_dir, r.name);
      if (preset_name(r) == p && run_complete(dir, sweep.eval_episodes)) dirs.push_back(dir);
    }
  return dirs;
}

int write_report(const std::string& sweep_dir, std::ostream& out, const std::string& gnuplot) {
  const SweepFile sweep = read_sweep_json(sweep_dir);
  const std::vector<std::string> all = finished_runs(sweep_dir, sweep, {});
  if (all.empty()) {
    out << "report: no finished run in " << sweep_dir << "; nothing drawn" << std::endl;
    return 1;
  }
  // A sweep without figures of its own (presets and seeds from the command line): one figure of
  // every preset.
  std::vector<SweepFigure> figures = sweep.figures;
  if (figures.empty()) figures.push_back({"curves.png", sweep.name, {}, {}});
  for (const SweepFigure& f : figures) {
    CurvesOptions curves;
    curves.run_dirs = finished_runs(sweep_dir, sweep, f.presets);  // all presets when none
    if (curves.run_dirs.empty()) continue;
    curves.out = (fs::path(sweep_dir) / f.file).string();
    curves.title = with_scale(f.title, sweep.scale);
    curves.gnuplot = gnuplot;
    if (sweep.eval_episodes > 0) curves.metrics_file = eval_file_name(sweep.eval_episodes);
    curves.groups = run_groups(curves.run_dirs);
    for (const auto& [preset, text] : f.labels) {
      bool present = false;
      for (const std::string& g : curves.groups) present |= g == preset;
      if (present) curves.labels.emplace_back(preset, text);
    }
    write_curves(curves);
    out << "figure: " << curves.out << std::endl;
  }
  std::vector<RunMetrics> runs;
  for (const std::string& d : all) {
    runs.push_back(sweep.eval_episodes > 0 ? read_run(d, eval_file_name(sweep.eval_episodes))
                                           : read_run(d));
    runs.back().preset = run_name_without_seed(d);
  }
  const std::vector<PresetSummary> rows = summarize_runs(runs, 0.9);
  const std::string table = summary_markdown(rows, 0.9) + grid_table_markdown(sweep, rows);
  const fs::path path = fs::path(sweep_dir) / "summary.md";
  write_file_atomically(path.string(), table);
  out << "summary: " << path.string() << "\n" << table << std::flush;
  if (sweep.claims.empty()) return 0;
  std::vector<ClaimReport> results;
  for (const SweepClaim& claim : sweep.claims) {
    int64_t at_t_env = 0;  // same_steps: where the claim's preset's runs end
    if (claim.same_steps)
      for (const SweepRun& r : sweep.runs)
        if (run_name_without_seed(r.name) == claim.preset) at_t_env = std::max(at_t_env, r.t_max);
    ClaimReport report;
    for (int last : {1, 3}) {
      std::vector<GroupValues> groups = {group_values(sweep, runs, claim.preset, at_t_env, last)};
      for (const std::string& other : claim.than)
        groups.push_back(group_values(sweep, runs, other, at_t_env, last));
      (last == 1 ? report.final_values : report.last_three) = check_claim(claim, groups, at_t_env);
    }
    results.push_back(report);
  }
  const std::string measure =
      sweep.eval_episodes > 0
          ? "test success on " + std::to_string(sweep.eval_episodes) + " episodes (" +
                eval_file_name(sweep.eval_episodes) + ")"
          : std::string("test success of the runs' own evaluations (metrics.csv)");
  const std::string claims = claims_markdown(results, measure);
  const fs::path claims_path = fs::path(sweep_dir) / "claims.md";
  write_file_atomically(claims_path.string(), claims);
  out << "claims: " << claims_path.string() << "\n";
  for (size_t i = 0; i < results.size(); ++i)
    out << "  " << i + 1 << ". " << verdict_text(results[i].final_values.verdict) << ": "
        << results[i].final_values.claim.claim
        << " (last three evaluations: " << verdict_text(results[i].last_three.verdict) << ")\n";
  out << std::flush;
  return 0;
}

}  // namespace areq
