// `areq bench learner`: milliseconds per gradient update of a config's learner
// (median of >= 20 after warm-up) on a batch of real random-policy episodes, beside
//  - the same update done the naive way (the agent network run one time step at a time over
//    the whole network, as pymarl does), and
//  - the pymarl-style QMIX update (bench/pymarl_qmix.h) on the same batch,
// with the FLOPs counted from the layer shapes (bench/flops.h), a large SGEMM timed in the same
// process and thread settings (also on one BLAS thread and after the updates, to warn when the
// cores were not free: bench/gemm_check.h), and the efficiency = achieved / SGEMM rate. Each
// update is timed both by the wall clock and by the process's CPU time (`cpu_ms_per_update`,
// `cpu_speedup_*`): with one torch and one BLAS thread the CPU time is not stretched by other
// processes sharing the cores, so A/B comparisons on a busy machine use it. One JSON line per
// config.
// --device cuda runs the learner, its per-step variant, the pymarl-style update and the SGEMM on
// the GPU (each timed update ends with a device synchronisation); the batch is kept on the CPU,
// as the trainer keeps it, so every update includes its copy to the device.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace areq {

struct LearnerBenchOptions {
  std::vector<std::string> configs = {"qmix_rnn", "areq"};
  std::string scenario;                // overrides the presets' scenario when set
  std::vector<std::string> overrides;  // --set key=value
  int agents = 0;                      // overrides env.n_agents when > 0
  int iters = 20;
  int warmup = 3;
  bool naive = true;
  bool pymarl = true;
  std::string profile;  // when set: a Chrome trace of one update of the last config
  // When set: sample the batch from this replay buffer (a checkpoint's buffer.bin, the same
  // scenario), i.e. episodes of a policy in training, instead of random-action episodes.
  std::string buffer;
  std::string device;  // cpu | cuda: overrides the configs' device (empty: cpu)
};

int run_learner_bench(const LearnerBenchOptions& options, std::ostream& out);

}  // namespace areq
