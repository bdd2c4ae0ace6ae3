// `areq bench learner`: ms per update, FLOPs, SGEMM peak and efficiency (see learner_bench.h).
#include "bench/learner_bench.h"

#include <torch/csrc/autograd/profiler.h>
#include <torch/cuda.h>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "bench/flops.h"
#include "bench/gemm_check.h"
#include "bench/pymarl_qmix.h"
#include "config/run_config.h"
#include "learn/q_learner.h"
#include "nn/small_gemm.h"
#include "run/episode_runner.h"
#include "run/threads.h"
#include "run/trainer.h"

namespace areq {

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> xs) {
  std::sort(xs.begin(), xs.end());
  return xs[xs.size() / 2];
}

template <typename Fn>
double median_ms(int warmup, int iters, Fn fn) {
  for (int i = 0; i < warmup; ++i) fn();
  std::vector<double> ms;
  for (int i = 0; i < iters; ++i) {
    const auto t0 = Clock::now();
    fn();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  return median(ms);
}

// CPU time this process has used, in ms: with one torch and one BLAS thread it is the update's
// busy time, which other processes on the machine do not stretch the way they stretch wall time.
double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

struct UpdateTimes {
  double wall_ms = 0.0, cpu_ms = 0.0;  // medians
};

// Medians of several updates timed in turns (a, b, c, a, b, c, ...), so that a slow spell of
// the machine hits every variant alike and the ratios stay meaningful.
std::vector<UpdateTimes> interleaved_medians(int warmup, int iters,
                                             const std::vector<std::function<void()>>& fns) {
  for (int i = 0; i < warmup; ++i)
    for (const auto& fn : fns) fn();
  std::vector<std::vector<double>> wall(fns.size()), cpu(fns.size());
  for (int i = 0; i < iters; ++i)
    for (size_t k = 0; k < fns.size(); ++k) {
      const double c0 = process_cpu_ms();
      const auto t0 = Clock::now();
      fns[k]();
      wall[k].push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      cpu[k].push_back(process_cpu_ms() - c0);
    }
  std::vector<UpdateTimes> out;
  for (size_t k = 0; k < fns.size(); ++k) out.push_back({median(wall[k]), median(cpu[k])});
  return out;
}

// Waits for the work queued on a CUDA device, so that a timed call includes it.
void synchronize(const torch::Device& device) {
  if (device.is_cuda()) torch::cuda::synchronize();
}

// The side of the SGEMM that gives the device's practical peak: 1024 on a CPU; a GPU needs a
// larger one to fill it.
int64_t sgemm_size(const torch::Device& device) { return device.is_cuda() ? 4096 : 1024; }

// A large SGEMM under the current thread settings, on `device`: the machine's practical peak.
double sgemm_gflops(const torch::Device& device) {
  const int64_t n = sgemm_size(device);
  const auto on = torch::TensorOptions().device(device);
  const torch::Tensor a = torch::randn({n, n}, on), b = torch::randn({n, n}, on);
  torch::Tensor c = torch::mm(a, b);
  const double ms = median_ms(2, 9, [&] {
    c = torch::mm(a, b);
    synchronize(device);
  });
  return 2.0 * n * n * n / (ms * 1e-3) / 1e9;
}

}  // namespace

