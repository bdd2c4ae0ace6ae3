// The main() of every GoogleTest binary under tests/: each test process works in a scratch
// folder of its own, ${TMPDIR:-/tmp}/areq-test-XXXXXX, named through TMPDIR and TEST_TMPDIR so
// that ::testing::TempDir(), std::filesystem::temp_directory_path() and every program a test
// starts write there. Two test runs at once (two builds, two checkouts, ctest -j) never share a
// file, and a run leaves nothing behind: the folder is removed when every test of the process
// passed, and kept (its path printed) when one failed.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace {

// The scratch folder a process inherited from its parent test process (a death test's child
// re-executing the binary), which it uses as it is and leaves to the parent to remove.
constexpr const char* kInheritedScratch = "AREQ_TEST_SCRATCH";

// Creates the scratch folder and points the environment at it; returns its path, or "" when
// the folder was inherited (or could not be made: then the tests use the usual temp folder).
std::string enter_scratch_folder() {
  if (const char* inherited = std::getenv(kInheritedScratch); inherited && *inherited) return "";
  const char* tmp = std::getenv("TMPDIR");
  std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/areq-test-XXXXXX";
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  if (::mkdtemp(name.data()) == nullptr) {
    std::perror(("areq tests: cannot create a scratch folder " + pattern).c_str());
    return "";
  }
  const std::string dir = name.data();
  ::setenv("TMPDIR", dir.c_str(), 1);
  ::setenv("TEST_TMPDIR", (dir + "/").c_str(), 1);
  ::setenv(kInheritedScratch, dir.c_str(), 1);
  return dir;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string scratch = enter_scratch_folder();
  ::testing::InitGoogleTest(&argc, argv);
  const int rc = RUN_ALL_TESTS();
  if (!scratch.empty()) {
    if (rc == 0) {
      std::error_code ignored;
      std::filesystem::remove_all(scratch, ignored);
    } else {
      std::fprintf(stderr, "areq tests: scratch folder kept for inspection: %s\n", scratch.c_str());
    }
  }
  return rc;
}
