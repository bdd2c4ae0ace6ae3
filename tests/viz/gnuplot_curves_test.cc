// Learning-curve figures (viz/gnuplot_curves.h): references parsed, the data
// file and gnuplot script written as specified, and real PNG / SVG output from gnuplot, with
// clear errors when gnuplot is missing or fails and no temporary files left behind.
#include "viz/gnuplot_curves.h"

#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>

#include "test_util.h"
#include "viz/subprocess.h"

namespace areq {
namespace {

namespace fs = std::filesystem;
using viz_test::contains;

const std::string kRuns = std::string(AREQ_TEST_DATA_DIR) + "/runs/";
const std::string kSeed0 = kRuns + "areq__seed0__20261213-100000";
const std::string kSeed1 = kRuns + "areq__seed1__20261213-100100";
const std::string kQmix = kRuns + "renamed__seed0__20261213-100200";

// Width and height from a PNG's IHDR chunk; fails the test if the signature is wrong.
std::pair<uint32_t, uint32_t> png_size(const std::string& bytes) {
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  auto be32 = [&](size_t at) {
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + at);
    return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
  };
  return {be32(16), be32(20)};
}

std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().string().find(".tmp") != std::string::npos) out.push_back(e.path().string());
  return out;
}

CurvesOptions three_runs(const fs::path& out) {
  CurvesOptions o;
  o.run_dirs = {kSeed0, kSeed1, kQmix};
  o.out = out.string();
  o.references = {parse_reference("planner=0.97", "test_success_rate")};
  return o;
}

TEST(GnuplotCurves, ParsesReferences) {
  Reference r = parse_reference("planner=0.97", "test_success_rate");
  EXPECT_EQ(r.metric, "test_success_rate");
  EXPECT_EQ(r.label, "planner");
  EXPECT_EQ(r.value, 0.97);
  r = parse_reference("test_goals_found_mean:oracle A=9.5", "test_success_rate");
  EXPECT_EQ(r.metric, "test_goals_found_mean");
  EXPECT_EQ(r.label, "oracle A");
  EXPECT_EQ(r.value, 9.5);
  for (const char* bad : {"planner", "planner=", "planner=high", "=0.5", "m:=0.5"}) {
    try {
      parse_reference(bad, "test_success_rate");
      ADD_FAILURE() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_TRUE(contains(e.what(), std::string("reference '") + bad + "'"));
      EXPECT_TRUE(contains(e.what(), "expected LABEL=VALUE or METRIC:LABEL=VALUE"));
    }
  }
}

TEST(GnuplotCurves, DataFileHasOneIndexedBlockPerPanelAndPreset) {
  CurveGroup a{"areq", {"r0", "r1"}, {0, 100}, {0.5, 0.75}, {0, 0.25}};
  CurveGroup b{"qmix", {"r2"}, {0}, {0.125}, {0}};
  const std::string data = curves_data({CurvePanel{"m1", {a, b}, {}}, CurvePanel{"m2", {a}, {}}});
  EXPECT_EQ(
      data,
      "# areq learning curves: one block per (panel, preset); gnuplot `index` counts "
      "blocks.\n"
      "# Columns: t_env, mean across the runs, population std across the runs.\n"
      "# index 0: m1, areq, 2 run(s): r0, r1\n# t_env mean std\n0 0.5 0\n100 0.75 0.25\n"
      "\n\n# index 1: m1, qmix, 1 run(s): r2\n# t_env mean std\n0 0.125 0\n"
      "\n\n# index 2: m2, areq, 2 run(s): r0, r1\n# t_env mean std\n0 0.5 0\n100 0.75 0.25\n");
}

