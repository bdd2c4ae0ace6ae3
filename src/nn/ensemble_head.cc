// Batched ensemble of FC+GRU+FC Q heads (paper fig. 2c; DESIGN §3).
#include "nn/ensemble_head.h"

#include <cmath>

namespace areq {

namespace {
// PyTorch's default Linear/GRU initialisation: U(-1/sqrt(fan_in), 1/sqrt(fan_in)).
torch::Tensor uniform(std::vector<int64_t> shape, int64_t fan_in) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(fan_in));
  return torch::empty(shape).uniform_(-bound, bound);
}
}  // namespace

EnsembleHeadImpl::EnsembleHeadImpl(const EnsembleHeadOptions& o) : options_(o) {
  TORCH_CHECK(o.members >= 1 && o.hidden_dim >= 1 && o.n_actions >= 1,
              "EnsembleHead: bad options");
  TORCH_CHECK(o.shared_dim + o.member_dim > 0, "EnsembleHead: no input");
  const int64_t N = o.members, H = o.hidden_dim, fan_in = o.shared_dim + o.member_dim;
  if (o.shared_dim > 0)
    w_in_shared_ = register_parameter("w_in_shared", uniform({o.shared_dim, N * H}, fan_in));
  if (o.member_dim > 0)
    w_in_member_ = register_parameter("w_in_member", uniform({N, o.member_dim, H}, fan_in));
  b_in_ = register_parameter("b_in", uniform({N, 1, H}, fan_in));
  w_ih_ = register_parameter("w_ih", uniform({N, H, 3 * H}, H));
  b_ih_ = register_parameter("b_ih", uniform({N, 1, 3 * H}, H));
  w_hh_ = register_parameter("w_hh", uniform({N, H, 3 * H}, H));
  b_hh_ = register_parameter("b_hh", uniform({N, 1, 3 * H}, H));
  w_out_ = register_parameter("w_out", uniform({N, H, o.n_actions}, H));
  b_out_ = register_parameter("b_out", uniform({N, 1, o.n_actions}, H));
}

torch::Tensor EnsembleHeadImpl::initial_hidden(int64_t rows_per_step) const {
  return torch::zeros({options_.members, rows_per_step, options_.hidden_dim},
                      b_in_.options().requires_grad(false));
}

torch::Tensor EnsembleHeadImpl::forward(const torch::Tensor& shared, const torch::Tensor& member,
                                        int64_t steps, torch::Tensor& h) {
  const int64_t N = options_.members, H = options_.hidden_dim;
  const int64_t rows = shared.defined() ? shared.size(0) : member.size(1);
  TORCH_CHECK(rows % steps == 0, "EnsembleHead: ", rows, " rows do not split into ", steps,
              " steps");
  const int64_t R = rows / steps;
  TORCH_CHECK(h.size(0) == N && h.size(1) == R && h.size(2) == H, "EnsembleHead: hidden ",
              h.sizes(), " does not match [", N, ", ", R, ", ", H, "]");

  // Input layer for every member and step: one GEMM for the shared part, one batched GEMM for
  // the members' own parts.
  torch::Tensor x = b_in_;
  if (shared.defined())
    x = x + torch::mm(shared, w_in_shared_).view({rows, N, H}).permute({1, 0, 2});
  if (member.defined()) x = x + torch::bmm(member, w_in_member_);
  x = torch::relu(x);                                          // [N, rows, H]
  const torch::Tensor gates_x = torch::baddbmm(b_ih_, x, w_ih_);  // [N, rows, 3H]

  // GRU recurrence (PyTorch's GRU equations), one batched GEMM per step.
  std::vector<torch::Tensor> xs = gates_x.view({N, steps, R, 3 * H}).unbind(1);
  std::vector<torch::Tensor> hs;
  hs.reserve(static_cast<size_t>(steps));
  for (int64_t t = 0; t < steps; ++t) {
    const torch::Tensor gh = torch::baddbmm(b_hh_, h, w_hh_);
    const auto xg = xs[t].chunk(3, -1);
    const auto hg = gh.chunk(3, -1);
    const torch::Tensor r = torch::sigmoid(xg[0] + hg[0]);
    const torch::Tensor z = torch::sigmoid(xg[1] + hg[1]);
    const torch::Tensor n = torch::tanh(xg[2] + r * hg[2]);
    h = n + z * (h - n);
    hs.push_back(h);
  }
  const torch::Tensor all_h = torch::stack(hs, 1).view({N, rows, H});
  return torch::baddbmm(b_out_, all_h, w_out_);  // [N, rows, A]
}

}  // namespace areq
