// The ensemble of Q-function heads of AREQ (paper §5.1-5.2, fig. 2c; DESIGN §3): member k is
// FC -> ReLU -> GRU -> FC -> Q-values on its own embedding e^k. All N members are computed
// together as batched matrix products with the member as the batch dimension; the input
// projection and the output layer run over all time steps at once, only the GRU recurrence
// steps through time.
#pragma once

#include <torch/torch.h>

namespace areq {

struct EnsembleHeadOptions {
  int64_t members = 1;      // N
  int64_t shared_dim = 0;   // width of the input every member sees (0: none)
  int64_t member_dim = 0;   // width of each member's own input (0: none)
  int64_t hidden_dim = 64;  // FC and GRU width
  int64_t n_actions = 5;
};

class EnsembleHeadImpl : public torch::nn::Module {
 public:
  explicit EnsembleHeadImpl(const EnsembleHeadOptions& options);

  // shared: [T * R, shared_dim] or undefined; member: [N, T * R, member_dim] or undefined;
  // rows time-major, R rows per time step. h: [N, R, hidden], replaced by the final state.
  // Returns Q [N, T * R, n_actions].
  torch::Tensor forward(const torch::Tensor& shared, const torch::Tensor& member, int64_t steps,
                        torch::Tensor& h);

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
