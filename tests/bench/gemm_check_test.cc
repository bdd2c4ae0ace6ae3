// bench/gemm_check.h: which SGEMM readings `bench learner` flags, on readings like those seen on
// the 2-core development machine (docs/benchmarks.md, "Noise": 228 GFLOP/s on two OpenBLAS
// threads and 123 on one with the second core there; ~115 on either without it).
#include "bench/gemm_check.h"

#include <gtest/gtest.h>

namespace areq {
namespace {

TEST(GemmCheck, FreeCoresGiveNoWarning) {
  EXPECT_EQ(gemm_readings_warning({2, 228, 123, 225}), "");
  // One BLAS thread: nothing to compare with one thread; a steady rate is fine.
  EXPECT_EQ(gemm_readings_warning({1, 123, 0, 120}), "");
  // Not measured (a GPU run): only the drift counts.
  EXPECT_EQ(gemm_readings_warning({2, 50000, 0, 49000}), "");
}

TEST(GemmCheck, ThreadsThatRanAtTheOneThreadRateAreNamed) {
  const std::string warning = gemm_readings_warning({2, 115, 112, 114});
  EXPECT_NE(warning.find("the SGEMM on 2 BLAS threads ran at 1.03x its one-thread rate "
                         "(115 against 112 GFLOP/s): the other cores were busy or withheld"),
            std::string::npos)
      << warning;
  EXPECT_EQ(warning.find("changed"), std::string::npos) << warning;
  EXPECT_NE(warning.find("not comparable"), std::string::npos) << warning;
  // The bar is a 1.3x gain: 1.31x passes, 1.29x does not.
  EXPECT_EQ(gemm_readings_warning({2, 131, 100, 131}), "");
  EXPECT_NE(gemm_readings_warning({2, 129, 100, 129}), "");
}

TEST(GemmCheck, ARateThatChangedDuringTheRunIsNamed) {
  const std::string slower = gemm_readings_warning({2, 228, 123, 140});
  EXPECT_NE(slower.find("the SGEMM rate changed during the run (228 GFLOP/s before the updates, "
                        "140 after): the machine's load changed"),
            std::string::npos)
      << slower;
  EXPECT_EQ(slower.find("one-thread"), std::string::npos) << slower;
  // Faster afterwards counts too (the load went away), in either direction past 1.25x.
  EXPECT_NE(gemm_readings_warning({1, 100, 0, 126}), "");
  EXPECT_EQ(gemm_readings_warning({1, 100, 0, 124}), "");
  EXPECT_EQ(gemm_readings_warning({1, 124, 0, 100}), "");
  EXPECT_NE(gemm_readings_warning({1, 126, 0, 100}), "");
  // Both at once: one line with both parts.
  const std::string both = gemm_readings_warning({2, 115, 112, 228});
  EXPECT_NE(both.find("one-thread rate"), std::string::npos) << both;
  EXPECT_NE(both.find("changed during the run"), std::string::npos) << both;
}

}  // namespace
}  // namespace areq
