// Observation embedders (paper §5.1 eq. 4, fig. 2a; DESIGN §3).
#include "nn/embedders.h"

#include <cmath>

#include "nn/table_attention.h"

namespace areq {

namespace {
int64_t conv_side(int64_t fov) { return (fov - 3) / 2 + 1; }
constexpr int64_t kConvChannels = 16;
}  // namespace

void local_goal_cells(const ObsBatch& obs, int64_t fov, torch::Tensor& index,
                      torch::Tensor& valid) {
  const int64_t F = fov, R = F / 2;
  const int64_t L = obs.rows() > 0 ? obs.goal_count.max().item<int64_t>() : 0;
  const torch::Tensor goals = obs.local_goals.narrow(1, 0, L);
  const torch::Tensor cell = torch::round(goals * static_cast<double>(R)).to(torch::kLong) + R;
  valid = torch::arange(L, obs.goal_count.options()).unsqueeze(0) < obs.goal_count.unsqueeze(1);
  index = torch::where(valid, cell.select(2, 0) * F + cell.select(2, 1),
                       torch::zeros_like(valid, torch::kLong));
}

torch::Tensor local_goal_plane(const ObsBatch& obs, int64_t fov) {
  torch::Tensor index, valid;
  local_goal_cells(obs, fov, index, valid);
  // Padding rows point at cell 0 with weight 0, so counting (not setting) keeps them out.
  return torch::zeros({obs.rows(), fov * fov}, index.options())
      .scatter_add_(1, index, valid.to(torch::kLong))
      .gt(0);
}

LocalMapEncoderImpl::LocalMapEncoderImpl(const EmbedderOptions& o)
    : fov_(o.fov), map_goals_(o.map_goals) {
  conv_ = register_module(
      "conv",
      torch::nn::Conv2d(torch::nn::Conv2dOptions(map_goals_ ? 3 : 2, kConvChannels, 3).stride(2)));
  const int64_t side = conv_side(o.fov);
  fc_ = register_module("fc",
                        torch::nn::Linear(kConvChannels * side * side + o.extra_dim, o.embed_dim));
}

torch::Tensor LocalMapEncoderImpl::forward(const ObsBatch& obs) {
  torch::Tensor map = obs.local_map;
  if (map_goals_) {
    const torch::Tensor goals =
        local_goal_plane(obs, fov_).to(map.dtype()).view({obs.rows(), 1, fov_, fov_});
    map = torch::cat({map, goals}, 1);
  }
  torch::Tensor x = torch::relu(conv_->forward(map)).flatten(1);
  if (obs.extra.defined()) x = torch::cat({x, obs.extra}, 1);
  return torch::relu(fc_->forward(x));
}

AttentionEmbedderImpl::AttentionEmbedderImpl(const EmbedderOptions& o) : options_(o) {
  const int64_t d = o.embed_dim, N = o.members;
  local_map_ = register_module("local_map", LocalMapEncoder(o));
  goal_token_ = register_module("goal_token", torch::nn::Linear(2, d));
  goal_dist_ = register_module("goal_dist", torch::nn::Linear(o.goal_dist_dim, d));
  query_ =
      register_module("query", torch::nn::Linear(torch::nn::LinearOptions(d, N * d).bias(false)));
  key_ = register_module("key", torch::nn::Linear(torch::nn::LinearOptions(d, N * d).bias(false)));
  value_ =
      register_module("value", torch::nn::Linear(torch::nn::LinearOptions(d, N * d).bias(false)));
  // Offset of FOV cell (y, x) from the agent, divided by R exactly as the env writes it.
  const int64_t F = o.fov, R = F / 2;
  torch::Tensor offsets = torch::empty({F * F, 2});
  auto acc = offsets.accessor<float, 2>();
  for (int64_t y = 0; y < F; ++y)
    for (int64_t x = 0; x < F; ++x) {
      acc[y * F + x][0] = static_cast<float>(y - R) / static_cast<float>(R);
      acc[y * F + x][1] = static_cast<float>(x - R) / static_cast<float>(R);
    }
  offsets_ = register_buffer("offsets", offsets);
}

Embedding AttentionEmbedderImpl::forward(const ObsBatch& obs) { return embed(obs, {}); }

Embedding AttentionEmbedderImpl::forward_projected(const ObsBatch& obs,
                                                   const torch::Tensor& member_weight) {
  TORCH_CHECK(member_weight.dim() == 3 && member_weight.size(0) == options_.members &&
                  member_weight.size(1) == options_.embed_dim,
              "AttentionEmbedder: member weight ", member_weight.sizes(), " is not [",
              options_.members, ", ", options_.embed_dim, ", hidden]");
  return embed(obs, member_weight);
}

Embedding AttentionEmbedderImpl::embed(const ObsBatch& obs, const torch::Tensor& member_weight) {
  const int64_t M = obs.rows(), d = options_.embed_dim, N = options_.members;
  const bool fold = member_weight.defined();
  const int64_t dv = fold ? member_weight.size(2) : d;  // width of the values (and the output)
  const double scale = 1.0 / std::sqrt(static_cast<double>(d));
  const torch::Tensor e_lm = local_map_->forward(obs);                         // [M, d]
  const torch::Tensor e_gd = torch::relu(goal_dist_->forward(obs.goal_dist));  // [M, d]
  // A goal token's embedding depends only on its offset, one of the T FOV cells: embed and
  // project the T possible tokens once per call into key and value tables, and let every row
  // attend over its own tokens read from them (nn/table_attention.h). The query projection is
  // folded into the key table, so the query is e_lm itself:
  //   score^h[m, t] = (Wq^h e_lm[m]) . (Wk^h e_tok[t]) = e_lm[m] . key_table^h[t],
  //   key_table^h = e_tok (Wk^h)^T Wq^h  ([T, d], computed once per call);
  //   score^h_gd[m] = (e_lm[m] (Wq^h)^T Wk^h) . e_gd[m].
  const torch::Tensor wq = query_->weight.view({N, d, d});  // [N, out, in]
  const torch::Tensor wk = key_->weight.view({N, d, d});
  const torch::Tensor wv = value_->weight.view({N, d, d});
  const torch::Tensor qk = torch::bmm(wq.transpose(1, 2), wk);  // [N, d, d]
  const torch::Tensor score_gd =
      (torch::mm(e_lm, qk.permute({1, 0, 2}).reshape({d, N * d})).view({M, N, d}) *
       e_gd.unsqueeze(1))
          .sum(-1, /*keepdim=*/true) *
      scale;  // [M, N, 1]
  // Value map per head, [N, d_in, dv]: (Wv^h)^T, times W^h when folding.
  const torch::Tensor value_map =
      fold ? torch::bmm(wv.transpose(1, 2), member_weight) : wv.transpose(1, 2);
  const torch::Tensor v_gd =
      torch::mm(e_gd, value_map.permute({1, 0, 2}).reshape({d, N * dv})).view({M, N, dv});
  torch::Tensor index, valid;
  goal_token_index(obs, index, valid);
  const int64_t L = index.size(1);
  if (L == 0) {  // no local goal anywhere in the batch: e_gd is every row's only token
    return Embedding{e_lm, v_gd.permute({1, 0, 2}), fold};
  }
  const torch::Tensor e_tok = torch::relu(goal_token_->forward(offsets_));  // [T, d]
  const torch::Tensor k_tok = torch::matmul(wk, e_tok.t());                 // [N, d, T]
  const torch::Tensor key_table = torch::bmm(wq.transpose(1, 2), k_tok).transpose(1, 2);
  const torch::Tensor value_table =
      torch::matmul(e_tok, value_map);  // [T, d] x [N, d, dv] -> [N, T, dv]
  const torch::Tensor e_goal = table_attention(e_lm, key_table, value_table, score_gd.squeeze(-1),
                                               v_gd, index, obs.goal_count, scale);
  return Embedding{e_lm, e_goal, fold};  // e_goal: [N, M, dv]
}

FcEmbedderImpl::FcEmbedderImpl(const EmbedderOptions& o) : options_(o) {
  local_map_ = register_module("local_map", LocalMapEncoder(o));
  fc_ =
      register_module("fc", torch::nn::Linear(o.embed_dim + 2 * o.max_local_goals + o.goal_dist_dim,
                                              o.members * o.embed_dim));
}

Embedding FcEmbedderImpl::forward(const ObsBatch& obs) {
  const int64_t M = obs.rows(), d = options_.embed_dim, N = options_.members;
  const torch::Tensor e_lm = local_map_->forward(obs);
  const torch::Tensor x = torch::cat({e_lm, obs.local_goals.reshape({M, -1}), obs.goal_dist}, 1);
  const torch::Tensor members = torch::relu(fc_->forward(x)).view({M, N, d}).permute({1, 0, 2});
  return Embedding{e_lm, members};
}

int64_t FlatEmbedderImpl::shared_dim() const {
  return 2 * options_.fov * options_.fov + 2 * options_.max_local_goals + options_.goal_dist_dim +
         options_.extra_dim;
}

Embedding FlatEmbedderImpl::forward(const ObsBatch& obs) {
  const int64_t M = obs.rows();
  std::vector<torch::Tensor> parts = {obs.local_map.reshape({M, -1}),
                                      obs.local_goals.reshape({M, -1}), obs.goal_dist};
  if (obs.extra.defined()) parts.push_back(obs.extra);
  return Embedding{torch::cat(parts, 1), torch::Tensor()};
}

}  // namespace areq