TEST(GnuplotCurves, ScriptDrawsBandsLinesLegendAndReferences) {
  CurveGroup a{"areq", {"r0", "r1"}, {0, 100}, {0.5, 0.75}, {0, 0.25}};
  CurveGroup b{"qmix_rnn", {"r2"}, {0}, {0.125}, {0}};
  Reference ref{"test_success_rate", "planner", 0.97};
  const std::string s = curves_script({CurvePanel{"test_goals_found_mean", {a, b}, {}},
                                       CurvePanel{"test_success_rate", {a}, {ref}}},
                                      "png", "curves.png", "curves.dat", "");
  EXPECT_TRUE(contains(s, "if (!exists(\"outfile\")) outfile = 'curves.png'"));
  EXPECT_TRUE(contains(s, "if (!exists(\"datafile\")) datafile = 'curves.dat'"));
  EXPECT_TRUE(contains(s, "set terminal pngcairo size 1160,440"));
  EXPECT_TRUE(contains(s, "set multiplot layout 1,2\n"));
  EXPECT_TRUE(contains(s, "set xlabel \"t_env (env steps)\""));
  EXPECT_TRUE(contains(s, "set title 'Test goals found (mean)'"));
  EXPECT_TRUE(contains(s, "set title 'Test success rate'"));
  EXPECT_TRUE(contains(s, "set ylabel 'success rate'"));
  EXPECT_TRUE(contains(s,
                       "datafile index 0 using 1:($2-$3):($2+$3) with filledcurves lc rgb "
                       "'#1f77b4' notitle"));
  EXPECT_TRUE(contains(s,
                       "datafile index 1 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc "
                       "rgb '#ff7f0e' title 'qmix_rnn (1 run)'"));
  // The success panel's areq group is block 2 and keeps areq's colour.
  EXPECT_TRUE(contains(s,
                       "datafile index 2 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc "
                       "rgb '#1f77b4' title 'areq (2 runs)'"));
  EXPECT_TRUE(contains(s, "0.97 with lines lw 1.5 dt 2 lc rgb \"#333333\" title 'planner = 0.97'"));
  EXPECT_TRUE(contains(s, "set key below maxcols 3\nset bmargin 5\n"));  // one legend row
  // Seven presets and a reference: three legend rows, so 60 px taller and a deeper margin.
  const std::string many = curves_script({CurvePanel{"m", std::vector<CurveGroup>(7, a), {ref}}},
                                         "png", "c.png", "c.dat", "");
  EXPECT_TRUE(contains(many, "set terminal pngcairo size 600,480"));
  EXPECT_TRUE(contains(many, "set bmargin 7\n"));
  // Titles too wide for three a row: 39 characters (6 px each + 70 px) fit one per row in a
  // panel, so four entries take four rows and the margin grows to match (the legend would
  // otherwise cover the axis label).
  CurveGroup wide = a;
  wide.preset = std::string(30, 'w');  // + " (2 runs)" = 39 characters
  const std::string tall = curves_script({CurvePanel{"m", std::vector<CurveGroup>(3, wide), {ref}}},
                                         "png", "c.png", "c.dat", "");
  EXPECT_TRUE(contains(tall, "set key below maxcols 1\nset bmargin 8\n"));
  EXPECT_TRUE(contains(tall, "set terminal pngcairo size 600,500"));
  wide.preset = std::string(12, 'w');  // 21 characters: 196 px, two a row
  EXPECT_TRUE(contains(curves_script({CurvePanel{"m", std::vector<CurveGroup>(3, wide), {ref}}},
                                     "png", "c.png", "c.dat", ""),
                       "set key below maxcols 2\nset bmargin 6\n"));
  EXPECT_TRUE(
      contains(curves_script({CurvePanel{"m", {a}, {}}}, "svg", "c.svg", "c.dat", "A \"B\" 'C'\nD"),
               "set multiplot layout 1,1 title 'A \"B\" ''C'' D'"));
}

