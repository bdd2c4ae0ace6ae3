// sparse_input_linear (nn/sparse_input_linear.h): x W^T + b over the non-zeros of a data input.
// A hand-computed case, agreement with torch::addmm and autograd on state-like inputs (forward,
// weight and bias gradients), the dense fallbacks (dense x, x with a gradient), and results that
// do not depend on the thread count.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <string>
#include <utility>

#include "nn/sparse_input_linear.h"

namespace areq {
namespace {

std::string node_name(const torch::Tensor& out) {
  return out.grad_fn() ? out.grad_fn()->name() : std::string("none");
}

bool took_sparse_path(const torch::Tensor& out) {
  return node_name(out).find("SparseInputLinear") != std::string::npos;
}

// A state-like input: `dense` columns uniform in [0, 1), the rest 0/1 with P(1) = `ones`.
torch::Tensor state_like(int64_t rows, int64_t dense, int64_t binary, double ones) {
  torch::Tensor x = torch::zeros({rows, dense + binary});
  x.narrow(1, 0, dense).uniform_();
  x.narrow(1, dense, binary).copy_((torch::rand({rows, binary}) < ones).to(torch::kFloat));
  return x;
}

// x has 4 non-zeros among 24 entries (density 1/6); with grad_out = 1 everywhere the weight
// gradient of output o, input j is sum_r x[r, j], and the bias gradient is the row count.
TEST(SparseInputLinear, HandComputedCase) {
  torch::Tensor x = torch::zeros({3, 8});
  x[0][1] = 2.0f;
  x[2][0] = 1.0f;
  x[2][2] = -1.0f;
  x[2][7] = 0.5f;
  torch::Tensor w = torch::zeros({2, 8});
  w[0][0] = 1, w[0][1] = 2, w[0][2] = 3, w[0][7] = 4;
  w[1][0] = 4, w[1][1] = 5, w[1][2] = 6, w[1][7] = -2;
  w.requires_grad_(true);
  torch::Tensor b = torch::tensor({0.5f, -1.0f}).requires_grad_(true);
  const torch::Tensor out = sparse_input_linear(x, w, b);
  ASSERT_TRUE(took_sparse_path(out)) << node_name(out);
  // Row 0: 2 * (2, 5) + b; row 1: b; row 2: (1 - 3 + 0.5 * 4, 4 - 6 + 0.5 * -2) + b.
  const torch::Tensor expected = torch::tensor({{4.5f, 9.0f}, {0.5f, -1.0f}, {0.5f, -4.0f}});
  EXPECT_TRUE(torch::equal(out, expected)) << out;
  out.sum().backward();
  torch::Tensor dw = torch::zeros({2, 8});
  for (int o = 0; o < 2; ++o) {
    dw[o][0] = 1.0f, dw[o][1] = 2.0f, dw[o][2] = -1.0f, dw[o][7] = 0.5f;
  }
  EXPECT_TRUE(torch::equal(w.grad(), dw)) << w.grad();
  EXPECT_TRUE(torch::equal(b.grad(), torch::tensor({3.0f, 3.0f}))) << b.grad();
}

// The default scenario's shapes: 40 geodesic entries and 1452 map cells with ~16% ones.
TEST(SparseInputLinear, MatchesAddmmAndAutogradOnStateLikeInputs) {
  torch::manual_seed(3);
  const torch::Tensor x = state_like(200, 40, 1452, 0.16);
  const torch::Tensor w0 = torch::randn({192, 1492}) * 0.05, b0 = torch::randn({192});
  const torch::Tensor g = torch::randn({200, 192});

  torch::Tensor w = w0.clone().requires_grad_(true), b = b0.clone().requires_grad_(true);
  const torch::Tensor out = sparse_input_linear(x, w, b);
  ASSERT_TRUE(took_sparse_path(out)) << node_name(out);
  (out * g).sum().backward();

  torch::Tensor wr = w0.clone().requires_grad_(true), br = b0.clone().requires_grad_(true);
  const torch::Tensor ref = torch::addmm(br, x, wr.t());
  (ref * g).sum().backward();
  EXPECT_TRUE(torch::allclose(out, ref, 1e-5, 1e-5)) << (out - ref).abs().max();
  EXPECT_TRUE(torch::allclose(w.grad(), wr.grad(), 1e-4, 1e-4))
      << (w.grad() - wr.grad()).abs().max();
  EXPECT_TRUE(torch::allclose(b.grad(), br.grad(), 1e-5, 1e-5));
}

// Without a gradient for the weights (the target mixer) the forward is the same.
TEST(SparseInputLinear, ForwardUnderNoGrad) {
  torch::manual_seed(4);
  const torch::Tensor x = state_like(50, 10, 300, 0.2);
  const torch::Tensor w = torch::randn({16, 310}), b = torch::randn({16});
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(torch::allclose(sparse_input_linear(x, w, b), torch::addmm(b, x, w.t()), 1e-5, 1e-5));
}

// A dense x, or one that needs a gradient, goes through addmm (and x gets its gradient).
TEST(SparseInputLinear, FallsBackToAddmm) {
  torch::manual_seed(5);
  const torch::Tensor w = torch::randn({8, 30}).requires_grad_(true);
  const torch::Tensor b = torch::randn({8}).requires_grad_(true);
  const torch::Tensor dense = torch::rand({20, 30}) + 0.1;
  EXPECT_FALSE(took_sparse_path(sparse_input_linear(dense, w, b)));
  // More than kMaxSparseDensity of the entries are non-zero.
  const torch::Tensor denser = state_like(20, 0, 30, 0.6);
  ASSERT_GT(denser.ne(0).sum().item<int64_t>(), kMaxSparseDensity * 600);
  EXPECT_FALSE(took_sparse_path(sparse_input_linear(denser, w, b)));

  torch::Tensor x = state_like(20, 0, 30, 0.1).requires_grad_(true);
  const torch::Tensor out = sparse_input_linear(x, w, b);
  EXPECT_FALSE(took_sparse_path(out)) << node_name(out);
  out.sum().backward();
  ASSERT_TRUE(x.grad().defined());
  EXPECT_TRUE(torch::allclose(x.grad(), w.sum(0).detach().expand({20, 30}), 1e-5, 1e-5));
}

// Forward rows and backward output columns are split between threads; each entry is summed in
// the same order either way, so one and two threads agree bitwise.
TEST(SparseInputLinear, ThreadCountDoesNotChangeResults) {
  torch::manual_seed(6);
  const torch::Tensor x = state_like(300, 40, 1452, 0.16);
  const torch::Tensor w0 = torch::randn({192, 1492}) * 0.05, b0 = torch::randn({192});
  const int threads_before = torch::get_num_threads();
  torch::Tensor outs[2], grads[2];
  for (int i = 0; i < 2; ++i) {
    torch::set_num_threads(i + 1);
    torch::Tensor w = w0.clone().requires_grad_(true);
    outs[i] = sparse_input_linear(x, w, b0);
    outs[i].square().sum().backward();
    grads[i] = w.grad();
  }
  torch::set_num_threads(threads_before);
  EXPECT_TRUE(torch::equal(outs[0], outs[1]));
  EXPECT_TRUE(torch::equal(grads[0], grads[1]));
}

// Rows compressed once and narrowed (the learner's online and target mixers read rows [0, T*B)
// and [B, (T+1)*B) of one compression) give what compressing each slice would.
TEST(SparseInputLinear, CompressedRowRangesMatchTheirSlices) {
  torch::manual_seed(7);
  const torch::Tensor all = state_like(90, 8, 200, 0.15);
  const CompressedRows rows = compress_rows(all);
  ASSERT_TRUE(rows.defined());
  EXPECT_EQ(rows.rows(), 90);
  EXPECT_EQ(rows.cols, 208);
  EXPECT_EQ(rows.start[90].item<int64_t>(), all.ne(0).sum().item<int64_t>());
  const torch::Tensor w = torch::randn({12, 208}), b = torch::randn({12});
  for (const auto& [first, count] : {std::pair<int64_t, int64_t>{0, 60}, {30, 60}, {89, 1}}) {
    const CompressedRows part = rows.narrow_rows(first, count);
    const torch::Tensor x = all.narrow(0, first, count);
    EXPECT_TRUE(torch::equal(sparse_input_linear(x, w, b, &part), sparse_input_linear(x, w, b)))
        << first;
  }
  // Dense, or needing a gradient: nothing to compress.
  EXPECT_FALSE(compress_rows(torch::rand({4, 5}) + 1).defined());
  EXPECT_FALSE(compress_rows(torch::zeros({4, 5}).requires_grad_(true)).defined());
  // Rows that do not match x are an error naming both shapes.
  const CompressedRows wrong = rows.narrow_rows(0, 10);
  try {
    sparse_input_linear(all.narrow(0, 0, 20), w, b, &wrong);
    FAIL() << "no error";
  } catch (const c10::Error& e) {
    EXPECT_NE(std::string(e.what()).find("[10, 208]"), std::string::npos) << e.what();
  }
}

TEST(SparseInputLinear, ShapeErrorsNameTheShapes) {
  try {
    sparse_input_linear(torch::zeros({3, 5}), torch::zeros({2, 4}), torch::zeros({2}));
    FAIL() << "no error";
  } catch (const c10::Error& e) {
    EXPECT_NE(std::string(e.what()).find("[3, 5]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace areq
