// Batched small matrix products for the GRU recurrence's per-step GEMMs (DESIGN §6;
// docs/benchmarks.md, "Small GEMMs"): [N, R, K] x [N, K, C] with R <= a few hundred and K, C <=
// 3H. With libxsmm (Debian's libxsmm-dev, found at configure time) each member's product is one
// JIT-compiled kernel for exactly its shape; otherwise, or for tensors it does not cover, it is
// torch::bmm. The two differ only in float rounding (the order of the K-sums).
#pragma once

#include <torch/torch.h>

namespace areq {

// Whether this build has the libxsmm path (AREQ_HAVE_LIBXSMM).
bool small_gemm_available();
// Turns the libxsmm path off (every product then torch::bmm) or back on, process-wide; returns
// the previous setting. For `bench learner`'s side-by-side timing; on by default.
bool set_small_gemm_enabled(bool enabled);

// a [N, R, K] and b [N, K, C], both CPU float32 with unit stride in their last dimension (any
// row and member strides), outside autograd recording (inside an autograd node's forward or
// backward, or under NoGradGuard): returns a fresh contiguous [N, R, C] = a b. Anything else:
// torch::bmm.
torch::Tensor small_bmm(const torch::Tensor& a, const torch::Tensor& b);

}  // namespace areq
