// nn/small_gemm.h: the batched small products of the GRU recurrence (libxsmm when the build has
// it) against a float64 product of the same operands, on strided views like the recurrence's
// (a narrowed hidden state, a transposed-then-copied weight), and the cases that must fall back
// to torch::bmm.
#include "nn/small_gemm.h"

#include <gtest/gtest.h>

namespace areq {
namespace {

// max |x - y| / (1 + |y|) over all elements
double max_rel_diff(const torch::Tensor& x, const torch::Tensor& y) {
  return ((x.to(torch::kDouble) - y).abs() / (1 + y.abs())).max().item<double>();
}

TEST(SmallGemm, MatchesAFloat64ProductOnStridedViews) {
  torch::manual_seed(3);
  // The recurrence's shapes: h_t = the first R of 128 rows of each member's hidden state.
  for (int64_t R : {1, 37, 128}) {
    const torch::Tensor h = torch::randn({4, 128, 64});
    const torch::Tensor a = h.narrow(1, 0, R);  // member stride 128*64, row stride 64
    const torch::Tensor w = torch::randn({4, 64, 192});
    const torch::Tensor out = small_bmm(a, w);
    ASSERT_EQ(out.sizes(), (std::vector<int64_t>{4, R, 192}));
    EXPECT_TRUE(out.is_contiguous());
    EXPECT_LT(max_rel_diff(out, torch::bmm(a.to(torch::kDouble), w.to(torch::kDouble))), 1e-5)
        << "R = " << R;
    // The backward's product: [4, R, 192] x [4, 192, 64] with a row stride of 192 inside a
    // larger [4, 300, 192] buffer.
    const torch::Tensor g = torch::randn({4, 300, 192}).narrow(1, 50, R);
    const torch::Tensor wt = w.transpose(1, 2).contiguous();
    EXPECT_LT(
        max_rel_diff(small_bmm(g, wt), torch::bmm(g.to(torch::kDouble), wt.to(torch::kDouble))),
        1e-5);
  }
}

TEST(SmallGemm, FallsBackToBmmWhereItDoesNotApply) {
  torch::manual_seed(4);
  const torch::Tensor a = torch::randn({2, 5, 8}), b = torch::randn({2, 8, 3});
  // float64: torch::bmm itself, bit for bit.
  EXPECT_TRUE(torch::equal(small_bmm(a.to(torch::kDouble), b.to(torch::kDouble)),
                           torch::bmm(a.to(torch::kDouble), b.to(torch::kDouble))));
  // A transposed operand (last-dimension stride not 1).
  const torch::Tensor bt = torch::randn({2, 3, 8}).transpose(1, 2);
  EXPECT_TRUE(torch::equal(small_bmm(a, bt), torch::bmm(a, bt)));
  // An operand that needs a gradient while autograd records: the result keeps its graph.
  const torch::Tensor p = b.clone().requires_grad_(true);
  const torch::Tensor y = small_bmm(a, p);
  ASSERT_TRUE(y.requires_grad());
  y.sum().backward();
  EXPECT_TRUE(torch::allclose(p.grad(), a.sum(1).unsqueeze(2).expand({2, 8, 3})));
  // Turned off: every product is torch::bmm's.
  const bool was = set_small_gemm_enabled(false);
  EXPECT_TRUE(torch::equal(small_bmm(a, b), torch::bmm(a, b)));
  set_small_gemm_enabled(was);
}

}  // namespace
}  // namespace areq
