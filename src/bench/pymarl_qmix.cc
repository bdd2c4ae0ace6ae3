// pymarl-style QMIX update (the naive reference of `bench learner`).
#include "bench/pymarl_qmix.h"

#include "nn/agent_net.h"

namespace areq {

PymarlQmix::Agent::Agent(int64_t input, int64_t hidden, int64_t actions) {
  fc1 = register_module("fc1", torch::nn::Linear(input, hidden));
  rnn = register_module("rnn", torch::nn::GRUCell(hidden, hidden));
  fc2 = register_module("fc2", torch::nn::Linear(hidden, actions));
}

PymarlQmix::Mixer::Mixer(int64_t S, int64_t n, int64_t E, int64_t He) : n_agents(n), embed(E) {
  hyper_w_1 = register_module("hyper_w_1",
                              torch::nn::Sequential(torch::nn::Linear(S, He), torch::nn::ReLU(),
                                                    torch::nn::Linear(He, E * n)));
  hyper_w_final = register_module(
      "hyper_w_final",
      torch::nn::Sequential(torch::nn::Linear(S, He), torch::nn::ReLU(), torch::nn::Linear(He, E)));
  hyper_b_1 = register_module("hyper_b_1", torch::nn::Linear(S, E));
  v = register_module("V", torch::nn::Sequential(torch::nn::Linear(S, E), torch::nn::ReLU(),
                                                 torch::nn::Linear(E, 1)));
}

torch::Tensor PymarlQmix::Mixer::forward(const torch::Tensor& agent_qs,
                                         const torch::Tensor& states) {
  const int64_t bs = agent_qs.size(0);
  const torch::Tensor s = states.reshape({-1, states.size(-1)});
  const torch::Tensor q = agent_qs.view({-1, 1, n_agents});
  const torch::Tensor w1 = torch::abs(hyper_w_1->forward(s)).view({-1, n_agents, embed});
  const torch::Tensor b1 = hyper_b_1->forward(s).view({-1, 1, embed});
  const torch::Tensor hidden = torch::elu(torch::bmm(q, w1) + b1);
  const torch::Tensor w_final = torch::abs(hyper_w_final->forward(s)).view({-1, embed, 1});
  const torch::Tensor vv = v->forward(s).view({-1, 1, 1});
  return (torch::bmm(hidden, w_final) + vv).view({bs, -1, 1});
}

PymarlQmix::PymarlQmix(const RunConfig& config, const EnvSpec& spec, const torch::Device& device)
    : config_(config), spec_(spec), device_(device) {
  const int64_t n = spec.n_agents, A = spec.n_actions;
  input_dim_ = spec.local_map_size() + spec.local_goals_size() + spec.goal_dist_size() + A + n;
  state_dim_ = spec.state_size();
  agent_ = std::make_shared<Agent>(input_dim_, config.rnn_hidden_dim, A);
  target_agent_ = std::make_shared<Agent>(input_dim_, config.rnn_hidden_dim, A);
  mixer_ = std::make_shared<Mixer>(state_dim_, n, config.mixing_embed_dim, config.hypernet_embed);
  target_mixer_ =
      std::make_shared<Mixer>(state_dim_, n, config.mixing_embed_dim, config.hypernet_embed);
  agent_->to(device_);
  target_agent_->to(device_);
  mixer_->to(device_);
  target_mixer_->to(device_);
  copy_module_state(*agent_, *target_agent_);
  copy_module_state(*mixer_, *target_mixer_);
  for (auto& p : agent_->parameters()) params_.push_back(p);
  for (auto& p : mixer_->parameters()) params_.push_back(p);
  optimizer_ = std::make_unique<torch::optim::RMSprop>(
      params_,
      torch::optim::RMSpropOptions(config.lr).alpha(config.optim_alpha).eps(config.optim_eps));
}

// pymarl's BasicMAC._build_inputs: [obs_t, one-hot last action, one-hot agent id].
torch::Tensor PymarlQmix::agent_inputs(const EpisodeBatch& b, int64_t t) const {
  const int64_t B = b.batch_size(), n = spec_.n_agents, A = spec_.n_actions;
  std::vector<torch::Tensor> parts = {b.local_map.select(1, t).reshape({B, n, -1}),
                                      b.local_goals.select(1, t).reshape({B, n, -1}),
                                      b.goal_dist.select(1, t)};
  const auto on = torch::TensorOptions().device(device_);
  parts.push_back(t == 0 ? torch::zeros({B, n, A}, on)
                         : torch::one_hot(b.actions.select(1, t - 1), A).to(torch::kFloat32));
  parts.push_back(torch::eye(n, on).unsqueeze(0).expand({B, -1, -1}));
  return torch::cat(parts, -1).reshape({B * n, -1});
}

torch::Tensor PymarlQmix::mac_out(Agent& agent, const EpisodeBatch& b) {
  const int64_t B = b.batch_size(), n = spec_.n_agents, T1 = b.steps() + 1;
  torch::Tensor h =
      torch::zeros({B * n, config_.rnn_hidden_dim}, torch::TensorOptions().device(device_));
  std::vector<torch::Tensor> outs;
  for (int64_t t = 0; t < T1; ++t) {
    const torch::Tensor x = torch::relu(agent.fc1->forward(agent_inputs(b, t)));
    h = agent.rnn->forward(x, h);
    outs.push_back(agent.fc2->forward(h).view({B, n, -1}));
  }
  return torch::stack(outs, 1);  // [B, T+1, n, A]
}

double PymarlQmix::train(const EpisodeBatch& cpu_batch) {
  const EpisodeBatch b = cpu_batch.to(device_);
  const int64_t T = b.steps();
  const torch::Tensor out = mac_out(*agent_, b);
  const torch::Tensor chosen =
      out.narrow(1, 0, T).gather(3, b.actions.unsqueeze(3)).squeeze(3);  // [B, T, n]
  const torch::Tensor target_out = mac_out(*target_agent_, b).narrow(1, 1, T);
  const torch::Tensor target_max = std::get<0>(target_out.max(3));
  const torch::Tensor q_tot = mixer_->forward(chosen, b.state.narrow(1, 0, T));
  const torch::Tensor target_tot = target_mixer_->forward(target_max, b.state.narrow(1, 1, T));
  const torch::Tensor targets =
      b.reward.unsqueeze(-1) + config_.gamma * (1 - b.terminated.unsqueeze(-1)) * target_tot;
  const torch::Tensor mask = b.filled.unsqueeze(-1);
  const torch::Tensor td = (q_tot - targets.detach()) * mask;
  const torch::Tensor loss = td.pow(2).sum() / mask.sum();
  optimizer_->zero_grad();
  loss.backward();
  torch::nn::utils::clip_grad_norm_(params_, config_.grad_norm_clip);
  optimizer_->step();
  return loss.item<double>();
}

}  // namespace areq
