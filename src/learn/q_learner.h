// The Q-learning core shared by AREQ and every baseline (paper §3.2, §5.2 eq. 5-7; DESIGN §4):
// an agent network with N ensemble members, its target copy, one mixer and its target copy.
//
// Per update:
//  - for each agent i draw a subset M_i of M of the N members (without replacement, fresh per
//    update, REDQ-style);
//  - Q-_{i,max}(t+1) = max_a min_{m in M_i} Q^{m-}_i(tau_{t+1}, a)           (eq. 6)
//  - y_t = r_t + gamma (1 - terminated_t) mixer-(Q-_{1,max}, ..., Q-_{n,max}; s_{t+1})  (eq. 5)
//  - loss = sum_k masked_mean((y - mixer(Q^k_1(a_1), ..., Q^k_n(a_n); s_t))^2)         (eq. 7)
// With td_lambda > 0 the one-step y_t becomes the TD(lambda) return (learn/td_targets.h).
// With N = 1 this is exactly QMIX (qmix mixer) or VDN (vdn mixer). Truncated episodes bootstrap
// (terminated is 0 there); padding steps carry filled = 0 and never enter the loss. With
// pack_episodes they are not computed at all (learn/step_cells.h).
#pragma once

#include <memory>
#include <string>

#include "config/run_config.h"
#include "env/rng.h"
#include "learn/episode_buffer.h"
#include "learn/obs_tensors.h"
#include "learn/step_cells.h"
#include "nn/agent_net.h"
#include "nn/mixers.h"

namespace areq {

struct LearnerStats {
  double loss = 0, td_error_abs = 0, q_taken_mean = 0, target_mean = 0, grad_norm = 0;
  int64_t cells = 0;     // (step, episode) cells the online network computed (packed or not)
  bool skipped = false;  // nan_policy skip_update dropped this update (the rest is 0)
};

AgentNetOptions agent_net_options(const RunConfig& config, const EnvSpec& spec);
MixerOptions mixer_options(const RunConfig& config, const EnvSpec& spec);
ObsFeatures obs_features(const RunConfig& config, const EnvSpec& spec);

class QLearner {
 public:
  QLearner(const RunConfig& config, const EnvSpec& spec, const torch::Device& device,
           uint64_t seed);

  // One gradient update on a batch (on any device; moved to the learner's). A non-finite loss
  // or gradient norm leaves every parameter as it was: with nan_policy "stop" it throws
  // DivergedError (naming the update), with "skip_update" it returns stats with `skipped`.
  LearnerStats train(const EpisodeBatch& batch);
  // Copies the online networks into the targets.
  void update_targets();
  // The naive way, for `bench learner` only: run the agent networks one time step at a time
  // (pymarl's loop) instead of the embedding and output layers over all steps at once.
  void set_per_step_forward(bool on) { per_step_forward_ = on; }

  // Per-agent member subsets for one update: [N, n] bool, M true per column.
  torch::Tensor draw_subsets();
  // eq. 6: target_q [N, ..., n, A] (e.g. [N, T, B, n, A]), subsets [N, n] -> [..., n].
  static torch::Tensor ensemble_target_max(const torch::Tensor& target_q,
                                           const torch::Tensor& subsets);
  // eq. 6 with double Q: the action maximising the online ensemble mean, then the subset min.
  static torch::Tensor ensemble_target_double(const torch::Tensor& target_q,
                                              const torch::Tensor& online_q,
                                              const torch::Tensor& subsets);

  AgentNet& agent() { return agent_; }
  AgentNet& target_agent() { return target_agent_; }
  std::shared_ptr<MixerImpl>& mixer() { return mixer_; }
  std::shared_ptr<MixerImpl>& target_mixer() { return target_mixer_; }
  const ObsFeatures& features() const { return features_; }
  const torch::Device& device() const { return device_; }
  int64_t updates() const { return updates_; }
  Rng& rng() { return rng_; }

  // Networks, targets, optimizer, counters and RNG state into/from files under `dir`, each
  // file fsynced (IoError when it cannot be written); a missing or damaged file on load is a
  // ConfigError naming it. `for_training` false (evaluation) reads an optimizer state that a
  // LibTorch 2.x build cannot use, one written by LibTorch 1.x, without restoring it; true
  // refuses it in one line (q_learner.cc, refuse_libtorch1_optimizer).
  void save(const std::string& dir) const;
  void load(const std::string& dir, bool for_training = true);
  // Only the policy: agent.pt into the agent network (and its target copy), for evaluating an
  // exported folder (`areq export`), which holds no mixer, optimizer or counters.
  void load_policy(const std::string& dir);
  // Whether `dir` is such a policy-only checkpoint (agent.pt without optimizer.pt).
  static bool is_policy_only(const std::string& dir);
  // Whether every online parameter is finite (checked before a checkpoint is written).
  bool parameters_finite() const;

 private:
  RunConfig config_;
  EnvSpec spec_;
  torch::Device device_;
  ObsFeatures features_;
  MixerOptions mixer_options_;
  AgentNet agent_{nullptr}, target_agent_{nullptr};
  std::shared_ptr<MixerImpl> mixer_, target_mixer_;
  std::unique_ptr<torch::optim::Optimizer> optimizer_;
  std::vector<torch::Tensor> params_;
  int64_t updates_ = 0;
  bool per_step_forward_ = false;
  Rng rng_;

  // Q of every member for every agent row of the cells: [N, cells * n, A].
  torch::Tensor agent_q(AgentNet& net, const ObsBatch& obs, const StepCells& cells);
  // The target network's Q [N, cells * n, A], computed for member k only on the agents whose
  // subset (subsets [N, n]) holds it; the entries no subset reads are +inf.
  torch::Tensor target_q(const ObsBatch& obs, const StepCells& cells, const torch::Tensor& subsets);
  // Whether an update on episodes of these lengths (cut to `steps`) runs on packed cells.
  bool packs(const std::vector<int64_t>& lengths, int64_t steps) const;
};

}  // namespace areq
