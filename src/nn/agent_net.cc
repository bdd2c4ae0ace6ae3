// Agent networks and their registry (DESIGN §3; STYLE 3).
#include "nn/agent_net.h"

#include <map>
#include <stdexcept>

#include "env/strings.h"

namespace areq {

namespace {
const std::map<std::string, EmbedderFactory>& embedder_registry() {
  static const std::map<std::string, EmbedderFactory> registry = {
      {"attention",
       [](const EmbedderOptions& o) { return std::make_shared<AttentionEmbedderImpl>(o); }},
      {"fc", [](const EmbedderOptions& o) { return std::make_shared<FcEmbedderImpl>(o); }},
      {"rnn", [](const EmbedderOptions& o) { return std::make_shared<FlatEmbedderImpl>(o); }},
  };
  return registry;
}
}  // namespace

std::vector<std::string> agent_kinds() {
  std::vector<std::string> out;
  for (const auto& [name, factory] : embedder_registry()) out.push_back(name);
  return out;
}

std::shared_ptr<EmbedderImpl> make_embedder(const std::string& kind, const EmbedderOptions& o) {
  const auto& registry = embedder_registry();
  const auto it = registry.find(kind);
  if (it == registry.end()) {
    throw std::invalid_argument("unknown agent '" + kind + "' (known: " + join(agent_kinds()) +
                                ")");
  }
  return it->second(o);
}

AgentNetImpl::AgentNetImpl(const AgentNetOptions& o) : options_(o) {
  EmbedderOptions e;
  e.fov = o.fov;
  e.max_local_goals = o.max_local_goals;
  e.goal_dist_dim = o.goal_dist_dim;
  e.extra_dim = o.extra_dim;
  e.embed_dim = o.embed_dim;
  e.map_goals = o.map_goals;
  e.members = o.members;
  embedder_ = register_module("embedder", make_embedder(o.kind, e));
  EnsembleHeadOptions h;
  h.members = o.members;
  h.shared_dim = embedder_->shared_dim();
  h.member_dim = embedder_->member_dim();
  h.hidden_dim = o.hidden_dim;
  h.n_actions = o.n_actions;
  head_ = register_module("head", EnsembleHead(h));
}

namespace {
Embedding embed(EmbedderImpl& embedder, const EnsembleHead& head, const ObsBatch& obs) {
  const torch::Tensor& w = head->member_weight();
  return w.defined() ? embedder.forward_projected(obs, w) : embedder.forward(obs);
}
}  // namespace

torch::Tensor AgentNetImpl::forward(const ObsBatch& obs, int64_t steps, torch::Tensor& h) {
  const Embedding e = embed(*embedder_, head_, obs);
  return head_->forward(e.shared, e.member, steps, h, e.member_projected);
}

torch::Tensor AgentNetImpl::forward(const ObsBatch& obs, const std::vector<int64_t>& rows_per_step,
                                    torch::Tensor& h) {
  const Embedding e = embed(*embedder_, head_, obs);
  return head_->forward(e.shared, e.member, rows_per_step, h, e.member_projected);
}

torch::Tensor AgentNetImpl::forward_rows(const ObsBatch& obs,
                                         const std::vector<int64_t>& rows_per_step,
                                         const std::vector<torch::Tensor>& rows_per_member) {
  torch::NoGradGuard no_grad;
  const Embedding e = embed(*embedder_, head_, obs);
  return head_->forward_rows(e.shared, e.member, rows_per_step, rows_per_member,
                             e.member_projected);
}

void copy_module_state(const torch::nn::Module& from, torch::nn::Module& to) {
  torch::NoGradGuard no_grad;
  const auto src = from.named_parameters(/*recurse=*/true);
  auto dst = to.named_parameters(/*recurse=*/true);
  TORCH_CHECK(src.size() == dst.size(), "copy_module_state: ", src.size(), " vs ", dst.size(),
              " parameters");
  for (const auto& item : src) dst[item.key()].copy_(item.value());
  const auto src_buffers = from.named_buffers(true);
  auto dst_buffers = to.named_buffers(true);
  for (const auto& item : src_buffers) dst_buffers[item.key()].copy_(item.value());
}

AgentNet clone_agent_net(const AgentNet& net) {
  AgentNet copy(net->options());
  const auto device = net->parameters().front().device();
  copy->to(device);
  copy_module_state(*net, *copy);
  return copy;
}

}  // namespace areq
