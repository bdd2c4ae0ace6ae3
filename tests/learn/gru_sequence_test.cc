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

}  // namespace
}  // namespace areq
