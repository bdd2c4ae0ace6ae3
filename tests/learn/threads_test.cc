// Thread settings (run/threads.h) on the BLAS this build loads, OpenBLAS (Debian's LibTorch)
// or MKL (the index's torch), and the LibTorch runtime check (run/libtorch_runtime.h) on
// hand-made torch package folders and on the LibTorch this test binary runs.
#include "run/threads.h"

#include <ATen/Parallel.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "common/files.h"
#include "config/run_config.h"
#include "run/libtorch_runtime.h"
#include "run/trainer.h"

namespace areq {
namespace {

namespace fs = std::filesystem;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Restores the BLAS and LibTorch counts a test changes.
class ThreadSettings : public ::testing::Test {
 protected:
  void TearDown() override {
    at::set_num_threads(torch_before_);
    if (blas_before_ > 0) set_blas_threads(blas_before_);
  }
  const int torch_before_ = at::get_num_threads();
  const int blas_before_ = blas_threads();
};

TEST_F(ThreadSettings, TheLoadedBlasIsKnownAndItsCountCanBeSetAndRead) {
  ASSERT_NE(loaded_blas(), BlasLibrary::kUnknown) << blas_name();
  ASSERT_TRUE(set_blas_threads(1));
  EXPECT_EQ(blas_threads(), 1);
  ASSERT_TRUE(set_blas_threads(2));
  EXPECT_EQ(blas_threads(), 2);
}

// blas_threads 0 restores the BLAS's own default although torch_threads is 1 (with MKL,
// at::set_num_threads(1) alone would set MKL's count to 1 as well) and whatever count an
// earlier setting left.
TEST_F(ThreadSettings, BlasThreadsZeroKeepsTheBlasDefaultBesideOneTorchThread) {
  const int default_threads = blas_default_threads();
  ASSERT_GE(default_threads, 1);
  ASSERT_TRUE(set_blas_threads(default_threads + 1));  // an earlier run's setting
  ConfigRequest request;
  request.preset = "areq";
  RunConfig config = load_run_config(request);
  config.torch_threads = 1;
  config.blas_threads = 0;
  const std::string text = apply_thread_settings(config);
  EXPECT_EQ(at::get_num_threads(), 1);
  EXPECT_EQ(blas_threads(), default_threads);
  EXPECT_TRUE(
      contains(text, "blas_threads=" + std::to_string(default_threads) + " (" + blas_name() + ")"))
      << text;

  config.blas_threads = 1;
  apply_thread_settings(config);
  EXPECT_EQ(blas_threads(), 1);
  config.torch_threads = 2;
  config.blas_threads = 3;
  apply_thread_settings(config);
  EXPECT_EQ(at::get_num_threads(), 2);
  EXPECT_EQ(blas_threads(), 3);
}

// TORCH/lib/libtorch_cpu.so and TORCH/version.py, as a torch package lays them out.
fs::path fake_torch_package(const fs::path& root, const std::string& version_py) {
  const fs::path lib = root / "torch" / "lib";
  fs::create_directories(lib);
  test::write_text(lib / "libtorch_cpu.so", "");
  test::write_text(root / "torch" / "version.py", version_py);
  return lib / "libtorch_cpu.so";
}

TEST(LibtorchRuntime, ReadsThePackageVersionBesideTheLibrary) {
  const fs::path dir = test::fresh_test_dir("areq_libtorch_runtime_");
  const fs::path lib = fake_torch_package(
      dir, "from typing import Optional\n__version__ = '2.16.0+cu132'\ncuda = '13.2'\n");
  EXPECT_EQ(torch_package_version_of(lib.string()), "2.16.0+cu132");
  // Debian's library is in no torch package folder; a lib/ without version.py is none either.
  EXPECT_EQ(torch_package_version_of("/usr/lib/x86_64-linux-gnu/libtorch_cpu.so.1.13"), "");
  fs::remove(dir / "torch" / "version.py");
  EXPECT_EQ(torch_package_version_of(lib.string()), "");
}

TEST(LibtorchRuntime, ANewerTorchPackageIsRefusedInOneLine) {
  const fs::path dir = test::fresh_test_dir("areq_libtorch_runtime_");
  const fs::path lib = fake_torch_package(dir, "__version__ = \"2.17.1+cpu\"\n");
  EXPECT_EQ(libtorch_mismatch("2.17.1+cpu", lib.string()), "");
  EXPECT_EQ(libtorch_mismatch("", lib.string()), "");  // a build against Debian's LibTorch
  const std::string reason = libtorch_mismatch("2.16.0+cu132", lib.string());
  EXPECT_TRUE(contains(reason, "built against torch 2.16.0+cu132")) << reason;
  EXPECT_TRUE(contains(reason, "loads torch 2.17.1+cpu (" + lib.string() + ")")) << reason;
  EXPECT_TRUE(contains(reason, "torch==2.16.0+cu132")) << reason;
  EXPECT_EQ(reason.find('\n'), std::string::npos) << reason;
  const std::string no_package = libtorch_mismatch("2.16.0+cu132", "/usr/lib/libtorch.so");
  EXPECT_TRUE(contains(no_package, "no torch package's")) << no_package;
}

// This binary runs on the LibTorch it was built for: the index build knows its package version
// and finds the same one beside the loaded library; the Debian build knows none.
TEST(LibtorchRuntime, TheLoadedLibtorchIsTheOneBuiltFor) {
  const std::string library = loaded_libtorch();
  ASSERT_FALSE(library.empty());
  EXPECT_TRUE(fs::is_regular_file(library)) << library;
  EXPECT_EQ(libtorch_mismatch(built_torch_package_version(), library), "");
  EXPECT_EQ(torch_package_version_of(library), built_torch_package_version()) << library;
  EXPECT_NO_THROW(check_libtorch_runtime());
  EXPECT_TRUE(contains(libtorch_text(), library)) << libtorch_text();
}

}  // namespace
}  // namespace areq
