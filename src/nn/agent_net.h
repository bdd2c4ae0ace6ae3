// An agent network (DESIGN §3): an observation embedder followed by the batched ensemble of
// FC+GRU+FC Q heads, parameters shared by all agents. Output: N ensemble members' Q-values.
// Kinds (registry below): `attention` (AREQ), `fc` (AREQ-wo-atten), `rnn` (pymarl's agent).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "nn/embedders.h"
#include "nn/ensemble_head.h"

namespace areq {

struct AgentNetOptions {
  std::string kind = "attention";
  int64_t fov = 11;
  int64_t max_local_goals = 16;
  int64_t goal_dist_dim = 8;
  int64_t extra_dim = 0;
  int64_t embed_dim = 64;
  bool map_goals = false;  // EmbedderOptions::map_goals
  int64_t members = 1;     // N
  int64_t hidden_dim = 64;
  int64_t n_actions = 5;
};

class AgentNetImpl : public torch::nn::Module {
 public:
  explicit AgentNetImpl(const AgentNetOptions& options);

  // Rows time-major (steps, R); h [N, R, hidden] is advanced to the last step.
  // Returns Q [N, steps * R, n_actions].
  torch::Tensor forward(const ObsBatch& obs, int64_t steps, torch::Tensor& h);
  // The same with rows_per_step[t] rows at step t, non-increasing (packed episodes, DESIGN §6):
  // step t's rows follow the earlier steps' rows, and are the first rows_per_step[t] rows of h.
  torch::Tensor forward(const ObsBatch& obs, const std::vector<int64_t>& rows_per_step,
                        torch::Tensor& h);
  // Q of member k only on the rows rows_per_member[k] of each step's rows (ascending indices;
  // step t reads those below rows_per_step[t]), from a zero hidden state; +inf elsewhere; no
  // gradients (EnsembleHead::forward_rows). [N, obs rows, n_actions].
  torch::Tensor forward_rows(const ObsBatch& obs, const std::vector<int64_t>& rows_per_step,
                             const std::vector<torch::Tensor>& rows_per_member);
  torch::Tensor initial_hidden(int64_t rows_per_step) const {
    return head_->initial_hidden(rows_per_step);
  }
  const AgentNetOptions& options() const { return options_; }

 private:
  AgentNetOptions options_;
  std::shared_ptr<EmbedderImpl> embedder_;
  EnsembleHead head_{nullptr};
};
TORCH_MODULE(AgentNet);

// The registry of embedder kinds (STYLE 3): name -> factory. Unknown names are an error listing
// the known ones.
using EmbedderFactory = std::function<std::shared_ptr<EmbedderImpl>(const EmbedderOptions&)>;
std::vector<std::string> agent_kinds();
std::shared_ptr<EmbedderImpl> make_embedder(const std::string& kind,
                                            const EmbedderOptions& options);

// A deep copy (the target network): same options, parameters and buffers copied, no storage
// shared with `net`.
AgentNet clone_agent_net(const AgentNet& net);

// Copies every parameter and buffer of `from` into `to` (same architecture), without gradients.
void copy_module_state(const torch::nn::Module& from, torch::nn::Module& to);

}  // namespace areq
