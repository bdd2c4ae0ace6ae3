// Packed (step, episode) cells of a replay batch (DESIGN §6; docs/benchmarks.md, "Packed
// episodes").
#include "learn/step_cells.h"

#include <algorithm>
#include <numeric>

namespace areq {

std::vector<int64_t> StepCells::rows_per_step(int64_t n_agents) const {
  std::vector<int64_t> rows;
  for (int64_t e : per_step) rows.push_back(e * n_agents);
  return rows;
}

namespace {
torch::Tensor long_tensor(const std::vector<int64_t>& values) {
  return torch::tensor(values, torch::kLong);
}
}  // namespace

torch::Tensor StepCells::time_major_index(int64_t shift) const {
  std::vector<int64_t> index(step.size());
  for (size_t c = 0; c < step.size(); ++c) index[c] = (step[c] + shift) * batch_size + episode[c];
  return long_tensor(index);
}

torch::Tensor StepCells::episode_index() const { return long_tensor(episode); }

torch::Tensor StepCells::step_index(int64_t shift) const {
  std::vector<int64_t> index(step.size());
  for (size_t c = 0; c < step.size(); ++c) index[c] = step[c] + shift;
  return long_tensor(index);
}

StepCells rectangle_cells(int64_t batch_size, int64_t steps) {
  StepCells cells;
  cells.batch_size = batch_size;
  cells.steps = steps;
  cells.per_step.assign(static_cast<size_t>(steps), batch_size);
  for (int64_t t = 0; t < steps; ++t)
    for (int64_t b = 0; b < batch_size; ++b) {
      cells.step.push_back(t);
      cells.episode.push_back(b);
    }
  return cells;
}

StepCells packed_cells(const std::vector<int64_t>& lengths, int64_t steps, int64_t extra) {
  const int64_t B = static_cast<int64_t>(lengths.size());
  std::vector<int64_t> order(static_cast<size_t>(B));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int64_t a, int64_t b) { return lengths[a] > lengths[b]; });
  StepCells cells;
  cells.batch_size = B;
  cells.steps = steps;
  for (int64_t t = 0; t < steps; ++t) {
    int64_t running = 0;
    for (int64_t b : order) {
      if (t >= std::min(lengths[b] + extra, steps)) break;  // longest first: the rest end too
      cells.step.push_back(t);
      cells.episode.push_back(b);
      ++running;
    }
    cells.per_step.push_back(running);
  }
  cells.rectangle = cells.count() == B * steps;
  if (cells.rectangle) return rectangle_cells(B, steps);
  return cells;
}

std::vector<int64_t> episode_lengths(const torch::Tensor& filled) {
  const torch::Tensor sums =
      filled.to(torch::kCPU, torch::kFloat64).sum(1).round().to(torch::kLong);
  return std::vector<int64_t>(sums.data_ptr<int64_t>(), sums.data_ptr<int64_t>() + sums.numel());
}

}  // namespace areq
