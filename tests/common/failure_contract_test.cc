// The failure contract's building blocks (common/; DESIGN §8): durable writes that replace a
// file whole or fail with an IoError naming it (a full disk is /dev/full, which fails every
// write with ENOSPC), exit codes per exception type, one-line messages, stop signals.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <string>

#include "common/errors.h"
#include "common/file_io.h"
#include "common/files.h"
#include "common/stop_signal.h"
#include "env/scenario.h"

namespace areq {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("areq_failure_contract_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(DurableWrite, ReplacesTheFileWholeAndLeavesNoTemporary) {
  const fs::path dir = fresh_dir("replace");
  const std::string path = (dir / "state.json").string();
  write_file_atomically(path, "first");
  write_file_atomically(path, "second, longer");
  EXPECT_EQ(test::read_text(path), "second, longer");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  EXPECT_EQ(read_file(path), "second, longer");
  fs::remove_all(dir);
}

TEST(DurableWrite, AFullDiskIsAnIoErrorNamingTheFile) {
  try {
    write_file_synced("/dev/full", std::string(1 << 16, 'x'));
    FAIL() << "a write to /dev/full succeeded";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write '/dev/full': No space left on device");
  }
  EXPECT_TRUE(fs::exists("/dev/full"));  // a device is never unlinked
}

TEST(DurableWrite, AnUnwritableFolderIsAnIoErrorAndTheOldFileStays) {
  const fs::path dir = fresh_dir("missing");
  const std::string path = (dir / "no_such_folder" / "x.json").string();
  try {
    write_file_atomically(path, "text");
    FAIL() << "wrote into a missing folder";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), "cannot create '" + path + ".tmp': No such file or directory");
  }
  try {
    read_file(path);
    FAIL() << "read a missing file";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot read '" + path + "'"), std::string::npos);
  }
  fs::remove_all(dir);
}

TEST(ExitCodes, FollowTheExceptionType) {
  EXPECT_EQ(exit_code_for(ConfigError("x")), 2);
  EXPECT_EQ(exit_code_for(std::runtime_error("x")), 2);
  EXPECT_EQ(exit_code_for(DivergedError("x")), 3);
  EXPECT_EQ(exit_code_for(IoError("x")), 74);
  EXPECT_EQ(exit_code_for(StoppedBySignal("x")), 75);
}

TEST(ExitCodes, MessagesAreOneLineWithoutLibTorchsBacktrace) {
  EXPECT_EQ(first_line("PytorchStreamReader failed reading zip archive: failed finding central "
                       "directory\nException raised from valid at ../caffe2/serialize/x.cc:184 "
                       "(most recent call first):\nframe #0: c10::Error::Error"),
            "PytorchStreamReader failed reading zip archive: failed finding central directory");
  EXPECT_EQ(first_line("open file failed Exception raised from x"), "open file failed");
  EXPECT_EQ(first_line("plain"), "plain");
}

TEST(StopSignals, TheFirstSignalIsRecordedTheSecondExitsAtOnce) {
  install_stop_handlers();
  clear_stop_request();
  EXPECT_FALSE(stop_requested());
  EXPECT_NO_THROW(throw_if_stop_requested("nothing"));
  std::raise(SIGUSR1);
  EXPECT_EQ(stop_signal(), SIGUSR1);
  try {
    throw_if_stop_requested("no file written");
    FAIL() << "no StoppedBySignal";
  } catch (const StoppedBySignal& e) {
    EXPECT_EQ(std::string(e.what()), "stopped by SIGUSR1: no file written");
  }
  EXPECT_EXIT(std::raise(SIGTERM), ::testing::ExitedWithCode(128 + SIGTERM), "");
  clear_stop_request();
  EXPECT_EQ(signal_name(SIGINT), "SIGINT");
}

}  // namespace
}  // namespace areq