TEST(GnuplotCurves, WritesAPngWithItsScriptAndData) {
  const fs::path dir = viz_test::temp_dir();
  const CurvesFiles f = write_curves(three_runs(dir / "curves.png"));
  EXPECT_EQ(f.image, (dir / "curves.png").string());
  EXPECT_EQ(f.script, (dir / "curves.gp").string());
  EXPECT_EQ(f.data, (dir / "curves.dat").string());
  const auto size = png_size(viz_test::read_text(f.image));
  EXPECT_EQ(size.first, 1160u);
  EXPECT_EQ(size.second, 440u);
  EXPECT_TRUE(leftovers(dir).empty());
  const std::string data = viz_test::read_text(f.data);
  EXPECT_TRUE(contains(data, "# index 1: test_goals_found_mean, qmix_rnn, 1 run(s)"));
  EXPECT_TRUE(contains(data, "# index 3: test_success_rate, qmix_rnn"));
  // goals found at t_env 10000: seed 0 has 2, seed 1 interpolates 1.5 + 1.5 * 10000/10100.
  const double b = 1.5 + 1.5 * 10000 / 10100.0;
  char row[128];
  std::snprintf(row, sizeof(row), "\n10000 %.10g %.10g\n", (2 + b) / 2, (b - 2) / 2);
  EXPECT_TRUE(contains(data, row));

  // The script re-runs by hand in its folder (how a user re-styles the figure).
  const ProcessResult again = run_process(
      {"sh", "-c", "cd '" + dir.string() + "' && gnuplot -e 'outfile=\"again.png\"' curves.gp"});
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(png_size(viz_test::read_text(dir / "again.png")).first, 1160u);
}

TEST(GnuplotCurves, WritesAnSvgWithTheLegendLabels) {
  const fs::path dir = viz_test::temp_dir();
  CurvesOptions o = three_runs(dir / "fig.svg");
  o.metrics = {"test_goals_found_mean", "test_success_rate", "test_return_mean"};
  o.title = "GAP default";
  write_curves(o);
  const std::string svg = viz_test::read_text(dir / "fig.svg");
  EXPECT_TRUE(contains(svg, "<svg"));
  for (const char* label :
       {"areq (2 runs)", "qmix_rnn (1 run)", "planner = 0.97", "Test success rate",
        "Test return (mean)", "GAP default", "t_env (env steps)"})
    EXPECT_TRUE(contains(svg, label)) << label;
  EXPECT_TRUE(fs::exists(dir / "fig.gp"));
  EXPECT_TRUE(contains(viz_test::read_text(dir / "fig.gp"), "set terminal svg size 1720,440"));
}

TEST(GnuplotCurves, BackquotesInTitlesAndLabelsAreTextNotCommands) {
  // gnuplot runs `backquoted` text as a shell command inside double-quoted strings; a run name,
  // a label or a title comes from files and the command line, so it must be drawn, not run.
  const fs::path dir = viz_test::temp_dir();
  const fs::path marker = dir / "ran";
  CurvesOptions o = three_runs(dir / "fig.svg");
  o.title = "it's `touch " + marker.string() + "`";
  o.labels = {parse_label("qmix_rnn=`touch " + marker.string() + "`")};
  write_curves(o);
  EXPECT_FALSE(fs::exists(marker));
  const std::string svg = viz_test::read_text(dir / "fig.svg");
  EXPECT_TRUE(contains(svg, "`touch ")) << "the title is drawn as written";
}

TEST(GnuplotCurves, LabelsRenameAPresetInTheLegend) {
  const fs::path dir = viz_test::temp_dir();
  CurvesOptions o = three_runs(dir / "fig.svg");
  o.labels = {parse_label("qmix_rnn=QMIX (paper)")};
  write_curves(o);
  const std::string svg = viz_test::read_text(dir / "fig.svg");
  EXPECT_TRUE(contains(svg, "QMIX (paper) (1 run)"));
  EXPECT_FALSE(contains(svg, "qmix_rnn (1 run)"));
  EXPECT_TRUE(contains(svg, "areq (2 runs)"));
  o.labels = {parse_label("qplex=QPLEX")};
  try {
    write_curves(o);
    FAIL() << "a label for a preset no run has was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "'qplex'")) << e.what();
  }
  for (const char* bad : {"qmix", "=QMIX", "qmix="})
    EXPECT_THROW(parse_label(bad), std::invalid_argument) << bad;
}

