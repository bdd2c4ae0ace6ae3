// Automatic OpenBLAS thread count (DESIGN §6; docs/benchmarks.md, "Threads"). Two OpenBLAS
// threads make an update ~10-20% faster on an idle 2-core machine, but collapse (2-7x slower)
// as soon as another process wants a core, because OpenBLAS's threads wait for each other with
// sched_yield. With `blas_threads: 0` the trainer therefore measures how many cores the other
// processes of the machine keep busy (/proc/stat's busy time minus this process's CPU time)
// every few seconds and uses OpenBLAS's default count while they leave the cores free, one
// thread while they do not. OpenBLAS's products differ in the last bits between one and two
// threads, so a run that switched is reproducible only up to float rounding; a fixed
// blas_threads (1 or N) keeps runs bitwise reproducible.
#pragma once

#include <string>

namespace areq {

// Busy CPU seconds of the whole machine (user + nice + system + irq + softirq + steal over all
// CPUs) from the text of /proc/stat; -1 when the text has no "cpu " line.
double proc_stat_busy_seconds(const std::string& proc_stat, long ticks_per_second);

// One reading of the clocks the governor compares.
struct CpuSample {
  double wall_s = 0;          // monotonic clock
  double machine_busy_s = 0;  // proc_stat_busy_seconds, -1 when unreadable
  double own_s = 0;           // this process's CPU time
};
CpuSample read_cpu_sample();

// Cores the other processes kept busy between two samples (>= 0; -1 when unknown).
double other_processes_cores(const CpuSample& before, const CpuSample& after);

class BlasThreadGovernor {
 public:
  // idle_threads: the count to use while the machine is otherwise idle (OpenBLAS's default).
  explicit BlasThreadGovernor(int idle_threads);

  // The thread count for `others` busy cores, from the current one: one thread above
  // kBusyCores, idle_threads below kIdleCores, unchanged in between (no flapping).
  static constexpr double kBusyCores = 0.5, kIdleCores = 0.25;
  static int decide(double others, int current, int idle_threads);

  // Reads the clocks when at least `interval_s` has passed since the last reading and returns
  // the count to use now (the current one otherwise, or when /proc/stat is unreadable).
  int poll(double interval_s = 5.0);
  double last_others() const { return last_others_; }
  int current() const { return current_; }

 private:
  int idle_threads_, current_;
  CpuSample last_;
  double last_others_ = -1;
};

}  // namespace areq
