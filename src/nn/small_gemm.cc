// Batched small matrix products through libxsmm's JIT kernels (see small_gemm.h).
#include "nn/small_gemm.h"

#include <atomic>

#ifdef AREQ_HAVE_LIBXSMM
#include <libxsmm.h>
#endif

namespace areq {

namespace {
std::atomic<bool> small_gemm_enabled{true};
}  // namespace

bool set_small_gemm_enabled(bool enabled) { return small_gemm_enabled.exchange(enabled); }

#ifdef AREQ_HAVE_LIBXSMM

bool small_gemm_available() { return true; }

namespace {
bool covered(const torch::Tensor& a, const torch::Tensor& b) {
  return a.device().is_cpu() && b.device().is_cpu() && a.scalar_type() == torch::kFloat &&
         b.scalar_type() == torch::kFloat && a.dim() == 3 && b.dim() == 3 &&
         a.size(0) == b.size(0) && a.size(2) == b.size(1) && a.stride(2) == 1 && b.stride(2) == 1 &&
         a.size(1) > 0 && a.size(2) > 0 && b.size(2) > 0 &&
         // The result has no autograd graph: only where none is being recorded.
         !(torch::GradMode::is_enabled() && (a.requires_grad() || b.requires_grad()));
}
}  // namespace

torch::Tensor small_bmm(const torch::Tensor& a, const torch::Tensor& b) {
  if (!small_gemm_enabled.load(std::memory_order_relaxed) || !covered(a, b))
    return torch::bmm(a, b);
  static const bool initialised = [] {
    libxsmm_init();
    return true;
  }();
  (void)initialised;
  const int64_t N = a.size(0), R = a.size(1), K = a.size(2), C = b.size(2);
  torch::Tensor out = torch::empty({N, R, C}, a.options());
  // libxsmm is column-major: the row-major out_m[R x C] = a_m[R x K] b_m[K x C] is the
  // column-major out_m^T[C x R] = b_m^T[C x K] a_m^T[K x R], i.e. m = C, n = R, k = K with b as
  // the first operand (leading dimension: b's row stride) and a as the second (a's row stride).
  const libxsmm_blasint m = C, n = R, k = K;
  const libxsmm_blasint lda = b.stride(1), ldb = a.stride(1), ldc = C;
  const float alpha = 1, beta = 0;
  const libxsmm_smmfunction kernel =
      libxsmm_smmdispatch(m, n, k, &lda, &ldb, &ldc, &alpha, &beta, nullptr, nullptr);
  if (kernel == nullptr) return torch::bmm(a, b);
  const float* ap = a.data_ptr<float>();
  const float* bp = b.data_ptr<float>();
  float* op = out.data_ptr<float>();
  for (int64_t i = 0; i < N; ++i)
    kernel(bp + i * b.stride(0), ap + i * a.stride(0), op + i * R * C);
  return out;
}

#else

bool small_gemm_available() { return false; }

torch::Tensor small_bmm(const torch::Tensor& a, const torch::Tensor& b) { return torch::bmm(a, b); }

#endif

}  // namespace areq
