// Learning curves drawn by gnuplot (see gnuplot_curves.h).
#include "viz/gnuplot_curves.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "env/strings.h"
#include "viz/subprocess.h"

namespace areq {

namespace fs = std::filesystem;

const std::vector<std::string>& default_curve_metrics() {
  static const std::vector<std::string> metrics = {"test_goals_found_mean", "test_success_rate"};
  return metrics;
}

Reference parse_reference(const std::string& text, const std::string& default_metric) {
  const std::string form = "expected LABEL=VALUE or METRIC:LABEL=VALUE, e.g. planner=0.97";
  const size_t eq = text.rfind('=');
  if (eq == std::string::npos)
    throw std::invalid_argument("reference '" + text + "' has no '=': " + form);
  Reference r;
  std::string head = text.substr(0, eq);
  const size_t colon = head.find(':');
  r.metric = default_metric;
  if (colon != std::string::npos) {
    r.metric = head.substr(0, colon);
    head = head.substr(colon + 1);
  }
  r.label = head;
  const std::string value = text.substr(eq + 1);
  char* stop = nullptr;
  errno = 0;
  r.value = std::strtod(value.c_str(), &stop);
  if (value.empty() || *stop != '\0' || errno == ERANGE || !std::isfinite(r.value))
    throw std::invalid_argument("reference '" + text + "': value '" + value +
                                "' is not a number: " + form);
  if (r.label.empty() || r.metric.empty())
    throw std::invalid_argument("reference '" + text + "' has an empty label or metric: " + form);
  return r;
}

namespace {

// Panel title, y-axis label and y range of the metrics that have one.
struct MetricStyle {
  std::string title, ylabel, yrange;
};

MetricStyle metric_style(const std::string& m) {
  if (m == "test_goals_found_mean") return {"Test goals found (mean)", "goals found", "[0:*]"};
  if (m == "test_success_rate") return {"Test success rate", "success rate", "[-0.02:1.02]"};
  if (m == "test_return_mean") return {"Test return (mean)", "return", ""};
  if (m == "test_ep_length_mean") return {"Test episode length (mean)", "steps", "[0:*]"};
  if (m == "test_collisions_mean") return {"Test collisions (mean)", "collisions", "[0:*]"};
  return {m, m, ""};
}

const char* const kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
constexpr int kNumColours = 10;

// A gnuplot single-quoted string: the one kind gnuplot does not run `backquoted` text in as a
// shell command (it does inside double quotes), so a run name, label or title from a file cannot
// execute anything. A quote is doubled; a newline, which a single-quoted string cannot hold,
// becomes a space.
std::string quote(const std::string& s) {
  std::string out = "'";
  for (char ch : s) {
    if (ch == '\'') out += '\'';
    out += ch == '\n' || ch == '\r' ? ' ' : ch;
  }
  return out + "'";
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

// Writes `text` to `path`; throws naming the path.
void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc | std::ios::binary);
  out << text;
  out.flush();
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
}

std::string tail(const std::string& s, size_t n) {
  return s.size() <= n ? s : "..." + s.substr(s.size() - n);
}

// The legend's entries of a panel, in order: a line per group, then the references.
std::vector<std::string> legend_titles(const CurvePanel& p) {
  std::vector<std::string> titles;
  for (const CurveGroup& g : p.groups)
    titles.push_back(g.preset + " (" + std::to_string(g.dirs.size()) +
                     (g.dirs.size() == 1 ? " run)" : " runs)"));
  for (const Reference& r : p.references) titles.push_back(r.label + " = " + num(r.value));
  return titles;
}

// How many legend entries fit side by side in a 560-px panel (1 to 3): an entry is its title
// (about 6 px per character in DejaVu Sans 10) plus the line sample and spacing (about 70 px).
size_t legend_columns(const CurvePanel& p) {
  size_t widest = 0;
  for (const std::string& t : legend_titles(p)) widest = std::max(widest, t.size());
  const size_t entry_px = 6 * widest + 70;
  return std::clamp<size_t>(540 / entry_px, 1, 3);
}

}  // namespace

