// `areq sweep archive` (sweep/sweep_archive.h): which runs and files an archive holds, that it
// is a sweep folder whose runs count as complete, that re-archiving adds newly finished runs, and
// the errors for a folder without sweep.json and for an archive into the sweep folder itself.
#include "sweep/sweep_archive.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "common/files.h"
#include "env/scenario.h"
#include "sweep/run_folder.h"
#include "sweep/sweep_store.h"

namespace areq {
namespace {

namespace fs = std::filesystem;

struct ArchiveFixture : ::testing::Test {
  fs::path root, sweep_dir, dest;
  SweepFile sweep;
  void SetUp() override {
    root = test::fresh_test_dir("areq_sweep_archive_");
    sweep_dir = root / "sweep";
    dest = root / "archive";
    fs::create_directories(sweep_dir);
    sweep.name = "fig";
    sweep.scale = "paper";
    sweep.eval_episodes = 512;
    for (const char* name : {"areq__seed0", "areq__seed1", "qplex__seed0"}) {
      SweepRun r;
      r.name = name;
      r.preset = std::string(name).substr(0, std::string(name).find("__"));
      r.seed = name[std::string(name).size() - 1] - '0';
      r.overrides = {"t_max=800"};
      r.t_max = 800;
      sweep.runs.push_back(r);
    }
    write_sweep_json(sweep_dir.string(), sweep);
  }
  void TearDown() override { fs::remove_all(root); }
  // A trained run folder: the files an archive keeps, a checkpoint and a replay; `done` adds
  // DONE, `evaluated` eval_512.csv.
  void make_run(const std::string& name, bool done, bool evaluated) {
    const fs::path d = sweep_dir / name;
    fs::create_directories(d / "checkpoints" / "800");
    fs::create_directories(d / "replays");
    test::write_text(d / "config.yaml", "name: " + name + "\n");
    test::write_text(d / "metrics.csv", "t_env,test_success_rate\n800,0.5\n");
    test::write_text(d / "final_eval.json", "{\"success_rate\": 0.5}\n");
    test::write_text(d / kAttemptsFile, "{\"exit\": 0}\n");
    test::write_text(d / "checkpoints" / "800" / "trainer_state.json", "{}\n");
    test::write_text(d / "checkpoints" / "800" / "buffer.bin", std::string(4096, 'b'));
    test::write_text(d / "replays" / "test_0.json", "{}\n");
    if (done) test::write_text(d / kDoneMarker, "t_env 800\n");
    if (evaluated) test::write_text(d / "eval_512.csv", "t_env,test_success_rate\n800,0.52\n");
  }
};

TEST_F(ArchiveFixture, ItHoldsTheReportsFilesOfCompleteRunsOnly) {
  make_run("areq__seed0", true, true);
  make_run("areq__seed1", true, false);  // trained, evaluation pending: not complete
  make_run("qplex__seed0", false, false);
  const ArchiveResult r = archive_sweep(sweep_dir.string(), dest.string());
  EXPECT_EQ(r.archived, std::vector<std::string>({"areq__seed0"}));
  EXPECT_EQ(r.incomplete, std::vector<std::string>({"areq__seed1", "qplex__seed0"}));

  const fs::path a = dest / "areq__seed0";
  for (const char* f : {"config.yaml", "metrics.csv", "final_eval.json", "sweep_attempts.jsonl",
                        "eval_512.csv", "DONE"})
    EXPECT_EQ(test::read_text(a / f), test::read_text(sweep_dir / "areq__seed0" / f)) << f;
  EXPECT_FALSE(fs::exists(a / "checkpoints"));
  EXPECT_FALSE(fs::exists(a / "replays"));
  EXPECT_FALSE(fs::exists(dest / "areq__seed1"));
  EXPECT_FALSE(fs::exists(dest / "qplex__seed0"));
  size_t entries = 0;
  for (const auto& e : fs::directory_iterator(a)) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 6u);  // no .tmp left behind

  // The archive is a sweep folder: the same runs, and its run complete.
  const SweepFile archived = read_sweep_json(dest.string());
  ASSERT_EQ(archived.runs.size(), 3u);
  EXPECT_EQ(archived.eval_episodes, 512);
  EXPECT_TRUE(run_complete(a.string(), 512));
  EXPECT_EQ(classify_run((dest / "qplex__seed0").string(), "h", process_alive, 512).phase,
            RunPhase::kWaiting);
}

TEST_F(ArchiveFixture, ArchivingAgainAddsTheRunsFinishedSince) {
  make_run("areq__seed0", true, true);
  make_run("areq__seed1", true, false);
  archive_sweep(sweep_dir.string(), dest.string());
  test::write_text(sweep_dir / "areq__seed1" / "eval_512.csv",
                   "t_env,test_success_rate\n800,0.7\n");
  test::write_text(sweep_dir / "areq__seed0" / "eval_512.csv",
                   "t_env,test_success_rate\n800,0.6\n");
  const ArchiveResult r = archive_sweep(sweep_dir.string(), dest.string());
  EXPECT_EQ(r.archived, std::vector<std::string>({"areq__seed0", "areq__seed1"}));
  EXPECT_EQ(test::read_text(dest / "areq__seed1" / "eval_512.csv"),
            "t_env,test_success_rate\n800,0.7\n");
  EXPECT_EQ(test::read_text(dest / "areq__seed0" / "eval_512.csv"),
            "t_env,test_success_rate\n800,0.6\n");
}

TEST_F(ArchiveFixture, ARunWithOtherSettingsInTheArchiveIsAnError) {
  make_run("areq__seed0", true, true);
  archive_sweep(sweep_dir.string(), dest.string());
  sweep.runs[0].overrides = {"t_max=900"};
  sweep.runs[0].t_max = 900;
  write_sweep_json(sweep_dir.string(), sweep);
  try {
    archive_sweep(sweep_dir.string(), dest.string());
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("already has a run areq__seed0 with other settings"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(ArchiveFixture, BadFoldersAreErrorsNamingThem) {
  try {
    archive_sweep(sweep_dir.string(), sweep_dir.string());
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("is the sweep folder itself"), std::string::npos)
        << e.what();
  }
  const fs::path empty = root / "empty";
  fs::create_directories(empty);
  try {
    archive_sweep(empty.string(), dest.string());
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find((empty / "sweep.json").string()), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dest));
}

}  // namespace
}  // namespace areq