int run_learner_bench(const LearnerBenchOptions& opt, std::ostream& out) {
  for (const std::string& name : opt.configs) {
    ConfigRequest request;
    request.preset = name;
    request.scenario = opt.scenario;
    request.overrides = opt.overrides;
    if (!opt.device.empty()) request.overrides.push_back("device=" + opt.device);
    if (opt.agents > 0) request.overrides.push_back("env.n_agents=" + std::to_string(opt.agents));
    const RunConfig config = load_run_config(request);
    const std::string threads = apply_thread_settings(config);
    const EnvSpec spec = make_spec(config.env);
    // Without --device the bench stays on the CPU, whatever the config says.
    const torch::Device device =
        opt.device.empty() ? torch::Device(torch::kCPU) : run_device(config);
    torch::manual_seed(config.seed);

    // A batch of real episodes: the untrained learner acting at epsilon 1 (random actions), or
    // a sample of a training run's replay buffer.
    QLearner learner(config, spec, device, config.seed);
    Rng rng(config.seed);
    EpisodeBatch batch;
    if (opt.buffer.empty()) {
      EpisodeBuffer buffer(spec, config.batch_size);
      EpisodeRunner runner(config.env, config.batch_size, config.env_threads, train_seed(config));
      runner.run_round(learner, 1.0, rng, &buffer, nullptr);
      batch = buffer.sample(config.batch_size, rng);
    } else {
      EpisodeBuffer buffer(spec, config.buffer_size);
      buffer.load(opt.buffer);
      batch = buffer.sample(config.batch_size, rng);
    }
    const int64_t B = batch.batch_size(), T = batch.steps();
    const std::vector<int64_t> lengths = episode_lengths(batch.filled);
    int64_t filled_steps = 0;
    for (int64_t l : lengths) filled_steps += l;
    // With packing on and padding in the batch, the same update on the padded rectangle too.
    const bool padded_variant = config.pack_episodes && filled_steps < B * T;
    std::unique_ptr<QLearner> padded;
    if (padded_variant) {
      RunConfig padded_config = config;
      padded_config.pack_episodes = false;
      padded = std::make_unique<QLearner>(padded_config, spec, device, config.seed);
    }

    // With libxsmm in the build, the same update with the GRU's per-step GEMMs as torch::bmm.
    const bool bmm_variant = small_gemm_available() && device.is_cpu();
    std::unique_ptr<QLearner> with_bmm;
    if (bmm_variant) with_bmm = std::make_unique<QLearner>(config, spec, device, config.seed);

    const double gemm = sgemm_gflops(device);
    // The same SGEMM on one BLAS thread, to see whether the threads had their cores.
    GemmReadings readings;
    readings.blas_threads = device.is_cpu() ? blas_threads() : 1;
    readings.gflops = gemm;
    if (readings.blas_threads > 1 && set_blas_threads(1)) {
      readings.one_thread_gflops = sgemm_gflops(device);
      set_blas_threads(readings.blas_threads);
    }
    const double gflop = update_gflop(config, spec, B, T);
    QLearner naive(config, spec, device, config.seed);
    naive.set_per_step_forward(true);
    std::unique_ptr<PymarlQmix> pymarl;
    if (opt.pymarl) pymarl = std::make_unique<PymarlQmix>(config, spec, device);
    std::vector<std::function<void()>> variants = {[&] {
      learner.train(batch);
      synchronize(device);
    }};
    if (padded_variant)
      variants.push_back([&] {
        padded->train(batch);
        synchronize(device);
      });
    if (bmm_variant)
      variants.push_back([&] {
        const bool was = set_small_gemm_enabled(false);
        with_bmm->train(batch);
        set_small_gemm_enabled(was);
      });
    if (opt.naive)
      variants.push_back([&] {
        naive.train(batch);
        synchronize(device);
      });
    if (opt.pymarl)
      variants.push_back([&] {
        pymarl->train(batch);
        synchronize(device);
      });
    const std::vector<UpdateTimes> times = interleaved_medians(opt.warmup, opt.iters, variants);
    const double ms = times[0].wall_ms, cpu_ms = times[0].cpu_ms;
    readings.gflops_after = sgemm_gflops(device);
    const std::string warning = gemm_readings_warning(readings);
    if (!warning.empty()) std::cerr << "areq bench learner: warning: " << warning << std::endl;
    if (!opt.profile.empty()) {
      torch::autograd::profiler::RecordProfile guard(opt.profile);
      learner.train(batch);
    }
    nlohmann::json line = {
        {"bench", "learner"},
        {"config", config.name},
        {"agent", config.agent},
        {"mixer", config.mixer},
        {"device", device.str()},
        {"ensemble", config.ensemble_size},
        {"batch_size", B},
        {"T", T},
        {"filled_fraction", static_cast<double>(filled_steps) / static_cast<double>(B * T)},
        {"pack_episodes", config.pack_episodes},
        {"n_agents", spec.n_agents},
        {"obs_dim", spec.local_map_size() + spec.local_goals_size() + spec.goal_dist_size() +
                        obs_features(config, spec).extra_dim()},
        {"state_dim", selected_state_dim(spec, config.state_parts)},
        {"threads", threads},
        {"torch_threads", at::get_num_threads()},
        {"blas_threads", blas_threads()},
        {"iters", opt.iters},
        {"ms_per_update", ms},
        {"cpu_ms_per_update", cpu_ms},
        {"gflop_per_update", gflop},
        {"gemm_gflops", gemm},
        {"gemm_size", sgemm_size(device)},
        {"gemm_gflops_after", readings.gflops_after},
        {"achieved_gflops", gflop / (ms * 1e-3)},
        {"efficiency", gflop / (ms * 1e-3) / gemm}};
    if (readings.one_thread_gflops > 0) line["gemm_gflops_one_thread"] = readings.one_thread_gflops;
    if (!warning.empty()) line["gemm_warning"] = warning;
    size_t next = 1;
    if (padded_variant) {
      const UpdateTimes padded_t = times[next++];
      line["padded_ms_per_update"] = padded_t.wall_ms;
      line["padded_cpu_ms_per_update"] = padded_t.cpu_ms;
      line["speedup_vs_padded"] = padded_t.wall_ms / ms;
    }
    line["small_gemm"] = bmm_variant ? "libxsmm" : "bmm";
    if (bmm_variant) {
      const UpdateTimes bmm_t = times[next++];
      line["bmm_ms_per_update"] = bmm_t.wall_ms;
      line["bmm_cpu_ms_per_update"] = bmm_t.cpu_ms;
      line["speedup_vs_bmm"] = bmm_t.wall_ms / ms;
    }
    if (opt.naive) {
      const UpdateTimes naive_t = times[next++];
      line["naive_ms_per_update"] = naive_t.wall_ms;
      line["naive_cpu_ms_per_update"] = naive_t.cpu_ms;
      line["speedup_vs_naive"] = naive_t.wall_ms / ms;
      line["cpu_speedup_vs_naive"] = naive_t.cpu_ms / cpu_ms;
    }
    if (opt.pymarl) {
      const UpdateTimes pymarl_t = times[next++];
      const double pymarl_ms = pymarl_t.wall_ms;
      const double pymarl_gflop = pymarl_update_gflop(config, spec, B, T);
      line["pymarl_qmix_ms_per_update"] = pymarl_ms;
      line["pymarl_qmix_gflop_per_update"] = pymarl_gflop;
      line["pymarl_qmix_efficiency"] = pymarl_gflop / (pymarl_ms * 1e-3) / gemm;
      line["pymarl_qmix_input_dim"] = pymarl->input_dim();
      line["pymarl_qmix_cpu_ms_per_update"] = pymarl_t.cpu_ms;
      line["speedup_vs_pymarl_qmix"] = pymarl_ms / ms;
      line["cpu_speedup_vs_pymarl_qmix"] = pymarl_t.cpu_ms / cpu_ms;
    }
    out << line.dump() << std::endl;
  }
  return 0;
}

}  // namespace areq
