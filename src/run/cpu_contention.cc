// Automatic OpenBLAS thread count from the other processes' CPU use (DESIGN §6).
#include "run/cpu_contention.h"

#include <time.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

namespace areq {

double proc_stat_busy_seconds(const std::string& text, long ticks_per_second) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("cpu ", 0) != 0) continue;
    std::istringstream fields(line.substr(4));
    // user nice system idle iowait irq softirq steal (guest time is inside user already)
    double v[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    for (double& x : v)
      if (!(fields >> x)) break;
    const double busy = v[0] + v[1] + v[2] + v[5] + v[6] + v[7];
    return ticks_per_second > 0 ? busy / static_cast<double>(ticks_per_second) : -1;
  }
  return -1;
}

namespace {
double clock_seconds(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}
}  // namespace

CpuSample read_cpu_sample() {
  CpuSample s;
  s.wall_s = clock_seconds(CLOCK_MONOTONIC);
  s.own_s = clock_seconds(CLOCK_PROCESS_CPUTIME_ID);
  std::ifstream in("/proc/stat");
  std::stringstream text;
  text << in.rdbuf();
  s.machine_busy_s = in ? proc_stat_busy_seconds(text.str(), sysconf(_SC_CLK_TCK)) : -1;
  return s;
}

double other_processes_cores(const CpuSample& before, const CpuSample& after) {
  const double wall = after.wall_s - before.wall_s;
  if (before.machine_busy_s < 0 || after.machine_busy_s < 0 || wall <= 0) return -1;
  const double others =
      (after.machine_busy_s - before.machine_busy_s) - (after.own_s - before.own_s);
  return std::max(0.0, others / wall);
}

BlasThreadGovernor::BlasThreadGovernor(int idle_threads)
    : idle_threads_(idle_threads), current_(idle_threads), last_(read_cpu_sample()) {}

int BlasThreadGovernor::decide(double others, int current, int idle_threads) {
  if (others < 0) return current;
  if (others > kBusyCores) return 1;
  if (others < kIdleCores) return idle_threads;
  return current;
}

int BlasThreadGovernor::poll(double interval_s) {
  const CpuSample now = read_cpu_sample();
  if (now.wall_s - last_.wall_s < interval_s) return current_;
  last_others_ = other_processes_cores(last_, now);
  last_ = now;
  current_ = decide(last_others_, current_, idle_threads_);
  return current_;
}

}  // namespace areq
