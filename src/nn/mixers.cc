// Mixers: VDN, QMIX, QPLEX (paper eq. 1, 5, 7; DESIGN §3).
#include "nn/mixers.h"

#include <map>
#include <stdexcept>

#include "env/strings.h"

#include "nn/agent_net.h"

namespace areq {

QmixMixerImpl::QmixMixerImpl(const MixerOptions& o) : options_(o) {
  TORCH_CHECK(o.state_dim > 0, "qmix mixer needs a state (state_parts is empty)");
  const int64_t He = o.hypernet_embed, E = o.embed_dim;
  state_in_ = register_module("state_in", torch::nn::Linear(o.state_dim, 2 * He + 2 * E));
  w1_ = register_module("w1", torch::nn::Linear(He, E * o.n_agents));
  w_final_ = register_module("w_final", torch::nn::Linear(He, E));
  v_out_ = register_module("v_out", torch::nn::Linear(E, 1));
}

torch::Tensor QmixMixerImpl::forward(const MixerInput& in) {
  const int64_t He = options_.hypernet_embed, E = options_.embed_dim, n = options_.n_agents;
  const int64_t rows = in.state.size(0);
  const auto parts = state_in_->forward(in.state).split_with_sizes({He, He, E, E}, 1);
  const torch::Tensor w1 = torch::abs(w1_->forward(torch::relu(parts[0]))).view({rows, n, E});
  const torch::Tensor wf = torch::abs(w_final_->forward(torch::relu(parts[1]))).view({rows, E, 1});
  const torch::Tensor b1 = parts[2].unsqueeze(1);                  // [rows, 1, E]
  const torch::Tensor v = v_out_->forward(torch::relu(parts[3]));  // [rows, 1]
  // Per row, tiny products (n x E): broadcasts and sums, not a batched GEMM of `rows` 4x32
  // matrices (LibTorch runs those one by one).
  const torch::Tensor q = in.q.permute({1, 0, 2}).unsqueeze(-1);               // [rows, K, n, 1]
  const torch::Tensor hidden = torch::elu((q * w1.unsqueeze(1)).sum(2) + b1);  // [rows, K, E]
  const torch::Tensor y = (hidden * wf.view({rows, 1, E})).sum(-1) + v;        // [rows, K]
  return y.t();                                                                // [K, rows]
}

QplexMixerImpl::QplexMixerImpl(const MixerOptions& o) : options_(o) {
  TORCH_CHECK(o.state_dim > 0, "qplex mixer needs a state (state_parts is empty)");
  const int64_t He = o.hypernet_embed, n = o.n_agents, K = o.num_kernel;
  state_in_ = register_module("state_in", torch::nn::Linear(o.state_dim, 2 * He));
  w_out_ = register_module("w_out", torch::nn::Linear(He, n));
  v_out_ = register_module("v_out", torch::nn::Linear(He, n));
  key_ = register_module("key", torch::nn::Linear(o.state_dim, K));
  agents_ = register_module("agents", torch::nn::Linear(o.state_dim, K * n));
  action_ = register_module("action", torch::nn::Linear(o.state_dim + n * o.n_actions, K * n));
}

torch::Tensor QplexMixerImpl::advantage_weights(const torch::Tensor& state,
                                                const torch::Tensor& actions) {
  const int64_t rows = state.size(0), n = options_.n_agents, K = options_.num_kernel;
  const torch::Tensor key = torch::abs(key_->forward(state)).view({rows, K, 1}) + 1e-10;
  const torch::Tensor agents = torch::sigmoid(agents_->forward(state)).view({rows, K, n});
  const torch::Tensor action =
      torch::sigmoid(action_->forward(torch::cat({state, actions}, 1))).view({rows, K, n});
  return (key * agents * action).sum(1);  // [rows, n]
}

torch::Tensor QplexMixerImpl::forward(const MixerInput& in) {
  const int64_t He = options_.hypernet_embed;
  const auto parts = state_in_->forward(in.state).split_with_sizes({He, He}, 1);
  const torch::Tensor w = torch::abs(w_out_->forward(torch::relu(parts[0]))) + 1e-10;  // [rows, n]
  const torch::Tensor v = v_out_->forward(torch::relu(parts[1]));                      // [rows, n]
  const torch::Tensor q = w * in.q + v;  // [K, rows, n]
  torch::Tensor q_tot = q.sum(-1);
  if (in.q_max.defined()) {
    const torch::Tensor q_max = w * in.q_max + v;
    const torch::Tensor adv_q = (q - q_max).detach();
    const torch::Tensor lambda = advantage_weights(in.state, in.actions);  // [rows, n]
    q_tot = q_tot + (adv_q * (lambda - 1.0)).sum(-1);
  }
  return q_tot;
}

namespace {
using MixerFactory = std::function<std::shared_ptr<MixerImpl>(const MixerOptions&)>;
const std::map<std::string, MixerFactory>& mixer_registry() {
  static const std::map<std::string, MixerFactory> registry = {
      {"vdn", [](const MixerOptions&) { return std::make_shared<VdnMixerImpl>(); }},
      {"qmix", [](const MixerOptions& o) { return std::make_shared<QmixMixerImpl>(o); }},
      {"qplex", [](const MixerOptions& o) { return std::make_shared<QplexMixerImpl>(o); }},
  };
  return registry;
}
}  // namespace

std::vector<std::string> mixer_kinds() {
  std::vector<std::string> out;
  for (const auto& [name, f] : mixer_registry()) out.push_back(name);
  return out;
}

std::shared_ptr<MixerImpl> make_mixer(const MixerOptions& o) {
  const auto it = mixer_registry().find(o.kind);
  if (it == mixer_registry().end()) {
    throw std::invalid_argument("unknown mixer '" + o.kind + "' (known: " + join(mixer_kinds()) +
                                ")");
  }
  return it->second(o);
}

std::shared_ptr<MixerImpl> clone_mixer(const std::shared_ptr<MixerImpl>& mixer,
                                       const MixerOptions& o) {
  auto copy = make_mixer(o);
  const auto params = mixer->parameters();
  if (!params.empty()) copy->to(params.front().device());
  copy_module_state(*mixer, *copy);
  return copy;
}

}  // namespace areq
