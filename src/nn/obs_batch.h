// Observation tensors as the networks take them (DESIGN §2-3): one row per (time, env, agent),
// rows ordered time-major (T, B, n) so that one time step is a contiguous block of rows.
#pragma once

#include <torch/torch.h>

namespace areq {

struct ObsBatch {
  torch::Tensor local_map;    // [M, 2, fov, fov] float
  torch::Tensor local_goals;  // [M, K, 2] float: (drow / R, dcol / R), valid rows first
  torch::Tensor goal_count;   // [M] int64: valid rows of local_goals
  torch::Tensor goal_dist;    // [M, 8] float
  torch::Tensor extra;        // [M, E] float (one-hot agent id / last action) or undefined

  int64_t rows() const { return local_map.size(0); }
};

}  // namespace areq
