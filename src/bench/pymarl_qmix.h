// The pymarl-style QMIX update, reimplemented as the naive reference for `bench learner`:
// pymarl's RNNAgent (fc1 -> GRUCell -> fc2) run one time step at a time
// over the whole batch, its four separate state hypernetworks (hyper_w_1, hyper_w_final,
// hyper_b_1, V), the target network run with autograd on (pymarl detaches the targets
// afterwards), RMSprop. Same maths as QLearner with agent=rnn, mixer=qmix, N=1; none of its
// speed-ups. On `device` (CPU by default; the batch is copied there in each update, as
// QLearner::train does).
#pragma once

#include <memory>

#include <torch/torch.h>

#include "config/run_config.h"
#include "learn/episode_buffer.h"
#include "learn/obs_tensors.h"

namespace areq {

class PymarlQmix {
 public:
  PymarlQmix(const RunConfig& config, const EnvSpec& spec,
             const torch::Device& device = torch::Device(torch::kCPU));
  // One update on `batch` (on any device; moved to this one's). Returns the loss.
  double train(const EpisodeBatch& batch);
  int64_t input_dim() const { return input_dim_; }
  int64_t state_dim() const { return state_dim_; }

 private:
  struct Agent : torch::nn::Module {
    Agent(int64_t input, int64_t hidden, int64_t actions);
    torch::nn::Linear fc1{nullptr}, fc2{nullptr};
    torch::nn::GRUCell rnn{nullptr};
  };
  struct Mixer : torch::nn::Module {
    Mixer(int64_t state_dim, int64_t n_agents, int64_t embed, int64_t hypernet_embed);
    torch::Tensor forward(const torch::Tensor& agent_qs, const torch::Tensor& states);
    int64_t n_agents, embed;
    torch::nn::Sequential hyper_w_1{nullptr}, hyper_w_final{nullptr}, v{nullptr};
    torch::nn::Linear hyper_b_1{nullptr};
  };
  torch::Tensor agent_inputs(const EpisodeBatch& batch, int64_t t) const;
  torch::Tensor mac_out(Agent& agent, const EpisodeBatch& batch);

  RunConfig config_;
  EnvSpec spec_;
  torch::Device device_;
  int64_t input_dim_, state_dim_;
  std::shared_ptr<Agent> agent_, target_agent_;
  std::shared_ptr<Mixer> mixer_, target_mixer_;
  std::unique_ptr<torch::optim::RMSprop> optimizer_;
  std::vector<torch::Tensor> params_;
};

}  // namespace areq
