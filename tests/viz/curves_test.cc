// Learning-curve data (viz/run_metrics.h, viz/curves.h): run folders read
// with their preset, errors naming file, line and value, and the mean / std across seeds on the
// common t_env grid against hand-computed values (fixtures in tests/data/runs/).
#include "viz/curves.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <stdexcept>

#include "test_util.h"
#include "viz/run_metrics.h"

namespace areq {
namespace {

using viz_test::contains;

const std::string kRuns = std::string(AREQ_TEST_DATA_DIR) + "/runs/";
const std::string kSeed0 = kRuns + "areq__seed0__20261213-100000";
const std::string kSeed1 = kRuns + "areq__seed1__20261213-100100";
const std::string kQmix = kRuns + "renamed__seed0__20261213-100200";
const std::string kVdn = kRuns + "vdn_rnn__seed2__20261213-100300";

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(RunMetrics, ReadsTheRowsAndThePreset) {
  const RunMetrics r = read_run(kSeed1);
  EXPECT_EQ(r.preset, "areq");
  ASSERT_EQ(r.rows.size(), 3u);
  EXPECT_EQ(r.lines, (std::vector<int>{2, 3, 4}));
  EXPECT_EQ(r.columns.size(), 25u);
  EXPECT_EQ(r.rows[1][r.column("t_env")], 10100);
  EXPECT_EQ(r.rows[2][r.column("test_success_rate")], 0.75);
  EXPECT_TRUE(std::isnan(r.rows[0][r.column("loss")]));  // empty at t_env = 0
  EXPECT_EQ(read_run(kQmix).preset, "qmix_rnn");         // config.yaml's name, not the folder's
  EXPECT_EQ(read_run(kVdn).preset, "vdn_rnn");           // no config.yaml: the folder name
  EXPECT_EQ(run_preset(kVdn + "/"), "vdn_rnn");
  EXPECT_TRUE(contains(error_of([&] { r.column("test_sucess_rate"); }),
                       "no column 'test_sucess_rate'; the columns are: t_env, episodes"));
}

TEST(RunMetrics, ReadsAnotherFileOfTheRunFolder) {
  // `areq eval --csv RUN/eval_512.csv` writes a file of metrics.csv's form next to it.
  const auto dir = viz_test::temp_dir();
  viz_test::write_text(dir / "metrics.csv", "t_env,test_success_rate\n0,0\n100,0.5\n");
  viz_test::write_text(dir / "eval_512.csv", "t_env,test_success_rate\n50,0.25\n150,0.75\n");
  const RunMetrics r = read_run(dir.string(), "eval_512.csv");
  EXPECT_EQ(r.path, (dir / "eval_512.csv").string());
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_EQ(r.rows[0], (std::vector<double>{50, 0.25}));
  EXPECT_EQ(r.rows[1], (std::vector<double>{150, 0.75}));
  EXPECT_EQ(read_run(dir.string()).rows[1], (std::vector<double>{100, 0.5}));  // the default
  // Errors name the file that was read.
  EXPECT_TRUE(contains(error_of([&] { r.column("loss"); }), "eval_512.csv: no column 'loss'"));
  EXPECT_TRUE(contains(error_of([&] { run_series(r, "test_return_mean"); }), "eval_512.csv"));
  viz_test::write_text(dir / "eval_512.csv", "t_env,test_success_rate\n50,\n");
  EXPECT_TRUE(contains(
      error_of([&] { run_series(read_run(dir.string(), "eval_512.csv"), "test_success_rate"); }),
      "eval_512.csv: no row has a value for 'test_success_rate'"));
  EXPECT_TRUE(contains(error_of([&] { read_run(dir.string(), "nope.csv"); }),
                       "cannot open '" + (dir / "nope.csv").string()));
}

TEST(RunMetrics, BadFilesNameTheFileLineAndValue) {
  const auto dir = viz_test::temp_dir();
  viz_test::write_text(dir / "metrics.csv", "t_env,x\n0,1\n100,abc\n");
  EXPECT_TRUE(contains(error_of([&] { read_run(dir.string()); }),
                       "metrics.csv:3: x = 'abc' is not a finite number"));
  viz_test::write_text(dir / "metrics.csv", "t_env,x\n0,1\n100\n");
  EXPECT_TRUE(contains(error_of([&] { read_run(dir.string()); }),
                       "metrics.csv:3: 1 fields, expected 2 as in the header"));
  viz_test::write_text(dir / "metrics.csv", "t_env,x\n100,1\n100,2\n");
  EXPECT_TRUE(contains(error_of([&] { read_run(dir.string()); }),
                       "metrics.csv:3: t_env 100 does not increase"));
  // t_env is an env-step count: a float far out of int64's range (cast to an integer by sweep
  // status) or a fraction is named, not read.
  for (const char* bad : {"1e300", "-5", "2.5"}) {
    viz_test::write_text(dir / "metrics.csv", std::string("t_env,x\n0,1\n") + bad + ",2\n");
    EXPECT_TRUE(contains(
        error_of([&] { read_run(dir.string()); }),
        std::string("metrics.csv:3: t_env = '") + bad + "', expected a whole number in [0, 2^53]"))
        << bad;
  }
  viz_test::write_text(dir / "metrics.csv", "step,x\n0,1\n");
  EXPECT_TRUE(contains(error_of([&] { read_run(dir.string()); }),
                       "metrics.csv:1: the header has no 't_env' column"));
  viz_test::write_text(dir / "metrics.csv", "");
  EXPECT_TRUE(contains(error_of([&] { read_run(dir.string()); }), "empty"));
  EXPECT_TRUE(contains(error_of([&] { read_run((dir / "nope").string()); }),
                       "does not exist or is not a folder"));
  std::filesystem::remove(dir / "metrics.csv");
  EXPECT_TRUE(contains(error_of([&] { read_run(dir.string()); }), "cannot open"));
  viz_test::write_text(dir / "metrics.csv", "t_env,x\n0,1\n");
  viz_test::write_text(dir / "config.yaml", "seed: 3\n");
  EXPECT_TRUE(
      contains(error_of([&] { read_run(dir.string()); }), "config.yaml: has no 'name' key"));
}

TEST(RunMetrics, APartlyWrittenLastRowIsSkipped) {
  const auto dir = viz_test::temp_dir();
  viz_test::write_text(dir / "metrics.csv", "t_env,x\n0,1\n100,2\n200,");  // no newline yet
  const RunMetrics r = read_run(dir.string());
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_EQ(r.rows[1][1], 2);
}

TEST(Curves, InterpolatesLinearlyBetweenEvaluations) {
  const Series s{{0, 10100, 20050}, {0, 0.5, 0.75}};
  EXPECT_DOUBLE_EQ(interpolate(s, 0), 0);
  EXPECT_DOUBLE_EQ(interpolate(s, 10100), 0.5);
  EXPECT_DOUBLE_EQ(interpolate(s, 10000), 0.5 * 10000 / 10100);
  EXPECT_DOUBLE_EQ(interpolate(s, 20000), 0.5 + 0.25 * 9900 / 9950);
  EXPECT_THROW(interpolate(s, 20051), std::logic_error);
}

TEST(Curves, MeanAndStdAcrossSeedsOnTheCommonGrid) {
  // success: seed 0 (0, 0) (10000, 0.25) (20000, 0.5); seed 1 (0, 0) (10100, 0.5) (20050, 0.75).
  // Common range [0, 20000]; grid = union of the t_env inside it = 0, 10000, 10100, 20000.
  // Seed 0 at the grid: 0, 0.25, 0.25 + 0.25 * 100/10000 = 0.2525, 0.5.
  // Seed 1 at the grid: 0, 0.5 * 10000/10100, 0.5, 0.5 + 0.25 * 9900/9950.
  // With two runs, mean = (a + b) / 2 and the population std = |a - b| / 2.
  const std::vector<RunMetrics> runs = {read_run(kSeed0), read_run(kSeed1), read_run(kQmix)};
  const std::vector<CurveGroup> g = group_curves(runs, "test_success_rate");
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].preset, "areq");
  EXPECT_EQ(g[0].dirs, (std::vector<std::string>{kSeed0, kSeed1}));
  ASSERT_EQ(g[0].t, (std::vector<double>{0, 10000, 10100, 20000}));
  const double a[] = {0, 0.25, 0.2525, 0.5};
  const double b[] = {0, 0.5 * 10000 / 10100, 0.5, 0.5 + 0.25 * 9900 / 9950};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(g[0].mean[i], (a[i] + b[i]) / 2, 1e-12) << i;
    EXPECT_NEAR(g[0].std[i], std::abs(a[i] - b[i]) / 2, 1e-12) << i;
  }
  EXPECT_EQ(g[1].preset, "qmix_rnn");
  EXPECT_EQ(g[1].t, (std::vector<double>{0, 10050}));
  EXPECT_EQ(g[1].mean, (std::vector<double>{0, 0.125}));
  EXPECT_EQ(g[1].std, (std::vector<double>{0, 0}));  // one run

  // goals found: three-run population std against numpy-style arithmetic.
  const CurveGroup three =
      aggregate("x", {Series{{0, 10}, {1, 1}}, Series{{0, 10}, {2, 2}}, Series{{0, 10}, {6, 6}}});
  EXPECT_DOUBLE_EQ(three.mean[0], 3.0);
  EXPECT_DOUBLE_EQ(three.std[0], std::sqrt((4.0 + 1.0 + 9.0) / 3.0));
}

TEST(Curves, RunsWithoutTheMetricOrWithoutOverlapAreErrors) {
  const auto dir = viz_test::temp_dir();
  viz_test::write_text(dir / "metrics.csv", "t_env,test_success_rate,loss\n0,0,\n100,0.5,\n");
  const std::vector<RunMetrics> runs = {read_run(dir.string())};
  EXPECT_TRUE(contains(error_of([&] { group_curves(runs, "loss"); }),
                       "metrics.csv: no row has a value for 'loss'"));
  EXPECT_TRUE(contains(error_of([&] {
                         aggregate("p", {Series{{0, 10}, {1, 1}}, Series{{20, 30}, {1, 1}}});
                       }),
                       "the runs of 'p' share no t_env range"));
}

}  // namespace
}  // namespace areq