TEST(GnuplotCurves, GroupsSplitOnePresetIntoCurves) {
  // A sweep's grid: the two areq seeds drawn as two curves (as two grid points would be), the
  // third run by its preset.
  const fs::path dir = viz_test::temp_dir();
  CurvesOptions o = three_runs(dir / "fig.svg");
  o.groups = {"areq__env.size-12", "areq__env.size-16", ""};
  const std::string data = viz_test::read_text(write_curves(o).data);
  EXPECT_TRUE(contains(data, "test_goals_found_mean, areq__env.size-12, 1 run(s)")) << data;
  EXPECT_TRUE(contains(data, "test_goals_found_mean, areq__env.size-16, 1 run(s)")) << data;
  EXPECT_TRUE(contains(data, "test_goals_found_mean, qmix_rnn, 1 run(s)")) << data;
  EXPECT_FALSE(contains(data, ", areq, ")) << data;
  o.groups = {"one"};
  try {
    write_curves(o);
    FAIL() << "one group name for three runs was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "1 names for 3 runs")) << e.what();
  }
}

TEST(GnuplotCurves, GnuplotMissingOrFailingIsAClearErrorAndLeavesNoFiles) {
  const fs::path dir = viz_test::temp_dir();
  CurvesOptions o = three_runs(dir / "curves.png");
  auto error = [&] {
    try {
      write_curves(o);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  o.gnuplot = "/nonexistent/gnuplot";
  std::string msg = error();
  EXPECT_TRUE(contains(msg, "cannot run '/nonexistent/gnuplot': No such file or directory"));
  EXPECT_TRUE(contains(msg, "gnuplot-nox"));
  o.gnuplot = "false";  // exits 1
  EXPECT_TRUE(contains(error(), "gnuplot failed (exit 1)"));
  o.gnuplot = "true";  // exits 0 without drawing
  EXPECT_TRUE(contains(error(), "gnuplot wrote no image"));
  EXPECT_TRUE(fs::is_empty(dir)) << leftovers(dir).size();
}

TEST(GnuplotCurves, BadRequestsNameTheProblem) {
  const fs::path dir = viz_test::temp_dir();
  auto error = [](const CurvesOptions& o) {
    try {
      write_curves(o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CurvesOptions o = three_runs(dir / "curves.pdf");
  EXPECT_TRUE(contains(error(o), "expected a .png or .svg file name"));
  o = three_runs(dir / "curves.png");
  o.metrics = {"test_goals_found_mean"};
  EXPECT_TRUE(contains(error(o),
                       "reference 'planner' is for metric 'test_success_rate', which "
                       "is not plotted"));
  o = three_runs(dir / "curves.png");
  o.metrics = {"test_sucess_rate"};
  o.references.clear();
  EXPECT_TRUE(contains(error(o), "no column 'test_sucess_rate'"));
  o = three_runs(dir / "missing" / "curves.png");
  EXPECT_TRUE(contains(error(o), "output folder"));
  o = three_runs(dir / "curves.png");
  o.run_dirs.push_back((dir / "not_a_run").string());
  EXPECT_TRUE(contains(error(o), "not_a_run' does not exist"));
}

TEST(GnuplotCurves, RefreshRunCurvesDrawsIntoTheRunFolder) {
  const fs::path run = viz_test::temp_dir() / "areq__seed0__20261213-100000";
  fs::create_directories(run);
  for (const char* f : {"config.yaml", "metrics.csv"}) fs::copy_file(fs::path(kSeed0) / f, run / f);
  refresh_run_curves(run.string());
  EXPECT_EQ(png_size(viz_test::read_text(run / "curves.png")).first, 1160u);
  EXPECT_TRUE(contains(viz_test::read_text(run / "curves.dat"), "areq, 1 run(s)"));

  // After the first evaluation the run has one row (t_env = 0): still a figure.
  const std::string csv = viz_test::read_text(run / "metrics.csv");
  const size_t second_newline = csv.find('\n', csv.find('\n') + 1);
  viz_test::write_text(run / "metrics.csv", csv.substr(0, second_newline + 1));
  fs::remove(run / "curves.png");
  refresh_run_curves(run.string());
  EXPECT_EQ(png_size(viz_test::read_text(run / "curves.png")).first, 1160u);
  const std::string one = viz_test::read_text(run / "curves.dat");
  EXPECT_TRUE(contains(one, "# t_env mean std\n0 0.5 0\n\n\n# index 1"));  // goals found
  EXPECT_EQ(one.substr(one.size() - 23), "# t_env mean std\n0 0 0\n");     // success rate
}

}  // namespace
}  // namespace areq
