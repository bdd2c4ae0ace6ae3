// A linear layer on a mostly-zero data input, compressed-row CPU loops (DESIGN §3; see the
// header).
#include "nn/sparse_input_linear.h"

#include <ATen/Parallel.h>

#include <cstdint>

#include "nn/simd.h"

namespace areq {

namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

// y[0:n] += a * x[0:n]. Inlined into the clones below, so each is vectorised for its ISA; GCC
// honours __restrict on parameters (not on local pointers), which lets it skip the overlap test.
inline void axpy(int64_t n, float a, const float* __restrict x, float* __restrict y) {
  for (int64_t k = 0; k < n; ++k) y[k] += a * x[k];
}

// out[r] = bias + sum over the non-zeros (col[p], val[p]), p in [start[r], start[r+1]), of
// val[p] * wt[col[p]] for rows [r0, r1); wt is W^T [in, O].
AREQ_SIMD_CLONES
void rows_times_weight(int64_t r0, int64_t r1, int64_t O, const int64_t* start, const int32_t* col,
                       const float* val, const float* wt, const float* bias, float* out) {
  for (int64_t r = r0; r < r1; ++r) {
    float* o = out + r * O;
    for (int64_t k = 0; k < O; ++k) o[k] = bias[k];
    for (int64_t p = start[r]; p < start[r + 1]; ++p)
      axpy(O, val[p], wt + static_cast<int64_t>(col[p]) * O, o);
  }
}

// d_wt[col[p], k0:k1] += val[p] * grad[r, k0:k1] over every row r and its non-zeros p (threads
// split the output columns k, so no two write the same entry).
AREQ_SIMD_CLONES
void weight_gradient(int64_t rows, int64_t O, int64_t k0, int64_t k1, const int64_t* start,
                     const int32_t* col, const float* val, const float* grad, float* d_wt) {
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t p = start[r]; p < start[r + 1]; ++p)
      axpy(k1 - k0, val[p], grad + r * O + k0, d_wt + static_cast<int64_t>(col[p]) * O + k0);
}

class SparseInputLinearFunction : public torch::autograd::Function<SparseInputLinearFunction> {
 public:
  // start/col/val: x compressed by compress_rows.
  static torch::Tensor forward(AutogradContext* ctx, torch::Tensor start, torch::Tensor col,
                               torch::Tensor val, torch::Tensor weight, torch::Tensor bias) {
    const int64_t rows = start.size(0) - 1, O = weight.size(0);
    const torch::Tensor wt = weight.t().contiguous();  // [in, O]: one row per input column
    const torch::Tensor b = bias.contiguous();
    torch::Tensor out = torch::empty({rows, O}, weight.options());
    const int64_t* s = start.data_ptr<int64_t>();
    const int32_t* c = col.data_ptr<int32_t>();
    const float *v = val.data_ptr<float>(), *w = wt.data_ptr<float>(), *bp = b.data_ptr<float>();
    float* o = out.data_ptr<float>();
    at::parallel_for(0, rows, 64, [&](int64_t r0, int64_t r1) {
      rows_times_weight(r0, r1, O, s, c, v, w, bp, o);
    });
    ctx->save_for_backward({start, col, val});
    ctx->saved_data["in"] = weight.size(1);
    return out;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &start = saved[0], &col = saved[1], &val = saved[2];
    const int64_t in = ctx->saved_data["in"].toInt();
    const torch::Tensor grad = grads[0].contiguous();  // [rows, O]
    const int64_t rows = grad.size(0), O = grad.size(1);
    torch::Tensor d_wt = torch::zeros({in, O}, grad.options());
    const int64_t* s = start.data_ptr<int64_t>();
    const int32_t* c = col.data_ptr<int32_t>();
    const float *v = val.data_ptr<float>(), *g = grad.data_ptr<float>();
    float* d = d_wt.data_ptr<float>();
    at::parallel_for(
        0, O, 32, [&](int64_t k0, int64_t k1) { weight_gradient(rows, O, k0, k1, s, c, v, g, d); });
    return {torch::Tensor(), torch::Tensor(), torch::Tensor(), d_wt.t().contiguous(), grad.sum(0)};
  }
};

}  // namespace

