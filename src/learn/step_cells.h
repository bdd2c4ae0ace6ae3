// The (step, episode) cells of a replay batch that an update computes (DESIGN §6;
// docs/benchmarks.md, "Packed episodes"). A batch of B episodes is cut to its longest, T steps;
// the others end earlier and the rest of their rows is padding that never enters the loss.
// Packed cells leave the padding out: listing the episodes longest first, those still running at
// step t are the first per_step[t] of that order, so every step's rows are a prefix of the step
// before's and the GRU recurrence needs no padding either (gru_sequence's packed layout).
#pragma once

#include <torch/torch.h>

#include <vector>

namespace areq {

struct StepCells {
  int64_t batch_size = 0;         // B
  int64_t steps = 0;              // steps covered (T for the online rows, T + 1 for the targets)
  std::vector<int64_t> per_step;  // episodes at each step, non-increasing
  std::vector<int64_t> step, episode;  // each cell's step and episode, time-major
  bool rectangle = true;               // every (step, episode): cell c is (c / B, c % B)

  int64_t count() const { return static_cast<int64_t>(step.size()); }
  // Rows of the agent network per step (per_step * n_agents).
  std::vector<int64_t> rows_per_step(int64_t n_agents) const;
  // [cells] int64: index of each cell in a [steps, B] time-major array, `shift` steps later.
  torch::Tensor time_major_index(int64_t shift = 0) const;
  // [cells] int64: each cell's episode and step (shifted), to index [B, steps, ...] tensors.
  torch::Tensor episode_index() const;
  torch::Tensor step_index(int64_t shift = 0) const;
};

// Every (step, episode) of the [steps, B] rectangle.
StepCells rectangle_cells(int64_t batch_size, int64_t steps);
// The cells (t, b) with t < min(lengths[b] + extra, steps), episodes longest first (ties in
// batch order). Rectangle cells when that is every cell.
StepCells packed_cells(const std::vector<int64_t>& lengths, int64_t steps, int64_t extra);
// Each episode's length: its filled steps (filled [B, T], any device).
std::vector<int64_t> episode_lengths(const torch::Tensor& filled);

}  // namespace areq
