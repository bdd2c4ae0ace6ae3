// Whether a benchmark had the cores its BLAS threads asked for (docs/benchmarks.md, "Noise"):
// `bench learner` times a large SGEMM on the run's BLAS threads, on one thread, and again after
// the timed updates. On a machine whose other cores are busy or withheld by the host, the
// threads' SGEMM runs at about the one-thread rate, and a change between the first and the last
// reading means the load changed during the run; either way the run's ratios are not comparable
// with those of a run on free cores.
#pragma once

#include <string>

namespace areq {

struct GemmReadings {
  int blas_threads = 1;          // the BLAS threads of the run
  double gflops = 0;             // the SGEMM on them, before the timed updates
  double one_thread_gflops = 0;  // the same SGEMM on one BLAS thread (0: not measured)
  double gflops_after = 0;       // the first SGEMM again, after the timed updates
};

// Below this gain over one thread, B > 1 BLAS threads count as not having had their cores.
constexpr double kMinThreadGain = 1.3;
// A last reading off the first by more than this factor counts as a change of load.
constexpr double kMaxDrift = 1.25;

// "" when the readings look like free cores; else one line naming the readings and what they
// mean for the run.
std::string gemm_readings_warning(const GemmReadings& readings);

}  // namespace areq
