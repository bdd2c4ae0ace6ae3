// metrics.csv / metrics.jsonl (run/metrics_log.h): rows past a resumed checkpoint are dropped,
// and a run resumed by a version with different columns gets a consistent CSV.
#include "run/metrics_log.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "common/files.h"

namespace areq {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("areq_metrics_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(MetricsLog, ResumeDropsRowsAfterTheCheckpoint) {
  const fs::path dir = fresh_dir("resume");
  {
    MetricsLog log(dir.string(), {"t_env", "a"});
    for (double t : {0.0, 100.0, 200.0}) log.write({{"t_env", t}, {"a", t / 10}});
  }
  {
    MetricsLog log(dir.string(), {"t_env", "a"}, /*keep_until=*/100);
    log.write({{"t_env", 150.0}, {"a", 1.5}});
  }
  EXPECT_EQ(test::read_text(dir / "metrics.csv"), "t_env,a\n0,0\n100,10\n150,1.5\n");
  fs::remove_all(dir);
}

// A kill in the middle of a row leaves a cut-off last line: a resume drops it (it lies past the
// checkpoint anyway) instead of refusing the file; a damaged line before the last is named.
TEST(MetricsLog, ResumeDropsACutOffLastLineAndNamesADamagedOne) {
  const fs::path dir = fresh_dir("cut");
  {
    MetricsLog log(dir.string(), {"t_env", "a"});
    for (double t : {0.0, 100.0}) log.write({{"t_env", t}, {"a", t / 10}});
  }
  const std::string jsonl = test::read_text(dir / "metrics.jsonl");
  test::write_text(dir / "metrics.jsonl", jsonl + R"({"t_env":200,"a")");
  test::write_text(dir / "metrics.csv", test::read_text(dir / "metrics.csv") + "20");
  {
    MetricsLog log(dir.string(), {"t_env", "a"}, /*keep_until=*/100);
    log.write({{"t_env", 200.0}, {"a", 2.0}});
  }
  EXPECT_EQ(test::read_text(dir / "metrics.csv"), "t_env,a\n0,0\n100,10\n200,2\n");
  EXPECT_EQ(test::read_text(dir / "metrics.jsonl"), jsonl + R"({"a":2.0,"t_env":200.0})" + "\n");
  test::write_text(dir / "metrics.jsonl", "{broken\n" + jsonl);
  try {
    MetricsLog log(dir.string(), {"t_env", "a"}, /*keep_until=*/100);
    FAIL() << "a damaged first line was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("metrics.jsonl:1: not a metrics row"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

TEST(MetricsLog, ResumeWithNewColumnsRewritesTheCsvByName) {
  const fs::path dir = fresh_dir("columns");
  {
    MetricsLog log(dir.string(), {"t_env", "a", "b"});
    log.write({{"t_env", 0.0}, {"a", 1.0}, {"b", 2.0}});
    log.write({{"t_env", 10.0}, {"a", 3.0}, {"b", 4.0}});
  }
  {
    MetricsLog log(dir.string(), {"t_env", "a", "c", "b"}, /*keep_until=*/10);
    log.write({{"t_env", 20.0}, {"a", 5.0}, {"c", 6.0}, {"b", 7.0}});
  }
  // Old rows keep their values under the new header; the column they lack stays empty.
  EXPECT_EQ(test::read_text(dir / "metrics.csv"), "t_env,a,c,b\n0,1,,2\n10,3,,4\n20,5,6,7\n");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace areq
