// Observation embedders, the first half of an agent network (paper §5.1, fig. 2a; DESIGN §3).
// Each turns an ObsBatch into the inputs of the ensemble heads: a part every member sees
// (`shared`, [M, shared_dim]) and a part per member (`member`, [N, M, member_dim]).
//  - attention (AREQ): e_lm from a small CNN is the query; the local-goal tokens and the
//    goal-distribution token give keys and values; head h's output is member h's input, and
//    e_lm is shared, so member h sees e^h = [e_lm, e_goal^h] (eq. 4).
//  - fc (AREQ-wo-atten): the same inputs through fully-connected layers into N embeddings.
//  - flat (pymarl's rnn agent): the flattened observation, shared by every member.
#pragma once

#include <torch/torch.h>

#include "nn/obs_batch.h"

namespace areq {

struct Embedding {
  torch::Tensor shared;  // [M, shared_dim] or undefined
  torch::Tensor member;  // [N, M, member_dim] or undefined; [N, M, hidden] when projected
  // True when `member` is already the heads' member input layer applied (member W_in_member):
  // the embedder folded the layer into a linear map it computes anyway.
  bool member_projected = false;
};

struct EmbedderOptions {
  int64_t fov = 11;
  int64_t max_local_goals = 16;
  int64_t goal_dist_dim = 8;  // EnvSpec::goal_dist_size(): 8 sectors + optional extras
  int64_t extra_dim = 0;      // one-hot id / last action width
  int64_t embed_dim = 64;     // d
  // The local-map CNN also reads the local goals, drawn as a third channel (1 at each shown
  // goal's cell), so that walls and goals meet in one layer (not in the paper, whose local map
  // holds obstacles and agents and whose goals enter only as attention tokens).
  bool map_goals = false;
  int64_t members = 1;  // N (= attention heads)
};

class EmbedderImpl : public torch::nn::Module {
 public:
  virtual Embedding forward(const ObsBatch& obs) = 0;
  // The same embedding with the heads' member input layer `member_weight` ([N, member_dim,
  // hidden]) folded in where that is exact and cheaper; the default does not fold.
  virtual Embedding forward_projected(const ObsBatch& obs, const torch::Tensor& member_weight) {
    (void)member_weight;
    return forward(obs);
  }
  virtual int64_t shared_dim() const = 0;
  virtual int64_t member_dim() const = 0;
};

// FOV cell index (y * fov + x) of each local-goal row, [M, L] int64 with L = the batch's largest
// goal count; rows past a row's count hold 0 and are false in `valid` [M, L].
void local_goal_cells(const ObsBatch& obs, int64_t fov, torch::Tensor& index, torch::Tensor& valid);
// [M, fov*fov] true where the row has a (shown) local goal at that offset of the FOV.
torch::Tensor local_goal_plane(const ObsBatch& obs, int64_t fov);

// The local-map CNN shared by the attention and fc embedders: conv 3x3 stride 2 (2 -> 16
// channels; 3 -> 16 with map_goals, the goal plane as the third channel), ReLU, FC to d (with the
// extra features appended), ReLU.
class LocalMapEncoderImpl : public torch::nn::Module {
 public:
  explicit LocalMapEncoderImpl(const EmbedderOptions& options);
  torch::Tensor forward(const ObsBatch& obs);

 private:
  int64_t fov_ = 11;
  bool map_goals_ = false;
  torch::nn::Conv2d conv_{nullptr};
  torch::nn::Linear fc_{nullptr};
};
TORCH_MODULE(LocalMapEncoder);

class AttentionEmbedderImpl : public EmbedderImpl {
 public:
  explicit AttentionEmbedderImpl(const EmbedderOptions& options);
  Embedding forward(const ObsBatch& obs) override;
  // Head h's output is linear in the values, so its input layer W^h folds into them:
  // e_goal^h W^h = sum_l a_l (V^h W^h)[l] + a_gd (e_gd (Wv^h)^T W^h); the value tables shrink or
  // grow to the hidden width and one [M, d] x [d, N*hidden] GEMM replaces two.
  Embedding forward_projected(const ObsBatch& obs, const torch::Tensor& member_weight) override;
  int64_t shared_dim() const override { return options_.embed_dim; }
  int64_t member_dim() const override { return options_.embed_dim; }

  // local_goal_cells and local_goal_plane with this embedder's FOV.
  void goal_token_index(const ObsBatch& obs, torch::Tensor& index, torch::Tensor& valid) const {
    local_goal_cells(obs, options_.fov, index, valid);
  }
  torch::Tensor goal_token_mask(const ObsBatch& obs) const {
    return local_goal_plane(obs, options_.fov);
  }

 private:
  EmbedderOptions options_;
  LocalMapEncoder local_map_{nullptr};
  torch::nn::Linear goal_token_{nullptr}, goal_dist_{nullptr};
  torch::nn::Linear query_{nullptr}, key_{nullptr}, value_{nullptr};
  torch::Tensor offsets_;  // [fov*fov, 2]: every FOV offset, as the env encodes it

  Embedding embed(const ObsBatch& obs, const torch::Tensor& member_weight);
};

class FcEmbedderImpl : public EmbedderImpl {
 public:
  explicit FcEmbedderImpl(const EmbedderOptions& options);
  Embedding forward(const ObsBatch& obs) override;
  int64_t shared_dim() const override { return options_.embed_dim; }
  int64_t member_dim() const override { return options_.embed_dim; }

 private:
  EmbedderOptions options_;
  LocalMapEncoder local_map_{nullptr};
  torch::nn::Linear fc_{nullptr};
};

class FlatEmbedderImpl : public EmbedderImpl {
 public:
  explicit FlatEmbedderImpl(const EmbedderOptions& options) : options_(options) {}
  Embedding forward(const ObsBatch& obs) override;
  int64_t shared_dim() const override;
  int64_t member_dim() const override { return 0; }

 private:
  EmbedderOptions options_;
};

}  // namespace areq