std::string curves_data(const std::vector<CurvePanel>& panels) {
  std::ostringstream out;
  out << "# areq learning curves: one block per (panel, preset); gnuplot `index` counts blocks.\n"
      << "# Columns: t_env, mean across the runs, population std across the runs.\n";
  int block = 0;
  for (const CurvePanel& p : panels)
    for (const CurveGroup& g : p.groups) {
      if (block > 0) out << "\n\n";
      out << "# index " << block++ << ": " << p.metric << ", " << g.preset << ", " << g.dirs.size()
          << " run(s): " << join(g.dirs) << "\n";
      out << "# t_env mean std\n";
      for (size_t i = 0; i < g.t.size(); ++i)
        out << num(g.t[i]) << " " << num(g.mean[i]) << " " << num(g.std[i]) << "\n";
    }
  return out.str();
}

std::string curves_script(const std::vector<CurvePanel>& panels, const std::string& format,
                          const std::string& image_name, const std::string& data_name,
                          const std::string& title) {
  // The legend goes below each panel, up to three entries a row, fewer when the entries are
  // too wide for three to fit in a panel; every panel gets the same bottom margin so that the
  // panels line up, and the figure grows with the legend.
  size_t key_cols = 3;
  for (const CurvePanel& p : panels) key_cols = std::min(key_cols, legend_columns(p));
  size_t key_rows = 1;
  for (const CurvePanel& p : panels)
    key_rows = std::max(key_rows, (legend_titles(p).size() + key_cols - 1) / key_cols);
  const int width = 560 * static_cast<int>(panels.size()) + 40;
  const int height = 420 + 20 * static_cast<int>(key_rows);
  std::ostringstream s;
  s << "# areq learning curves (docs/viewer.md), written by `areq plot`. To re-style, edit and\n"
    << "# run `gnuplot " << fs::path(image_name).stem().string() << ".gp` in this folder, or\n"
    << "# gnuplot -e 'outfile=\"other." << format << "\"' " << fs::path(image_name).stem().string()
    << ".gp\n"
    << "if (!exists(\"outfile\")) outfile = " << quote(image_name) << "\n"
    << "if (!exists(\"datafile\")) datafile = " << quote(data_name) << "\n";
  if (format == "png")
    s << "set terminal pngcairo size " << width << "," << height
      << " noenhanced font \"DejaVu Sans,10\"\n";
  else
    s << "set terminal svg size " << width << "," << height
      << " dynamic noenhanced font \"DejaVu Sans,10\" background \"#ffffff\"\n";
  s << "set output outfile\n"
    << "set grid lc rgb \"#dddddd\"\n"
    << "set key below maxcols " << key_cols << "\n"
    << "set bmargin " << num(4 + static_cast<double>(key_rows)) << "\n"
    << "set format x \"%.1s%c\"\n"
    << "set autoscale xfix\n"  // the x axis ends at the last evaluation
    << "set xlabel \"t_env (env steps)\"\n"
    << "set style fill transparent solid 0.2 noborder\n";
  s << "set multiplot layout 1," << panels.size();
  if (!title.empty()) s << " title " << quote(title);
  s << "\n";
  int block = 0;
  for (const CurvePanel& p : panels) {
    const MetricStyle style = metric_style(p.metric);
    s << "\n# " << p.metric << "\n"
      << "set title " << quote(style.title) << "\n"
      << "set ylabel " << quote(style.ylabel) << "\n";
    if (style.yrange.empty())
      s << "set autoscale y\n";
    else
      s << "set yrange " << style.yrange << "\n";
    const std::vector<std::string> titles = legend_titles(p);
    std::vector<std::string> items;
    for (size_t k = 0; k < p.groups.size(); ++k, ++block) {
      const std::string colour = quote(kColours[k % kNumColours]);
      const int dash = 1 + static_cast<int>(k / kNumColours);
      const std::string index = "datafile index " + std::to_string(block);
      items.push_back(index + " using 1:($2-$3):($2+$3) with filledcurves lc rgb " + colour +
                      " notitle");
      items.push_back(index + " using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt " +
                      std::to_string(dash) + " lc rgb " + colour + " title " + quote(titles[k]));
    }
    for (size_t k = 0; k < p.references.size(); ++k) {
      const Reference& r = p.references[k];
      items.push_back(num(r.value) + " with lines lw 1.5 dt " + std::to_string(2 + k % 4) +
                      " lc rgb \"#333333\" title " + quote(titles[p.groups.size() + k]));
    }
    s << "plot " << join(items, ", \\\n     ") << "\n";
  }
  s << "unset multiplot\nset output\n";
  return s.str();
}

