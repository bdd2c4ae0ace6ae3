// The hand-written backward of the batched GRU recurrence (nn/ensemble_head.h gru_sequence)
// against autograd through the same equations written with plain ops (gru_sequence_autograd).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "nn/ensemble_head.h"

namespace areq {
namespace {

struct Grads {
  torch::Tensor out, gx, bx, h0, w, b;
};

Grads run(bool custom, const torch::Tensor& gx0, const torch::Tensor& bx0, const torch::Tensor& h00,
          const torch::Tensor& w0, const torch::Tensor& b0, const torch::Tensor& upstream,
          int64_t steps) {
  torch::Tensor gx = gx0.clone().requires_grad_(true), bx = bx0.clone().requires_grad_(true);
  torch::Tensor h0 = h00.clone().requires_grad_(true);
  torch::Tensor w = w0.clone().requires_grad_(true), b = b0.clone().requires_grad_(true);
  torch::Tensor h = h0;
  const torch::Tensor out =
      custom ? gru_sequence(gx, bx, h, w, b, steps) : gru_sequence_autograd(gx, bx, h, w, b, steps);
  // A loss that uses every step's output and the final state.
  ((out * upstream).sum() + h.pow(2).sum()).backward();
  return {out.detach(), gx.grad(), bx.grad(), h0.grad(), w.grad(), b.grad()};
}

TEST(GruSequence, CustomBackwardMatchesAutograd) {
  torch::manual_seed(3);
  const int64_t N = 3, R = 5, H = 4, steps = 7;
  const torch::Tensor gx = torch::randn({N, steps * R, 3 * H}, torch::kFloat64);
  const torch::Tensor h0 = torch::randn({N, R, H}, torch::kFloat64);
  const torch::Tensor w = torch::randn({N, H, 3 * H}, torch::kFloat64) * 0.5;
  const torch::Tensor b = torch::randn({N, 1, 3 * H}, torch::kFloat64);
  const torch::Tensor bx = torch::randn({N, 1, 3 * H}, torch::kFloat64);
  const torch::Tensor upstream = torch::randn({N, steps * R, H}, torch::kFloat64);
  const Grads a = run(true, gx, bx, h0, w, b, upstream, steps);
  const Grads e = run(false, gx, bx, h0, w, b, upstream, steps);
  EXPECT_TRUE(torch::allclose(a.out, e.out, 1e-12, 1e-12));
  EXPECT_TRUE(torch::allclose(a.gx, e.gx, 1e-10, 1e-10)) << (a.gx - e.gx).abs().max();
  EXPECT_TRUE(torch::allclose(a.bx, e.bx, 1e-10, 1e-10)) << (a.bx - e.bx).abs().max();
  EXPECT_TRUE(torch::allclose(a.h0, e.h0, 1e-10, 1e-10)) << (a.h0 - e.h0).abs().max();
  EXPECT_TRUE(torch::allclose(a.w, e.w, 1e-10, 1e-10)) << (a.w - e.w).abs().max();
  EXPECT_TRUE(torch::allclose(a.b, e.b, 1e-10, 1e-10)) << (a.b - e.b).abs().max();
}

// float32 on the CPU takes the fused element-loop path; it must agree with autograd too.
TEST(GruSequence, FusedFloat32BackwardMatchesAutograd) {
  torch::manual_seed(5);
  const int64_t N = 4, R = 6, H = 8, steps = 9;
  const torch::Tensor gx = torch::randn({N, steps * R, 3 * H});
  const torch::Tensor h0 = torch::randn({N, R, H});
  const torch::Tensor w = torch::randn({N, H, 3 * H}) * 0.5;
  const torch::Tensor b = torch::randn({N, 1, 3 * H});
  const torch::Tensor bx = torch::randn({N, 1, 3 * H});
  const torch::Tensor upstream = torch::randn({N, steps * R, H});
  const Grads a = run(true, gx, bx, h0, w, b, upstream, steps);
  const Grads e = run(false, gx, bx, h0, w, b, upstream, steps);
  EXPECT_TRUE(torch::allclose(a.out, e.out, 1e-5, 1e-5)) << (a.out - e.out).abs().max();
  EXPECT_TRUE(torch::allclose(a.gx, e.gx, 1e-4, 1e-5)) << (a.gx - e.gx).abs().max();
  EXPECT_TRUE(torch::allclose(a.bx, e.bx, 1e-4, 1e-4)) << (a.bx - e.bx).abs().max();
  EXPECT_TRUE(torch::allclose(a.h0, e.h0, 1e-4, 1e-5)) << (a.h0 - e.h0).abs().max();
  EXPECT_TRUE(torch::allclose(a.w, e.w, 1e-4, 1e-4)) << (a.w - e.w).abs().max();
  EXPECT_TRUE(torch::allclose(a.b, e.b, 1e-4, 1e-4)) << (a.b - e.b).abs().max();
}

TEST(GruSequence, WithoutGradientsItIsTheSameRecurrence) {
  torch::manual_seed(4);
  const int64_t N = 2, R = 3, H = 5, steps = 4;
  const torch::Tensor gx = torch::randn({N, steps * R, 3 * H});
  const torch::Tensor w = torch::randn({N, H, 3 * H}), b = torch::randn({N, 1, 3 * H});
  const torch::Tensor bx = torch::randn({N, 1, 3 * H});
  const torch::Tensor h0 = torch::randn({N, R, H});
  torch::Tensor h1 = h0.clone();
  torch::Tensor h2 = h0.clone();
  const torch::Tensor h_in = h1;  // the caller's tensor: the loop must not update it in place
  torch::NoGradGuard no_grad;
  const torch::Tensor a = gru_sequence(gx, bx, h1, w, b, steps);
  const torch::Tensor e = gru_sequence_autograd(gx, bx, h2, w, b, steps);
  EXPECT_TRUE(torch::allclose(a, e, 1e-6, 1e-6));
  EXPECT_TRUE(torch::allclose(h1, h2, 1e-6, 1e-6));
  EXPECT_TRUE(torch::allclose(h1, a.view({N, steps, R, H}).select(1, steps - 1)));
  EXPECT_TRUE(torch::equal(h_in, h0));
}

// The packed layout (rows per step non-increasing, step t's rows after the earlier steps')
// against the dense recurrence on the same rows padded to a rectangle: the active rows' outputs,
// every gradient and each row's final state agree, in float64 (the plain-op path) and float32
// (the fused loops). The padded rows of the rectangle are junk that the packed run never reads.
void expect_packed_matches_padded(torch::ScalarType dtype, double tol) {
  torch::manual_seed(11);
  const int64_t N = 3, H = 5;
  const std::vector<int64_t> rows = {6, 6, 4, 4, 3, 1, 1};
  const int64_t steps = static_cast<int64_t>(rows.size()), R = rows[0];
  int64_t total = 0;
  std::vector<int64_t> offset;
  for (int64_t r : rows) {
    offset.push_back(total);
    total += r;
  }
  const auto opt = torch::TensorOptions().dtype(dtype);
  const torch::Tensor dense_gx = torch::randn({N, steps * R, 3 * H}, opt);
  const torch::Tensor h0 = torch::randn({N, R, H}, opt);
  const torch::Tensor w = torch::randn({N, H, 3 * H}, opt) * 0.5;
  const torch::Tensor b = torch::randn({N, 1, 3 * H}, opt);
  const torch::Tensor bx = torch::randn({N, 1, 3 * H}, opt);
  const torch::Tensor dense_up = torch::randn({N, steps * R, H}, opt);
  const torch::Tensor final_up = torch::randn({N, R, H}, opt);
  // Packed row c of step t is dense row t * R + j for j < rows[t].
  std::vector<int64_t> dense_index;
  for (int64_t t = 0; t < steps; ++t)
    for (int64_t j = 0; j < rows[t]; ++j) dense_index.push_back(t * R + j);
  const torch::Tensor index = torch::tensor(dense_index, torch::kLong);
  // Each row's last step, for the final-state term of the loss.
  std::vector<int64_t> last(static_cast<size_t>(R), 0);
  for (int64_t t = 0; t < steps; ++t)
    for (int64_t j = 0; j < rows[t]; ++j) last[j] = t;

  // Packed.
  torch::Tensor gx = dense_gx.index_select(1, index).clone().requires_grad_(true);
  torch::Tensor bxp = bx.clone().requires_grad_(true), bp = b.clone().requires_grad_(true);
  torch::Tensor wp = w.clone().requires_grad_(true), h0p = h0.clone().requires_grad_(true);
  torch::Tensor h = h0p;
  const torch::Tensor out = gru_sequence(gx, bxp, h, wp, bp, rows);
  ASSERT_EQ(out.size(1), total);
  ((out * dense_up.index_select(1, index)).sum() + (h * final_up).sum()).backward();

  // Dense reference: the loss reads the active rows and each row's state at its last step.
  torch::Tensor dgx = dense_gx.clone().requires_grad_(true);
  torch::Tensor bxd = bx.clone().requires_grad_(true), bd = b.clone().requires_grad_(true);
  torch::Tensor wd = w.clone().requires_grad_(true), h0d = h0.clone().requires_grad_(true);
  torch::Tensor hd = h0d;
  const torch::Tensor dense_out = gru_sequence_autograd(dgx, bxd, hd, wd, bd, steps);
  const torch::Tensor per_step = dense_out.view({N, steps, R, H});
  std::vector<torch::Tensor> finals;
  for (int64_t j = 0; j < R; ++j) finals.push_back(per_step.select(1, last[j]).select(1, j));
  const torch::Tensor final_dense = torch::stack(finals, 1);  // [N, R, H]
  ((dense_out.index_select(1, index) * dense_up.index_select(1, index)).sum() +
   (final_dense * final_up).sum())
      .backward();

  EXPECT_TRUE(torch::allclose(out.detach(), dense_out.detach().index_select(1, index), tol, tol));
  EXPECT_TRUE(torch::allclose(h.detach(), final_dense.detach(), tol, tol));
  EXPECT_TRUE(torch::allclose(gx.grad(), dgx.grad().index_select(1, index), tol, tol))
      << (gx.grad() - dgx.grad().index_select(1, index)).abs().max();
  EXPECT_TRUE(torch::allclose(bxp.grad(), bxd.grad(), tol, tol));
  EXPECT_TRUE(torch::allclose(bp.grad(), bd.grad(), tol, tol));
  EXPECT_TRUE(torch::allclose(wp.grad(), wd.grad(), tol, tol))
      << (wp.grad() - wd.grad()).abs().max();
  EXPECT_TRUE(torch::allclose(h0p.grad(), h0d.grad(), tol, tol));
  // The padded rows' gates are never read: their gradient in the dense run is zero.
  std::vector<int64_t> padded;
  for (int64_t t = 0; t < steps; ++t)
    for (int64_t j = rows[t]; j < R; ++j) padded.push_back(t * R + j);
  EXPECT_EQ(
      dgx.grad().index_select(1, torch::tensor(padded, torch::kLong)).abs().max().item<double>(),
      0.0);
}

TEST(GruSequence, PackedStepsMatchThePaddedRecurrenceFloat64) {
  expect_packed_matches_padded(torch::kFloat64, 1e-10);
}

TEST(GruSequence, PackedStepsMatchThePaddedRecurrenceFusedFloat32) {
  expect_packed_matches_padded(torch::kFloat32, 1e-4);
}

TEST(GruSequence, RowsPerStepMustNotGrow) {
  const torch::Tensor gx = torch::randn({1, 5, 6});
  const torch::Tensor w = torch::randn({1, 2, 6}), b = torch::randn({1, 1, 6});
  torch::Tensor h = torch::zeros({1, 3, 2});
  EXPECT_THROW(gru_sequence(gx, b, h, w, b, std::vector<int64_t>{2, 3}), c10::Error);
}

}  // namespace
}  // namespace areq
