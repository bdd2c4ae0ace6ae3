// The ensemble of Q-function heads of AREQ (paper §5.1-5.2, fig. 2c; DESIGN §3): member k is
// FC -> ReLU -> GRU -> FC -> Q-values on its own embedding e^k. All N members are computed
// together as batched matrix products with the member as the batch dimension; the input
// projection and the output layer run over all time steps at once, only the GRU recurrence
// steps through time.
#pragma once

#include <torch/torch.h>

#include <vector>

namespace areq {

struct EnsembleHeadOptions {
  int64_t members = 1;      // N
  int64_t shared_dim = 0;   // width of the input every member sees (0: none)
  int64_t member_dim = 0;   // width of each member's own input (0: none)
  int64_t hidden_dim = 64;  // FC and GRU width
  int64_t n_actions = 5;
};

// The batched GRU recurrence of N members over `steps` steps of R rows (PyTorch's GRU equations,
// gate order r, z, n): gates_x [N, steps*R, 3H] (input projections without their bias), b_ih
// [N, 1, 3H] (added inside the loop, so its gradient is summed there too), h0 [N, R, H], w_hh
// [N, H, 3H], b_hh [N, 1, 3H]. Returns every step's hidden state [N, steps*R, H]; h0 is
// replaced by the last one.
//
// When gradients are needed it runs as one autograd node with a hand-written backward: the
// per-step work in backward is one batched GEMM (the hidden-state gradient), and the gradient of
// w_hh is one GEMM over all steps at the end, instead of two small GEMMs and ~20 autograd nodes
// per step.
torch::Tensor gru_sequence(const torch::Tensor& gates_x, const torch::Tensor& b_ih,
                           torch::Tensor& h, const torch::Tensor& w_hh, const torch::Tensor& b_hh,
                           int64_t steps);
// The same with a different number of rows at each step (packed episodes, DESIGN §6): step t
// advances the first rows_per_step[t] rows of h (non-increasing over t), and its rows of
// gates_x and of the result follow the earlier steps' rows, so gates_x and the result have
// sum(rows_per_step) rows. A row that a step leaves out keeps its state: h ends as each row's
// state after its own last step.
torch::Tensor gru_sequence(const torch::Tensor& gates_x, const torch::Tensor& b_ih,
                           torch::Tensor& h, const torch::Tensor& w_hh, const torch::Tensor& b_hh,
                           const std::vector<int64_t>& rows_per_step);
// steps copies of rows: the layout of `steps` steps of `rows` rows each.
std::vector<int64_t> uniform_steps(int64_t steps, int64_t rows);
// The same recurrence written with plain autograd ops (reference for tests and benchmarks).
torch::Tensor gru_sequence_autograd(const torch::Tensor& gates_x, const torch::Tensor& b_ih,
                                    torch::Tensor& h, const torch::Tensor& w_hh,
                                    const torch::Tensor& b_hh, int64_t steps);

class EnsembleHeadImpl : public torch::nn::Module {
 public:
  explicit EnsembleHeadImpl(const EnsembleHeadOptions& options);

  // shared: [T * R, shared_dim] or undefined; member: [N, T * R, member_dim] or undefined;
  // rows time-major, R rows per time step. h: [N, R, hidden], replaced by the final state.
  // Returns Q [N, T * R, n_actions].
  // With member_projected, `member` is [N, T * R, hidden]: the member input layer already applied
  // (the embedder folded member_weight() into its own projection).
  torch::Tensor forward(const torch::Tensor& shared, const torch::Tensor& member, int64_t steps,
                        torch::Tensor& h, bool member_projected = false);
  // The same with rows_per_step[t] rows at step t (gru_sequence's packed layout): h [N, R, hidden]
  // with R >= rows_per_step[0].
  torch::Tensor forward(const torch::Tensor& shared, const torch::Tensor& member,
                        const std::vector<int64_t>& rows_per_step, torch::Tensor& h,
                        bool member_projected = false);
  // The same Q-values computed only where they are needed: member k on the rows
  // rows_per_member[k] (int64 indices into a step's rows, ascending) of every step, from a zero
  // hidden state; every other entry of the result is +inf. No gradients (for the target network,
  // whose member k is read only for the agents in its subsets, eq. 6). Step t has
  // rows_per_step[t] rows (the packed layout), and member k reads those of its rows below that.
  torch::Tensor forward_rows(const torch::Tensor& shared, const torch::Tensor& member,
                             const std::vector<int64_t>& rows_per_step,
                             const std::vector<torch::Tensor>& rows_per_member,
                             bool member_projected = false);
  // The member part of the input layer, [N, member_dim, hidden] (undefined without one).
  const torch::Tensor& member_weight() const { return w_in_member_; }

  torch::Tensor initial_hidden(int64_t rows_per_step) const;
  const EnsembleHeadOptions& options() const { return options_; }

 private:
  EnsembleHeadOptions options_;
  torch::Tensor w_in_shared_, w_in_member_, b_in_;  // [S, N*H], [N, P, H], [N, 1, H]
  torch::Tensor w_ih_, b_ih_, w_hh_, b_hh_;         // [N, H, 3H], [N, 1, 3H] (gates r, z, n)
  torch::Tensor w_out_, b_out_;                     // [N, H, A], [N, 1, A]
};
TORCH_MODULE(EnsembleHead);

}  // namespace areq
