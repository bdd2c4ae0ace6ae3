// The automatic OpenBLAS thread count (run/cpu_contention.h; DESIGN §6): /proc/stat parsing on a
// hand-written sample, the decision with its hysteresis, and a real busy process seen as
// another process's load.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>

#include "run/cpu_contention.h"

namespace areq {
namespace {

TEST(CpuContention, ProcStatBusySecondsByHand) {
  // user nice system idle iowait irq softirq steal guest guest_nice
  const std::string text =
      "cpu  100 20 30 5000 40 5 6 7 0 0\n"
      "cpu0 50 10 15 2500 20 2 3 3 0 0\n"
      "intr 12345\n";
  // busy = 100 + 20 + 30 + 5 + 6 + 7 = 168 ticks = 1.68 s at 100 ticks/s (idle, iowait out)
  EXPECT_DOUBLE_EQ(proc_stat_busy_seconds(text, 100), 1.68);
  EXPECT_EQ(proc_stat_busy_seconds("intr 1\n", 100), -1);
}

TEST(CpuContention, OtherProcessesCoresSubtractsOurOwnTime) {
  CpuSample a, b;
  a.wall_s = 10, a.machine_busy_s = 100, a.own_s = 3;
  b.wall_s = 14, b.machine_busy_s = 106, b.own_s = 7;  // 6 s busy, 4 of them ours, in 4 s
  EXPECT_DOUBLE_EQ(other_processes_cores(a, b), 0.5);
  b.machine_busy_s = 103;  // less than our own (clock granularity): never negative
  EXPECT_DOUBLE_EQ(other_processes_cores(a, b), 0.0);
  b.machine_busy_s = -1;
  EXPECT_EQ(other_processes_cores(a, b), -1);
}

TEST(CpuContention, DecisionHasHysteresis) {
  EXPECT_EQ(BlasThreadGovernor::decide(0.9, 2, 2), 1);
  EXPECT_EQ(BlasThreadGovernor::decide(0.1, 1, 2), 2);
  EXPECT_EQ(BlasThreadGovernor::decide(0.4, 1, 2), 1);  // between the marks: unchanged
  EXPECT_EQ(BlasThreadGovernor::decide(0.4, 2, 2), 2);
  EXPECT_EQ(BlasThreadGovernor::decide(-1, 1, 2), 1);  // unknown: unchanged
}

// A child process spinning for a second is another process's load of about one core.
TEST(CpuContention, ABusyChildProcessIsSeen) {
  const CpuSample before = read_cpu_sample();
  ASSERT_GE(before.machine_busy_s, 0) << "/proc/stat unreadable";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(1000);
    volatile unsigned long x = 0;
    while (std::chrono::steady_clock::now() < end) x = x + 1;
    _exit(0);
  }
  int status = 0;
  waitpid(child, &status, 0);
  const double others = other_processes_cores(before, read_cpu_sample());
  EXPECT_GT(others, BlasThreadGovernor::kBusyCores);
}

}  // namespace
}  // namespace areq
