// FLOP counts of learner updates (see flops.h).
#include "bench/flops.h"

#include <algorithm>

#include "learn/q_learner.h"

namespace areq {

namespace {

// Forward FLOPs per row of an agent network: the embedder's layers on data (x2 when trained)
// and on activations (x3 when trained), and the heads' layers (on activations; the target
// network runs them only for the members an agent's subset reads).
struct PerRow {
  double on_data = 0, on_activations = 0, head = 0, per_forward = 0;  // per_forward: per call
};

PerRow agent_flops(const RunConfig& c, const EnvSpec& s) {
  const double d = c.embed_dim, N = c.ensemble_size, H = c.rnn_hidden_dim, A = s.n_actions;
  const double E = obs_features(c, s).extra_dim(), K = s.max_local_goals, T = s.fov_cells();
  const double side = (s.fov - 3) / 2 + 1;
  PerRow f;
  double shared = 0, member = 0;
  bool shared_is_data = false;
  if (c.agent == "rnn") {
    shared = s.local_map_size() + s.local_goals_size() + s.goal_dist_size() + E;
    shared_is_data = true;
  } else {
    f.on_data += 2.0 * 16 * side * side * (c.agent_map_goals ? 3 : 2) * 9;  // conv 3x3 -> 16
    f.on_activations += 2.0 * (16 * side * side + E) * d;                   // FC to e_lm
    shared = d;
    if (c.agent == "attention") {
      // The heads' member input layer is folded into the values (nn/embedders.h), so the values
      // are H wide and there is no member layer.
      f.on_data += 2.0 * s.goal_dist_size() * d;  // goal-distribution token embedding
      f.on_activations += 2.0 * d * N * (d + H);  // its score (e_lm Wq^T Wk . e_gd) and value
      // Scores against the row's own goal tokens (d wide) and the weighted sum of their values
      // (H wide), counted for K tokens (the most a row can show; a typical row shows fewer, so
      // this is an upper bound).
      f.on_activations += 2.0 * N * K * (d + H);
      // Once per call: the token table, its keys, Wq^T Wk, G = Wq^T K, Wv^T W_member, the values.
      f.per_forward += T * 2.0 * 2 * d + 2.0 * N * d * d * (2 * T + d) + 2.0 * N * d * d * H +
                       2.0 * T * d * N * H;
    } else {
      member = d;
      f.on_activations += 2.0 * (d + 2 * K + s.goal_dist_size()) * N * d;  // fc embedder
    }
  }
  (shared_is_data ? f.on_data : f.head) += 2.0 * shared * H * N;
  f.head += 2.0 * member * H * N;
  f.head += N * (2.0 * H * 3 * H * 2 + 2.0 * H * A);  // GRU (x and h), output layer
  return f;
}

}  // namespace

double update_gflop(const RunConfig& c, const EnvSpec& s, int64_t B, int64_t T) {
  const double n = s.n_agents, N = c.ensemble_size;
  // Online: steps 0..T-1 (T too with double Q); target: 0..T, its heads on M of N members.
  const double online_rows = double(c.double_q ? T + 1 : T) * B * n;
  const double target_rows = double(T + 1) * B * n;
  const double target_members = double(std::min(c.ensemble_subset, c.ensemble_size)) / N;
  const PerRow a = agent_flops(c, s);
  double flops = online_rows * (a.on_data * 2 + (a.on_activations + a.head) * 3) +
                 target_rows * (a.on_data + a.on_activations + a.head * target_members) +
                 a.per_forward * 4;
  const double mix_rows = double(T) * B, S = selected_state_dim(s, c.state_parts);
  const double He = c.hypernet_embed, Em = c.mixing_embed_dim, A = s.n_actions;
  if (c.mixer == "qmix") {
    const double state_layers = 2.0 * S * (2 * He + 2 * Em);
    const double hyper = 2.0 * He * Em * n + 2.0 * He * Em + 2.0 * Em;
    const double mixing = 2.0 * n * Em + 2.0 * Em;
    flops += mix_rows * (state_layers * 3 + hyper * 4 + mixing * (3 * N + 1));
  } else if (c.mixer == "qplex") {
    const double vw = 2.0 * S * 2 * He, vw2 = 2.0 * He * n * 2;
    const double lambda =
        2.0 * S * c.qplex_num_kernel * (1 + n) + 2.0 * (S + n * A) * c.qplex_num_kernel * n;
    flops += mix_rows * (vw * 3 + vw2 * 4 + lambda * 2);
  }
  return flops / 1e9;
}

double pymarl_update_gflop(const RunConfig& c, const EnvSpec& s, int64_t B, int64_t T) {
  const double agent_rows = double(T + 1) * B * s.n_agents, mix_rows = double(T) * B;
  const double n = s.n_agents, A = s.n_actions, H = c.rnn_hidden_dim;
  const double D = s.local_map_size() + s.local_goals_size() + s.goal_dist_size() + A + n;
  const double fc1 = 2.0 * D * H, rest = 2.0 * H * 3 * H * 2 + 2.0 * H * A;
  const double S = s.state_size(), He = c.hypernet_embed, Em = c.mixing_embed_dim;
  const double state_layers = 2.0 * S * (2 * He + 2 * Em);
  const double hyper = 2.0 * He * Em * n + 2.0 * He * Em + 2.0 * Em + 2.0 * n * Em + 2.0 * Em;
  return (agent_rows * (fc1 * 3 + rest * 4) + mix_rows * (state_layers * 3 + hyper * 4)) / 1e9;
}

}  // namespace areq
