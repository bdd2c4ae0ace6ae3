// The SGEMM readings check of bench/gemm_check.h.
#include "bench/gemm_check.h"

#include <iomanip>
#include <sstream>

namespace areq {
namespace {

std::string fixed(double value, int digits) {
  std::ostringstream text;
  text << std::fixed << std::setprecision(digits) << value;
  return text.str();
}

}  // namespace

std::string gemm_readings_warning(const GemmReadings& r) {
  std::string warning;
  const auto add = [&](const std::string& part) {
    warning += (warning.empty() ? "" : "; ") + part;
  };
  if (r.blas_threads > 1 && r.one_thread_gflops > 0 &&
      r.gflops < kMinThreadGain * r.one_thread_gflops)
    add("the SGEMM on " + std::to_string(r.blas_threads) + " BLAS threads ran at " +
        fixed(r.gflops / r.one_thread_gflops, 2) + "x its one-thread rate (" + fixed(r.gflops, 0) +
        " against " + fixed(r.one_thread_gflops, 0) +
        " GFLOP/s): the other cores were busy or withheld");
  if (r.gflops > 0 && r.gflops_after > 0 &&
      (r.gflops_after > kMaxDrift * r.gflops || r.gflops > kMaxDrift * r.gflops_after))
    add("the SGEMM rate changed during the run (" + fixed(r.gflops, 0) +
        " GFLOP/s before the updates, " + fixed(r.gflops_after, 0) +
        " after): the machine's load changed");
  if (!warning.empty())
    warning += "; this run's times and ratios are not comparable with runs on free cores";
  return warning;
}

}  // namespace areq
