// A linear layer on a data input whose rows are mostly zeros: the mixers' state layer (paper
// §4.4; DESIGN §2-3). The state [s_geodesic, s_map] is 1492 floats on the default scenario, and
// s_map is 0/1 local views with ~16% ones, so ~270 of a row's 1492 entries are non-zero.
//
// sparse_input_linear(x, W, b) = x W^T + b. On CPU float32, when x needs no gradient (it is data)
// and at most kMaxSparseDensity of its entries are non-zero, it runs as one autograd node: the
// rows of x are compressed once (column indices and values of the non-zeros), the forward adds
// v * W^T[j] for each non-zero (j, v) of a row, and the backward accumulates the weight gradient
// W^T[j] += v * grad_row the same way: both O(nnz * out) instead of O(rows * in * out).
// Otherwise (other devices or dtypes, a dense x, or an x that needs a gradient) it is
// torch::addmm. The sums run in a different order than a GEMM's, so the two agree to float
// rounding, not bitwise.
#pragma once

#include <torch/torch.h>

namespace areq {

// Above this fraction of non-zero entries x goes to the dense GEMM. The sparse loops' time grows
// with the non-zeros: with the update's shapes (1,600 rows, 1,492 -> 192) they took 5.9 ms at
// 18% non-zeros where the GEMM took 9.5 ms (one thread, this machine), so they stop paying near
// 30%; 0.25 leaves a margin.
constexpr double kMaxSparseDensity = 0.25;

// The non-zeros of each row of a matrix [rows, cols]: row r's are entries start[r] to
// start[r + 1] of col (int32) and val (float32). Compress once, use for several layers or row
// ranges (the learner compresses the T+1 steps of the state once for the online and the target
// mixer).
struct CompressedRows {
  torch::Tensor start;  // [rows + 1] int64, absolute offsets into col / val
  torch::Tensor col, val;
  int64_t cols = 0;

  bool defined() const { return start.defined(); }
  int64_t rows() const { return start.size(0) - 1; }
  // Rows [first, first + count): a view sharing col and val.
  CompressedRows narrow_rows(int64_t first, int64_t count) const;
};

// x compressed when the sparse path applies to it (CPU float32, no gradient, at most
// kMaxSparseDensity non-zero); otherwise an undefined CompressedRows.
CompressedRows compress_rows(const torch::Tensor& x);

// x [rows, in], weight [out, in], bias [out]. Returns [rows, out]. `compressed`, when given and
// defined, must be compress_rows of this x (or the matching rows of a larger matrix); it saves
// compressing x again.
torch::Tensor sparse_input_linear(const torch::Tensor& x, const torch::Tensor& weight,
                                  const torch::Tensor& bias,
                                  const CompressedRows* compressed = nullptr);

}  // namespace areq
