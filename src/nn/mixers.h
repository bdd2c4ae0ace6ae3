// Mixing networks (paper eq. 1, 5, 7; DESIGN §3): combine per-agent Q-values into Q_tot.
// Every mixer takes K sets of per-agent values at once (one per ensemble member, eq. 7) and
// computes what depends only on the state (the hypernetwork weights) once for all K.
//  - vdn: Q_tot = sum_i Q_i (VDN, Sunehag et al. 2017).
//  - qmix: pymarl's monotonic hypernetwork mixer (Rashid et al. 2018): |W1| (n x embed), b1,
//    ELU, |w_final|, V(s); the four state-input layers are fused into one GEMM.
//  - qplex: duplex dueling (Wang et al. 2021, QPLEX's dmaq_general): Q_i' = w_i(s) Q_i + v_i(s),
//    Q_tot = sum_i Q_i' + sum_i (Q_i' - max Q_i')·(lambda_i(s, a) - 1), the advantage term
//    stop-gradient as in dmaq_general, lambda from `num_kernel` attention kernels.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace areq {

struct MixerInput {
  torch::Tensor q;        // [K, rows, n]: the chosen (or bootstrapped) per-agent values
  torch::Tensor state;    // [rows, state_dim]
  torch::Tensor q_max;    // [K, rows, n]: per-agent maxima (qplex; undefined: the V part only)
  torch::Tensor actions;  // [rows, n * n_actions] one-hot joint action (qplex, with q_max)
};

struct MixerOptions {
  std::string kind = "qmix";
  int64_t n_agents = 1;
  int64_t n_actions = 5;
  int64_t state_dim = 0;
  int64_t embed_dim = 32;       // QMIX mixing width
  int64_t hypernet_embed = 64;  // hypernetwork hidden width
  int64_t num_kernel = 4;       // QPLEX kernels
};

class MixerImpl : public torch::nn::Module {
 public:
  // Returns Q_tot [K, rows].
  virtual torch::Tensor forward(const MixerInput& input) = 0;
};

class VdnMixerImpl : public MixerImpl {
 public:
  torch::Tensor forward(const MixerInput& input) override { return input.q.sum(-1); }
};

class QmixMixerImpl : public MixerImpl {
 public:
  explicit QmixMixerImpl(const MixerOptions& options);
  torch::Tensor forward(const MixerInput& input) override;

 private:
  MixerOptions options_;
  torch::nn::Linear state_in_{nullptr};  // S -> [hyper_w1 hidden | hyper_wf hidden | b1 | V hidden]
  torch::nn::Linear w1_{nullptr}, w_final_{nullptr}, v_out_{nullptr};
};

class QplexMixerImpl : public MixerImpl {
 public:
  explicit QplexMixerImpl(const MixerOptions& options);
  torch::Tensor forward(const MixerInput& input) override;
  // lambda_i(s, a) [rows, n] (dmaq_si_weight).
  torch::Tensor advantage_weights(const torch::Tensor& state, const torch::Tensor& actions);

 private:
  MixerOptions options_;
  torch::nn::Linear state_in_{nullptr};  // S -> [w hidden | V hidden]
  torch::nn::Linear w_out_{nullptr}, v_out_{nullptr};
  torch::nn::Linear key_{nullptr}, agents_{nullptr}, action_{nullptr};
};

std::vector<std::string> mixer_kinds();
std::shared_ptr<MixerImpl> make_mixer(const MixerOptions& options);
// A deep copy with the same options (the target mixer).
std::shared_ptr<MixerImpl> clone_mixer(const std::shared_ptr<MixerImpl>& mixer,
                                       const MixerOptions& options);

}  // namespace areq
