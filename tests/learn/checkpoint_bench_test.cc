// `areq bench checkpoint` (src/bench/checkpoint_bench.cc; docs/training.md "Checkpoint sizes"):
// the networks it measures are saved as a training run saves them, with Adam's two moments per
// parameter in the optimizer file; it takes away what it wrote. Expected size from the parameter
// count: online + target networks + two moments = 4 float32 copies of every parameter, plus the
// files' own overhead.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "bench/checkpoint_bench.h"
#include "common/files.h"
#include "config/run_config.h"
#include "learn/q_learner.h"
#include "run/trainer.h"

namespace areq {
namespace {

int64_t parameter_count(const RunConfig& config) {
  QLearner learner(config, make_spec(config.env), torch::kCPU, config.seed);
  int64_t n = 0;
  for (const auto& p : learner.agent()->parameters()) n += p.numel();
  for (const auto& p : learner.mixer()->parameters()) n += p.numel();
  return n;
}

TEST(CheckpointBench, NetworksIncludeTheOptimizersMoments) {
  CheckpointBenchOptions opt;
  opt.config = "areq";
  opt.scenario = "small";
  opt.episodes = {4, 8};
  opt.dir = ::testing::TempDir() + "checkpoint_bench_test";
  std::filesystem::remove_all(opt.dir);
  std::ostringstream out;
  ASSERT_EQ(run_checkpoint_bench(opt, out), 0);

  ConfigRequest request;
  request.preset = "areq";
  request.scenario = "small";
  const double float_copies = 4.0 * 4.0 * double(parameter_count(load_run_config(request)));
  std::istringstream lines(out.str());
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    const double bytes = j.at("networks_bytes").get<double>();
    EXPECT_GE(bytes, float_copies) << line;
    EXPECT_LE(bytes, 1.1 * float_copies + 256 * 1024) << line;
    EXPECT_GE(j.at("episodes").get<int>(), opt.episodes[n]) << line;
    EXPECT_GT(j.at("buffer_bytes").get<double>(), 0) << line;
    ++n;
  }
  EXPECT_EQ(n, 2);
  // The bench made the folder and takes it away again with its files.
  EXPECT_FALSE(std::filesystem::exists(opt.dir)) << opt.dir;
}

TEST(CheckpointBench, AFolderItDidNotMakeStaysWithWhatElseIsInIt) {
  CheckpointBenchOptions opt;
  opt.config = "areq";
  opt.scenario = "small";
  opt.episodes = {4};
  opt.dir = ::testing::TempDir() + "checkpoint_bench_given";
  std::filesystem::remove_all(opt.dir);
  std::filesystem::create_directories(opt.dir);
  test::write_text(std::filesystem::path(opt.dir) / "mine.txt", "kept");
  std::ostringstream out;
  ASSERT_EQ(run_checkpoint_bench(opt, out), 0);
  std::vector<std::string> left;
  for (const auto& entry : std::filesystem::directory_iterator(opt.dir))
    left.push_back(entry.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"mine.txt"});
}

}  // namespace
}  // namespace areq