CompressedRows CompressedRows::narrow_rows(int64_t first, int64_t count) const {
  TORCH_CHECK(first >= 0 && count >= 0 && first + count <= rows(), "CompressedRows: rows [", first,
              ", ", first + count, ") are outside [0, ", rows(), ")");
  CompressedRows out = *this;
  out.start = start.narrow(0, first, count + 1);
  return out;
}

CompressedRows compress_rows(const torch::Tensor& x) {
  CompressedRows out;
  const bool cpu_float = x.device().is_cpu() && x.scalar_type() == torch::kFloat32;
  if (!cpu_float || x.dim() != 2 || x.requires_grad() || x.size(1) >= (int64_t{1} << 31))
    return out;
  const torch::Tensor xc = x.contiguous();
  const int64_t rows = xc.size(0), in = xc.size(1);
  const float* xp = xc.data_ptr<float>();
  torch::Tensor start = torch::empty({rows + 1}, torch::kLong);
  int64_t* s = start.data_ptr<int64_t>();
  int64_t nnz = 0;
  for (int64_t r = 0; r < rows; ++r) {
    s[r] = nnz;
    const float* row = xp + r * in;
    int64_t count = 0;
    for (int64_t j = 0; j < in; ++j) count += row[j] != 0.0f;
    nnz += count;
  }
  s[rows] = nnz;
  if (static_cast<double>(nnz) > kMaxSparseDensity * static_cast<double>(xc.numel())) return out;
  // One spare slot: the loop writes every entry and advances only past the non-zeros.
  out.col = torch::empty({nnz + 1}, torch::kInt);
  out.val = torch::empty({nnz + 1}, xc.options());
  int32_t* c = out.col.data_ptr<int32_t>();
  float* v = out.val.data_ptr<float>();
  int64_t p = 0;
  for (int64_t r = 0; r < rows; ++r) {
    const float* row = xp + r * in;
    for (int64_t j = 0; j < in; ++j) {
      c[p] = static_cast<int32_t>(j);
      v[p] = row[j];
      p += row[j] != 0.0f;
    }
  }
  out.start = start;
  out.cols = in;
  return out;
}

torch::Tensor sparse_input_linear(const torch::Tensor& x, const torch::Tensor& weight,
                                  const torch::Tensor& bias, const CompressedRows* compressed) {
  TORCH_CHECK(x.dim() == 2 && weight.dim() == 2 && x.size(1) == weight.size(1),
              "sparse_input_linear: x ", x.sizes(), " and weight ", weight.sizes(),
              " do not match [rows, in] and [out, in]");
  TORCH_CHECK(bias.dim() == 1 && bias.size(0) == weight.size(0), "sparse_input_linear: bias ",
              bias.sizes(), " is not [", weight.size(0), "]");
  const auto cpu_float = [](const torch::Tensor& t) {
    return t.device().is_cpu() && t.scalar_type() == torch::kFloat32;
  };
  if (cpu_float(weight) && cpu_float(bias) && !x.requires_grad() && x.numel() > 0) {
    const CompressedRows rows =
        compressed && compressed->defined() ? *compressed : compress_rows(x);
    if (rows.defined()) {
      TORCH_CHECK(rows.rows() == x.size(0) && rows.cols == x.size(1),
                  "sparse_input_linear: compressed rows [", rows.rows(), ", ", rows.cols,
                  "] do not match x ", x.sizes());
      return SparseInputLinearFunction::apply(rows.start, rows.col, rows.val, weight, bias);
    }
  }
  return torch::addmm(bias, x, weight.t());
}

}  // namespace areq
