// The test binaries' scratch folders (common/test_main.cc): each process has its own under
// TMPDIR, its children see it, and it is removed after a passing run and kept after a failing one.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "common/files.h"

namespace fs = std::filesystem;

namespace {

// Runs this test binary again on `filter`, with TMPDIR = `parent` and no inherited scratch
// folder, its output into `log`; returns the exit status.
int rerun_self(const std::string& filter, const fs::path& parent, const fs::path& log,
               const std::string& extra_env = "") {
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  const std::string command = "env -u AREQ_TEST_SCRATCH TMPDIR='" + parent.string() + "' " +
                              extra_env + " '" + self + "' --gtest_filter='" + filter + "' >'" +
                              log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST(TestScratch, TempFilesGoToAFolderOfThisProcessAlone) {
  const char* tmpdir = std::getenv("TMPDIR");
  ASSERT_NE(tmpdir, nullptr);
  const fs::path scratch = tmpdir;
  EXPECT_EQ(scratch.filename().string().rfind("areq-test-", 0), 0u) << scratch;
  EXPECT_TRUE(fs::is_directory(scratch));
  EXPECT_EQ(::testing::TempDir(), scratch.string() + "/");
  EXPECT_EQ(fs::temp_directory_path(), scratch);
  // A program the test starts writes there too.
  const fs::path out = scratch / "child.txt";
  ASSERT_EQ(std::system(("sh -c 'echo \"$TMPDIR\"' > '" + out.string() + "'").c_str()), 0);
  EXPECT_EQ(areq::test::read_text(out), scratch.string() + "\n");
}

TEST(TestScratch, APassingRunRemovesItsFolderAndAFailingOneKeepsIt) {
  const fs::path parent = areq::test::fresh_test_dir("areq_scratch_parent_");
  const fs::path logs = areq::test::fresh_test_dir("areq_scratch_logs_");

  ASSERT_EQ(
      rerun_self("TestScratch.TempFilesGoToAFolderOfThisProcessAlone", parent, logs / "pass.log"),
      0)
      << areq::test::read_text(logs / "pass.log");
  EXPECT_TRUE(fs::is_empty(parent))
      << "a passing run left " << fs::directory_iterator(parent)->path();

  ASSERT_EQ(rerun_self("TestScratchHelper.FailsWhenAsked", parent, logs / "fail.log",
                       "AREQ_TEST_SCRATCH_FAIL=1"),
            1);
  const std::string log = areq::test::read_text(logs / "fail.log");
  std::vector<fs::path> kept;
  for (const auto& entry : fs::directory_iterator(parent)) kept.push_back(entry.path());
  ASSERT_EQ(kept.size(), 1u) << log;
  EXPECT_TRUE(fs::exists(kept[0] / "left_by_the_failing_test.txt"));
  EXPECT_NE(log.find("scratch folder kept for inspection: " + kept[0].string()), std::string::npos)
      << log;
}

// The failing run of the test above: passes unless its parent sets AREQ_TEST_SCRATCH_FAIL.
TEST(TestScratchHelper, FailsWhenAsked) {
  if (std::getenv("AREQ_TEST_SCRATCH_FAIL") == nullptr) return;
  areq::test::write_text(fs::temp_directory_path() / "left_by_the_failing_test.txt", "x");
  FAIL() << "failing on purpose";
}
