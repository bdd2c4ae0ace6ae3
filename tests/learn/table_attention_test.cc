// Goal-token attention over a token table (nn/table_attention.h): the sparse CPU loops against a
// hand-computed case and against the dense ATen formulation run in double precision.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <string>

#include "nn/table_attention.h"

namespace areq {
namespace {

TEST(TableAttention, HandComputedSingleRow) {
  // One row, one head, d = 2, T = 3, scale 1. The row shows one goal token, cell 1:
  // s_0 = [1, 0] . [ln 3, 0] = ln 3, s_extra = 0 -> weights 3/4 and 1/4;
  // out = 3/4 [4, 8] + 1/4 [0, 4] = [3, 7].
  const torch::Tensor query = torch::tensor({{1.0f, 0.0f}});
  const torch::Tensor key_table =
      torch::tensor({0.0f, 0.0f, std::log(3.0f), 0.0f, 5.0f, 5.0f}).view({1, 3, 2});
  const torch::Tensor value_table =
      torch::tensor({9.0f, 9.0f, 4.0f, 8.0f, 7.0f, 7.0f}).view({1, 3, 2});
  const torch::Tensor extra_score = torch::zeros({1, 1});
  const torch::Tensor extra_value = torch::tensor({0.0f, 4.0f}).view({1, 1, 2});
  // The second index entry lies beyond the count: junk that must be ignored.
  const torch::Tensor index = torch::tensor({1, 2}, torch::kLong).view({1, 2});
  const torch::Tensor count = torch::tensor({1}, torch::kLong);
  const torch::Tensor out = table_attention(query, key_table, value_table, extra_score, extra_value,
                                            index, count, /*scale=*/1.0);
  ASSERT_EQ(out.sizes(), (std::vector<int64_t>{1, 1, 2}));
  EXPECT_NEAR(out[0][0][0].item<float>(), 3.0f, 1e-5);
  EXPECT_NEAR(out[0][0][1].item<float>(), 7.0f, 1e-5);
}

struct Inputs {
  torch::Tensor query, key_table, value_table, extra_score, extra_value, index, count;
};

// Keys of width d, values of width dv.
Inputs random_inputs(int64_t M, int64_t N, int64_t T, int64_t d, int64_t L, int64_t dv) {
  Inputs in;
  in.query = torch::randn({M, d}, torch::kFloat64);
  in.key_table = torch::randn({N, T, d}, torch::kFloat64);
  in.value_table = torch::randn({N, T, dv}, torch::kFloat64);
  in.extra_score = torch::randn({M, N}, torch::kFloat64);
  in.extra_value = torch::randn({M, N, dv}, torch::kFloat64);
  in.index = torch::randint(0, T, {M, L}, torch::kLong);
  in.count = torch::randint(0, L + 1, {M}, torch::kLong);
  in.count[0] = 0;  // only the extra token
  in.count[1] = L;  // every slot used
  return in;
}

struct Result {
  torch::Tensor out, query, key_table, value_table, extra_score, extra_value;
};

// Output and the gradients of sum(out * upstream) with respect to every float input.
Result run(bool sparse, const Inputs& in, const torch::Tensor& upstream, double scale) {
  const auto dtype = sparse ? torch::kFloat32 : torch::kFloat64;
  auto leaf = [&](const torch::Tensor& t) { return t.to(dtype).requires_grad_(true); };
  torch::Tensor q = leaf(in.query), k = leaf(in.key_table), v = leaf(in.value_table);
  torch::Tensor es = leaf(in.extra_score), ev = leaf(in.extra_value);
  const torch::Tensor out = sparse
                                ? table_attention(q, k, v, es, ev, in.index, in.count, scale)
                                : table_attention_dense(q, k, v, es, ev, in.index, in.count, scale);
  (out * upstream.to(dtype)).sum().backward();
  auto d = [](const torch::Tensor& t) { return t.to(torch::kFloat64); };
  return {d(out.detach()), d(q.grad()), d(k.grad()), d(v.grad()), d(es.grad()), d(ev.grad())};
}

TEST(TableAttention, SparseLoopsMatchDenseFormulationAndGradients) {
  torch::manual_seed(7);
  // d and dv not multiples of 8 (the dot's tail), and values narrower than keys.
  const int64_t M = 23, N = 3, T = 9, d = 13, L = 5, dv = 11;
  const Inputs in = random_inputs(M, N, T, d, L, dv);
  const torch::Tensor upstream = torch::randn({N, M, dv}, torch::kFloat64);
  const double scale = 0.37;
  const Result a = run(true, in, upstream, scale);
  const Result e = run(false, in, upstream, scale);
  auto close = [](const torch::Tensor& x, const torch::Tensor& y) {
    return torch::allclose(x, y, 1e-4, 1e-5);
  };
  EXPECT_TRUE(close(a.out, e.out)) << (a.out - e.out).abs().max();
  EXPECT_TRUE(close(a.query, e.query)) << (a.query - e.query).abs().max();
  EXPECT_TRUE(close(a.key_table, e.key_table)) << (a.key_table - e.key_table).abs().max();
  EXPECT_TRUE(close(a.value_table, e.value_table)) << (a.value_table - e.value_table).abs().max();
  EXPECT_TRUE(close(a.extra_score, e.extra_score)) << (a.extra_score - e.extra_score).abs().max();
  EXPECT_TRUE(close(a.extra_value, e.extra_value)) << (a.extra_value - e.extra_value).abs().max();
  // Row 0 has no goal token: its output is its extra value in every head.
  EXPECT_TRUE(close(a.out.select(1, 0), in.extra_value[0]));
}

TEST(TableAttention, RejectsCountsAndIndicesOutOfRange) {
  Inputs in = random_inputs(4, 2, 6, 8, 3, 8);
  auto to_float = [](const torch::Tensor& t) { return t.to(torch::kFloat32); };
  auto call = [&] {
    table_attention(to_float(in.query), to_float(in.key_table), to_float(in.value_table),
                    to_float(in.extra_score), to_float(in.extra_value), in.index, in.count, 1.0);
  };
  in.count[2] = 4;
  try {
    call();
    FAIL() << "count 4 > L = 3 accepted";
  } catch (const c10::Error& e) {
    EXPECT_NE(std::string(e.what()).find("count 4 of row 2"), std::string::npos) << e.what();
  }
  in.count[2] = 1;
  in.index[2][0] = 6;
  try {
    call();
    FAIL() << "index 6 outside a 6-cell table accepted";
  } catch (const c10::Error& e) {
    EXPECT_NE(std::string(e.what()).find("index 6 of row 2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace areq