std::pair<std::string, std::string> parse_label(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw std::invalid_argument("label '" + text + "': expected PRESET=TEXT, e.g. areq_wo_re=QMIX");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

CurvesFiles write_curves(const CurvesOptions& o) {
  if (o.run_dirs.empty()) throw std::invalid_argument("no run folders to plot");
  if (o.metrics.empty()) throw std::invalid_argument("no metrics to plot");
  const fs::path out(o.out);
  const std::string ext = out.extension().string();
  if (ext != ".png" && ext != ".svg")
    throw std::invalid_argument("output '" + o.out + "': expected a .png or .svg file name");
  const std::string format = ext.substr(1);

  std::vector<RunMetrics> runs;
  for (const std::string& dir : o.run_dirs) runs.push_back(read_run(dir, o.metrics_file));
  if (!o.groups.empty()) {
    if (o.groups.size() != runs.size())
      throw std::invalid_argument("curve groups: " + std::to_string(o.groups.size()) +
                                  " names for " + std::to_string(runs.size()) + " runs");
    for (size_t i = 0; i < runs.size(); ++i)
      if (!o.groups[i].empty()) runs[i].preset = o.groups[i];
  }
  std::vector<CurvePanel> panels;
  for (const std::string& m : o.metrics) {
    for (const CurvePanel& p : panels)
      if (p.metric == m) throw std::invalid_argument("metric '" + m + "' is given twice");
    panels.push_back(CurvePanel{m, group_curves(runs, m), {}});
  }
  for (const auto& [preset, label] : o.labels) {
    bool found = false;
    for (CurvePanel& p : panels)
      for (CurveGroup& g : p.groups)
        if (g.preset == preset) g.preset = label, found = true;
    if (!found)
      throw std::invalid_argument("label for preset '" + preset + "', which none of the runs has");
  }
  for (const Reference& r : o.references) {
    bool placed = false;
    for (CurvePanel& p : panels)
      if (p.metric == r.metric) {
        p.references.push_back(r);
        placed = true;
      }
    if (!placed)
      throw std::invalid_argument("reference '" + r.label + "' is for metric '" + r.metric +
                                  "', which is not plotted (plotted: " + join(o.metrics) + ")");
  }

  fs::path dir = out.parent_path();
  if (!dir.empty() && !fs::is_directory(dir))
    throw std::invalid_argument("output folder '" + dir.string() + "' does not exist");
  CurvesFiles files;
  files.image = out.string();
  files.script = (dir / (out.stem().string() + ".gp")).string();
  files.data = (dir / (out.stem().string() + ".dat")).string();
  const std::string suffix = ".tmp" + std::to_string(getpid());
  const std::string image_tmp = files.image + suffix, script_tmp = files.script + suffix,
                    data_tmp = files.data + suffix;
  auto cleanup = [&] {
    for (const std::string& p : {image_tmp, script_tmp, data_tmp}) std::remove(p.c_str());
  };
  try {
    write_file(data_tmp, curves_data(panels));
    write_file(script_tmp, curves_script(panels, format, out.filename().string(),
                                         fs::path(files.data).filename().string(), o.title));
    const std::string defs = "outfile=" + quote(image_tmp) + "; datafile=" + quote(data_tmp);
    ProcessResult r;
    try {
      r = run_process({o.gnuplot, "-e", defs, script_tmp});
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(std::string(e.what()) +
                               " (plots need gnuplot: apt-get install gnuplot-nox, or run "
                               "scripts/setup.sh)");
    }
    if (r.exit_code != 0)
      throw std::runtime_error("gnuplot failed (exit " + std::to_string(r.exit_code) + ") on '" +
                               script_tmp + "':\n" + tail(r.output, 2000));
    std::error_code ec;
    if (!fs::exists(image_tmp) || fs::file_size(image_tmp, ec) == 0)
      throw std::runtime_error("gnuplot wrote no image to '" + image_tmp + "':\n" +
                               tail(r.output, 2000));
    fs::rename(data_tmp, files.data);
    fs::rename(script_tmp, files.script);
    fs::rename(image_tmp, files.image);
  } catch (...) {
    cleanup();
    throw;
  }
  return files;
}

CurvesFiles refresh_run_curves(const std::string& run_dir) {
  CurvesOptions o;
  o.run_dirs = {run_dir};
  o.out = (fs::path(run_dir) / "curves.png").string();
  return write_curves(o);
}

}  // namespace areq
