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
  // Rows [start, start + length) of every field (views, no copies): with time-major rows of R
  // per step, narrow_rows(t * R, R) is step t and narrow_rows(0, steps * R) the first steps.
  ObsBatch narrow_rows(int64_t start, int64_t length) const {
    auto cut = [&](const torch::Tensor& x) { return x.defined() ? x.narrow(0, start, length) : x; };
    return ObsBatch{cut(local_map), cut(local_goals), cut(goal_count), cut(goal_dist), cut(extra)};
  }
  // The rows `index` (int64) of every field, in that order (copies).
  ObsBatch index_rows(const torch::Tensor& index) const {
    auto pick = [&](const torch::Tensor& x) { return x.defined() ? x.index_select(0, index) : x; };
    return ObsBatch{pick(local_map), pick(local_goals), pick(goal_count), pick(goal_dist),
                    pick(extra)};
  }
};

}  // namespace areq
