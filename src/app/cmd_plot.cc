// `areq plot`: learning curves of run folders (viz/gnuplot_curves.h).
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/commands.h"
#include "viz/gnuplot_curves.h"

namespace areq {

namespace {

struct PlotArgs {
  CurvesOptions curves;
  std::vector<std::string> metrics;
  std::vector<std::string> references;
  std::vector<std::string> labels;
};

int run_plot(PlotArgs& a) {
  if (!a.metrics.empty()) a.curves.metrics = a.metrics;
  for (const std::string& r : a.references)
    a.curves.references.push_back(parse_reference(r, "test_success_rate"));
  for (const std::string& l : a.labels) a.curves.labels.push_back(parse_label(l));
  const CurvesFiles files = write_curves(a.curves);
  std::cout << "wrote " << files.image << " (gnuplot script " << files.script << ", data "
            << files.data << ")\n";
  return 0;
}

}  // namespace

Command add_plot_command(CLI::App& app) {
  auto a = std::make_shared<PlotArgs>();
  CLI::App* sub = app.add_subcommand(
      "plot", "Learning curves of run folders: mean and ±1 std across seeds, per preset");
  sub->add_option("runs", a->curves.run_dirs, "Run folders (results/<preset>__seed<k>__<stamp>)")
      ->required();
  sub->add_option("-o,--out", a->curves.out, "Output image, .png or .svg")->capture_default_str();
  sub->add_option("--metric", a->metrics,
                  "metrics.csv column, one panel each (repeatable; default "
                  "test_goals_found_mean and test_success_rate)");
  sub->add_option("--metrics-file", a->curves.metrics_file,
                  "File read in each run folder: metrics.csv (the training log) or a CSV that "
                  "`areq eval --csv` wrote there (the same columns, more test episodes)")
      ->capture_default_str();
  sub->add_option("--reference", a->references,
                  "Horizontal line LABEL=VALUE on the test_success_rate panel, or "
                  "METRIC:LABEL=VALUE (repeatable)");
  sub->add_option("--label", a->labels,
                  "Legend text of a preset: PRESET=TEXT, e.g. areq_wo_re=QMIX (repeatable)");
  sub->add_option("--title", a->curves.title, "Figure title");
  sub->add_option("--gnuplot", a->curves.gnuplot, "gnuplot program to run")->capture_default_str();
  return [a] { return run_plot(*a); };
}

}  // namespace areq
