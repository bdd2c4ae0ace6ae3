// Builds network inputs (ObsBatch, mixer state) from replay batches and from EnvPool buffers
// (DESIGN §2-4): time-major rows, optional one-hot agent id / last action, state parts.
#pragma once

#include <string>
#include <vector>

#include "env/env_pool.h"
#include "learn/episode_buffer.h"
#include "learn/step_cells.h"
#include "nn/obs_batch.h"

namespace areq {

struct ObsFeatures {
  bool agent_id = false;
  bool last_action = false;
  int64_t n_agents = 1;
  int64_t n_actions = 5;
  int64_t extra_dim() const { return (agent_id ? n_agents : 0) + (last_action ? n_actions : 0); }
};

// Rows (T+1, B, n) from a batch [B, T+1, ...]. The last action at t is actions[t-1] (zeros at 0).
ObsBatch obs_from_batch(const EpisodeBatch& batch, const ObsFeatures& features);

// Rows (cell, n) of the given cells (learn/step_cells.h) from a batch [B, T+1, ...], gathered
// straight from the batch's layout: the same rows as obs_from_batch's (t * B + b) * n + i.
ObsBatch obs_from_cells(const EpisodeBatch& batch, const ObsFeatures& features,
                        const StepCells& cells);

// Rows (B, n) from the pool's current buffers; last_actions [B, n] int64 (-1: none).
ObsBatch obs_from_pool(const PoolBuffers& buffers, const EnvSpec& spec,
                       const torch::Tensor& last_actions, const ObsFeatures& features,
                       const torch::Device& device);

// The state parts a mixer sees: `geodesic` (first n*g entries) and/or `map` (the rest), in that
// order, along the last dimension.
torch::Tensor select_state(const torch::Tensor& state, const EnvSpec& spec,
                           const std::vector<std::string>& parts);
int64_t selected_state_dim(const EnvSpec& spec, const std::vector<std::string>& parts);

}  // namespace areq
