// Network inputs from replay batches and pool buffers (DESIGN §2-4).
#include "learn/obs_tensors.h"

#include <algorithm>

namespace areq {

namespace {

torch::Tensor extra_features(const torch::Tensor& last_actions,  // [..., n] int64, -1 = none
                             const ObsFeatures& f) {
  std::vector<torch::Tensor> parts;
  const auto opts = torch::TensorOptions().dtype(torch::kFloat32).device(last_actions.device());
  if (f.agent_id) {
    std::vector<int64_t> shape(last_actions.sizes().begin(), last_actions.sizes().end());
    shape.push_back(f.n_agents);
    parts.push_back(torch::eye(f.n_agents, opts).expand(shape));
  }
  if (f.last_action) {
    const torch::Tensor valid = last_actions.ge(0);
    const torch::Tensor one_hot =
        torch::one_hot(last_actions.clamp_min(0), f.n_actions).to(torch::kFloat32);
    parts.push_back(one_hot * valid.unsqueeze(-1).to(torch::kFloat32));
  }
  return torch::cat(parts, -1);
}

}  // namespace

ObsBatch obs_from_batch(const EpisodeBatch& b, const ObsFeatures& f) {
  auto rows = [](const torch::Tensor& x, std::vector<int64_t> tail) {
    std::vector<int64_t> shape = {-1};
    shape.insert(shape.end(), tail.begin(), tail.end());
    return x.transpose(0, 1).reshape(shape);
  };
  ObsBatch obs;
  const int64_t F = b.local_map.size(-1), K = b.local_goals.size(-2);
  obs.local_map = rows(b.local_map, {2, F, F});
  obs.local_goals = rows(b.local_goals, {K, 2});
  obs.goal_count = rows(b.goal_count, {});
  obs.goal_dist = rows(b.goal_dist, {b.goal_dist.size(-1)});
  if (f.extra_dim() > 0) {
    // last action at step t (time-major [T+1, B, n]): -1 at t = 0, actions[t-1] after.
    const torch::Tensor actions = b.actions.transpose(0, 1);  // [T, B, n]
    const torch::Tensor last =
        torch::cat({torch::full_like(actions.narrow(0, 0, 1), -1), actions}, 0);
    obs.extra = extra_features(last, f).reshape({obs.local_map.size(0), -1});
  }
  return obs;
}

ObsBatch obs_from_cells(const EpisodeBatch& b, const ObsFeatures& f, const StepCells& cells) {
  const torch::Device device = b.actions.device();
  const torch::Tensor episode = cells.episode_index().to(device);
  const torch::Tensor step = cells.step_index().to(device);
  const int64_t rows = cells.count() * b.actions.size(2);
  auto gather = [&](const torch::Tensor& x) {  // [B, T+1, n, ...] -> [cells * n, ...]
    std::vector<int64_t> shape = {rows};
    shape.insert(shape.end(), x.sizes().begin() + 3, x.sizes().end());
    return x.index({episode, step}).reshape(shape);
  };
  ObsBatch obs;
  obs.local_map = gather(b.local_map);
  obs.local_goals = gather(b.local_goals);
  obs.goal_count = gather(b.goal_count);
  obs.goal_dist = gather(b.goal_dist);
  if (f.extra_dim() > 0) {
    // last action at step t: actions[t-1], -1 at t = 0.
    const torch::Tensor first = step.eq(0).unsqueeze(1);
    const torch::Tensor last =
        b.actions.index({episode, (step - 1).clamp_min(0)}).masked_fill(first, -1);  // [cells, n]
    obs.extra = extra_features(last, f).reshape({rows, -1});
  }
  return obs;
}

ObsBatch obs_from_pool(const PoolBuffers& p, const EnvSpec& s, const torch::Tensor& last_actions,
                       const ObsFeatures& f, const torch::Device& device) {
  const int64_t rows = static_cast<int64_t>(p.local_goals_count.size());
  const int64_t F = s.fov, K = s.max_local_goals;
  auto blob = [&](const float* data, std::vector<int64_t> shape) {
    return torch::from_blob(const_cast<float*>(data), shape, torch::kFloat32)
        .to(device, false, true);
  };
  ObsBatch obs;
  obs.local_map = blob(p.local_map.data(), {rows, 2, F, F});
  obs.local_goals = blob(p.local_goals.data(), {rows, K, 2});
  obs.goal_dist = blob(p.goal_dist.data(), {rows, s.goal_dist_size()});
  obs.goal_count =
      torch::from_blob(const_cast<int32_t*>(p.local_goals_count.data()), {rows}, torch::kInt32)
          .to(device, torch::kInt64);
  if (f.extra_dim() > 0) obs.extra = extra_features(last_actions.to(device), f).reshape({rows, -1});
  return obs;
}

torch::Tensor select_state(const torch::Tensor& state, const EnvSpec& spec,
                           const std::vector<std::string>& parts) {
  const bool geo = std::find(parts.begin(), parts.end(), "geodesic") != parts.end();
  const bool map = std::find(parts.begin(), parts.end(), "map") != parts.end();
  const int64_t g = spec.state_geodesic_size(), m = spec.state_map_size();
  if (geo && map) return state;
  if (geo) return state.narrow(-1, 0, g);
  if (map) return state.narrow(-1, g, m);
  return torch::Tensor();
}

int64_t selected_state_dim(const EnvSpec& spec, const std::vector<std::string>& parts) {
  int64_t d = 0;
  for (const auto& p : parts)
    d += p == "geodesic" ? spec.state_geodesic_size() : spec.state_map_size();
  return d;
}

}  // namespace areq
