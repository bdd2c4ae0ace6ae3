// `areq summary`: per-preset final results of run folders (viz/run_summary.h), as the Markdown
// table docs/results.md carries or as JSON lines.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/commands.h"
#include "viz/run_summary.h"

namespace areq {

namespace {

struct SummaryArgs {
  std::vector<std::string> runs;
  double threshold = 0.9;
  std::string format = "md";
  std::string metrics_file = "metrics.csv";
};

int run_summary(const SummaryArgs& a) {
  std::vector<RunMetrics> runs;
  for (const std::string& dir : a.runs) runs.push_back(read_run(dir, a.metrics_file));
  const std::vector<PresetSummary> rows = summarize_runs(runs, a.threshold);
  std::cout << (a.format == "json" ? summary_json_lines(rows, a.threshold)
                                   : summary_markdown(rows, a.threshold));
  return 0;
}

}  // namespace

Command add_summary_command(CLI::App& app) {
  auto a = std::make_shared<SummaryArgs>();
  CLI::App* sub = app.add_subcommand(
      "summary",
      "Per-preset final test success and goals (mean ± std over seeds), steps to a "
      "success threshold, wall time");
  sub->add_option("runs", a->runs, "Run folders")->required();
  sub->add_option("--threshold", a->threshold, "Success rate whose first reach is reported")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--metrics-file", a->metrics_file,
                  "File read in each run folder: metrics.csv or a CSV that `areq eval --csv` "
                  "wrote there (e.g. eval_512.csv: the threshold's first reach on 512 episodes)")
      ->capture_default_str();
  sub->add_option("--format", a->format, "md (a Markdown table) or json (one line per preset)")
      ->capture_default_str()
      ->check(CLI::IsMember({"md", "json"}));
  return [a] { return run_summary(*a); };
}

}  // namespace areq
