// Per-preset summary of run folders (viz/run_summary.h) on the hand-made runs in
// tests/data/runs, against values worked out by hand from their metrics.csv files.
#include "viz/run_summary.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "test_util.h"

namespace areq {
namespace {

const std::string kRuns = std::string(AREQ_TEST_DATA_DIR) + "/runs/";

std::vector<RunMetrics> three_runs() {
  return {read_run(kRuns + "areq__seed0__20261213-100000"),
          read_run(kRuns + "renamed__seed0__20261213-100200"),
          read_run(kRuns + "areq__seed1__20261213-100100")};
}

TEST(RunSummary, MeansStdsAndFirstReachPerPreset) {
  // areq: final rows (t 20000, success 0.5, goals 4, wall 50) and (20050, 0.75, 5, 50.125);
  // success >= 0.5 first at t 20000 (seed 0) and 10100 (seed 1).
  // qmix_rnn: one run, final (10050, 0.125, 1, 25.125), never reaches 0.5.
  const std::vector<PresetSummary> s = summarize_runs(three_runs(), 0.5);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].preset, "areq");
  EXPECT_EQ(s[0].runs, 2);
  EXPECT_DOUBLE_EQ(s[0].final_t_env_mean, 20025.0);
  EXPECT_DOUBLE_EQ(s[0].success_mean, 0.625);
  EXPECT_DOUBLE_EQ(s[0].success_std, 0.125);
  EXPECT_DOUBLE_EQ(s[0].goals_mean, 4.5);
  EXPECT_DOUBLE_EQ(s[0].goals_std, 0.5);
  EXPECT_EQ(s[0].reached, 2);
  EXPECT_DOUBLE_EQ(s[0].first_reach_mean, 15050.0);
  EXPECT_DOUBLE_EQ(s[0].wall_time_mean_s, 50.0625);
  // Wall time at the first reach: 50 (seed 0, t 20000) and 25.25 (seed 1, t 10100).
  EXPECT_DOUBLE_EQ(s[0].wall_to_reach_mean_s, (50 + 25.25) / 2);
  EXPECT_DOUBLE_EQ(s[1].wall_to_reach_mean_s, -1.0);
  EXPECT_EQ(s[1].preset, "qmix_rnn");
  EXPECT_EQ(s[1].runs, 1);
  EXPECT_DOUBLE_EQ(s[1].success_std, 0.0);
  EXPECT_EQ(s[1].reached, 0);
  EXPECT_DOUBLE_EQ(s[1].first_reach_mean, -1.0);
  // final_eval.json: only areq seed 1 has one (512 episodes, success 0.6875, goals 4.5).
  EXPECT_EQ(s[0].final_eval_runs, 1);
  EXPECT_EQ(s[0].final_eval_episodes, 512);
  EXPECT_DOUBLE_EQ(s[0].final_eval_success_mean, 0.6875);
  EXPECT_DOUBLE_EQ(s[0].final_eval_success_std, 0.0);
  EXPECT_DOUBLE_EQ(s[0].final_eval_goals_mean, 4.5);
  EXPECT_EQ(s[1].final_eval_runs, 0);

  // A higher threshold: only seed 1 of areq gets there (0.75 at 20050).
  const std::vector<PresetSummary> high = summarize_runs(three_runs(), 0.7);
  EXPECT_EQ(high[0].reached, 1);
  EXPECT_DOUBLE_EQ(high[0].first_reach_mean, 20050.0);
}

TEST(RunSummary, MarkdownAndJsonRows) {
  const std::vector<PresetSummary> s = summarize_runs(three_runs(), 0.5);
  const std::string md = summary_markdown(s, 0.5);
  EXPECT_NE(md.find("| areq | 2 | 20025 | 0.625 ± 0.125 | 4.50 ± 0.50 | 2/2 | 15050 | 0.6 min | "
                    "0.8 min | 0.688 ± 0.000 (512 episodes, 1 of 2 runs) |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| qmix_rnn | 1 | 10050 | 0.125 ± 0.000 | 1.00 ± 0.00 | 0/1 | — | — | 0.4 min "
                    "| — |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| wall time to first 0.50 (mean) | wall time (mean) |"), std::string::npos)
      << md;
  const std::string json = summary_json_lines(s, 0.5);
  EXPECT_NE(json.find("\"t_env_first_reach_mean\":null"), std::string::npos) << json;
  EXPECT_NE(json.find("\"test_success_rate_mean\":0.625"), std::string::npos) << json;
  EXPECT_NE(json.find("\"final_eval_success_rate_mean\":0.6875"), std::string::npos) << json;
  EXPECT_NE(json.find("\"final_eval_success_rate_mean\":null"), std::string::npos) << json;
  EXPECT_NE(json.find("\"wall_time_s_to_first_reach_mean\":37.625"), std::string::npos) << json;
}

TEST(RunSummary, EvalFileWithoutWallTimesTakesThemFromTheRunsMetrics) {
  // An `eval --csv` file has no wall_time_s: the wall times come from the run's metrics.csv
  // (last row 50; first row at or after the file's first reach, t 15000 -> the row at 20000).
  const std::filesystem::path dir = viz_test::temp_dir();
  std::filesystem::copy(kRuns + "areq__seed0__20261213-100000/metrics.csv", dir / "metrics.csv");
  std::ofstream(dir / "eval_512.csv") << "t_env,test_goals_found_mean,test_success_rate\n"
                                      << "5000,1,0.1\n15000,3,0.6\n20000,4,0.55\n";
  const std::vector<PresetSummary> s =
      summarize_runs({read_run(dir.string(), "eval_512.csv")}, 0.5);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_DOUBLE_EQ(s[0].success_mean, 0.55);
  EXPECT_DOUBLE_EQ(s[0].first_reach_mean, 15000.0);
  EXPECT_DOUBLE_EQ(s[0].wall_time_mean_s, 50.0);
  EXPECT_DOUBLE_EQ(s[0].wall_to_reach_mean_s, 50.0);
  // Without a metrics.csv beside it: no wall times.
  std::filesystem::remove(dir / "metrics.csv");
  const std::vector<PresetSummary> bare =
      summarize_runs({read_run(dir.string(), "eval_512.csv")}, 0.5);
  EXPECT_DOUBLE_EQ(bare[0].wall_time_mean_s, -1.0);
  EXPECT_DOUBLE_EQ(bare[0].wall_to_reach_mean_s, -1.0);
  std::filesystem::remove_all(dir);
}

TEST(RunSummary, MalformedFinalEvalNamesTheFile) {
  const std::filesystem::path dir = viz_test::temp_dir();
  std::filesystem::copy(kRuns + "areq__seed0__20261213-100000/metrics.csv", dir / "metrics.csv");
  std::ofstream(dir / "final_eval.json") << "{\"episodes\": 512}\n";
  try {
    summarize_runs({read_run(dir.string())}, 0.9);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("final_eval.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("test_success_rate"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(RunSummary, RunWithoutEvaluationsIsAnError) {
  RunMetrics empty = read_run(kRuns + "areq__seed0__20261213-100000");
  empty.rows.clear();
  try {
    summarize_runs({empty}, 0.9);
    FAIL() << "a run without rows was summarized";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("areq__seed0__20261213-100000"), std::string::npos);
  }
}

}  // namespace
}  // namespace areq
