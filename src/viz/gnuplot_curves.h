// `areq plot` and the trainer's curves.png (DESIGN §5): learning curves of
// test metrics against t_env, one panel per metric, runs grouped by preset with the mean line
// and a shaded ±1 std band across seeds (viz/curves.h), optional horizontal reference lines
// (e.g. a planner's success rate), a legend and axis labels. gnuplot draws the figure (PNG via
// pngcairo, SVG via svg), run as a subprocess on a script and a data file written next to the
// image so that a user can re-style it: OUT.png -> OUT.gp + OUT.dat. Every file is written to a
// temporary name and renamed when gnuplot has succeeded.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "viz/curves.h"

namespace areq {

// A horizontal line at `value` on the panel of `metric`, titled "label = value".
struct Reference {
  std::string metric;
  std::string label;
  double value = 0.0;
};

// Parses "label=value" (drawn on `default_metric`'s panel) or "metric:label=value". Throws
// std::invalid_argument naming the text and the expected form.
Reference parse_reference(const std::string& text, const std::string& default_metric);

// The metrics plotted when none are given: the paper's two panels.
const std::vector<std::string>& default_curve_metrics();

// Parses "preset=label" (how the legend names a preset). Throws std::invalid_argument naming the
// text and the expected form.
std::pair<std::string, std::string> parse_label(const std::string& text);

struct CurvesOptions {
  std::vector<std::string> run_dirs;
  std::string metrics_file = "metrics.csv";  // read from each run folder (or `eval --csv`'s file)
  std::vector<std::pair<std::string, std::string>> labels;  // preset -> legend text
  // The curve each run belongs to, by position in run_dirs; empty: its preset. A sweep with a
  // grid names a curve per preset and grid point (e.g. areq_hints__env.size-16).
  std::vector<std::string> groups;
  std::vector<std::string> metrics = default_curve_metrics();
  std::string out = "curves.png";  // .png or .svg
  std::vector<Reference> references;
  std::string title;                // figure title; empty for none
  std::string gnuplot = "gnuplot";  // the program to run
};

struct CurvePanel {
  std::string metric;
  std::vector<CurveGroup> groups;
  std::vector<Reference> references;
};

// The data file: one block per (panel, group), in that order, "t_env mean std" rows, blocks
// separated by two blank lines (gnuplot's `index`), each block headed by comments naming the
// panel, the preset and its runs.
std::string curves_data(const std::vector<CurvePanel>& panels);
// The gnuplot script: reads `datafile` and writes `outfile` (both gnuplot variables, defaulting
// to `data_name` and `image_name` relative to the working directory); `format` "png" or "svg".
std::string curves_script(const std::vector<CurvePanel>& panels, const std::string& format,
                          const std::string& image_name, const std::string& data_name,
                          const std::string& title);

struct CurvesFiles {
  std::string image, script, data;
};

// Reads the runs, aggregates, writes OUT.dat and OUT.gp, runs gnuplot, and renames the three
// into place. Throws std::invalid_argument on bad input (naming the run, file, metric or
// reference) and std::runtime_error when gnuplot is missing or fails (with its output).
CurvesFiles write_curves(const CurvesOptions& options);

// The trainer's hook: RUN_DIR/curves.png (+ curves.gp, curves.dat) from RUN_DIR/metrics.csv with
// the default metrics.
CurvesFiles refresh_run_curves(const std::string& run_dir);

}  // namespace areq
