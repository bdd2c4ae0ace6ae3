// `areq bench learner` end to end (bench/learner_bench.h) on the small scenario: one JSON line
// per config with the update's times beside the pymarl-style update's, the SGEMM check of the
// cores (bench/gemm_check.h) agreeing with its own readings, and the BLAS threads as they were.
#include "bench/learner_bench.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "bench/gemm_check.h"
#include "run/threads.h"

namespace areq {
namespace {

TEST(LearnerBench, OneLinePerConfigWithTheCoreCheck) {
  LearnerBenchOptions opt;
  opt.configs = {"qmix_rnn", "areq"};
  opt.scenario = "small";
  opt.iters = 2;
  opt.warmup = 1;
  opt.naive = false;
  const int threads_before = blas_threads();
  std::ostringstream out;
  ASSERT_EQ(run_learner_bench(opt, out), 0);
  EXPECT_EQ(blas_threads(), threads_before);

  std::istringstream lines(out.str());
  std::string text;
  int n = 0;
  while (std::getline(lines, text)) {
    const nlohmann::json line = nlohmann::json::parse(text);
    EXPECT_EQ(line.at("config"), opt.configs[static_cast<size_t>(n)]) << text;
    EXPECT_GT(line.at("ms_per_update").get<double>(), 0) << text;
    EXPECT_GT(line.at("pymarl_qmix_ms_per_update").get<double>(), 0) << text;
    EXPECT_NEAR(
        line.at("speedup_vs_pymarl_qmix").get<double>(),
        line.at("pymarl_qmix_ms_per_update").get<double>() / line.at("ms_per_update").get<double>(),
        1e-9)
        << text;
    GemmReadings readings;
    readings.blas_threads = line.at("blas_threads").get<int>();
    readings.gflops = line.at("gemm_gflops").get<double>();
    readings.gflops_after = line.at("gemm_gflops_after").get<double>();
    EXPECT_GT(readings.gflops, 0) << text;
    EXPECT_GT(readings.gflops_after, 0) << text;
    // The one-thread reading exists exactly when the run has more than one BLAS thread.
    EXPECT_EQ(line.contains("gemm_gflops_one_thread"), readings.blas_threads > 1) << text;
    if (line.contains("gemm_gflops_one_thread"))
      readings.one_thread_gflops = line.at("gemm_gflops_one_thread").get<double>();
    const std::string warning = gemm_readings_warning(readings);
    if (warning.empty())
      EXPECT_FALSE(line.contains("gemm_warning")) << text;
    else
      EXPECT_EQ(line.value("gemm_warning", ""), warning) << text;
    ++n;
  }
  EXPECT_EQ(n, 2);
}

}  // namespace
}  // namespace areq
