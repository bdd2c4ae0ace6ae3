// Thread settings (DESIGN §6; docs/training.md "Threads"): the BLAS library's thread count, set
// and read at run time. Two BLAS back ends are known, both looked up dynamically (dlsym) so the
// code builds and runs against any LibTorch: OpenBLAS (Debian's LibTorch calls the system BLAS,
// libopenblas0-pthread) and MKL (linked into the index's torch, threaded with OpenMP). MKL's
// count is per thread (mkl_set_num_threads_local): it applies to the calling thread, the one
// that runs the learner's updates. With another BLAS these report -1 and change nothing.
#pragma once

#include <string>

namespace areq {

enum class BlasLibrary { kOpenBlas, kMkl, kUnknown };

// The BLAS found in the process (OpenBLAS first).
BlasLibrary loaded_blas();
// "OpenBLAS", "MKL" or "an unknown BLAS".
std::string blas_name();

// Returns false when the loaded BLAS is neither OpenBLAS nor MKL.
bool set_blas_threads(int threads);
// The BLAS's current thread count (for the calling thread with MKL), or -1 when it is neither.
int blas_threads();
// The BLAS's own default: its count when this is first called (apply_thread_settings calls it
// before any setting of ours or LibTorch's), the count `blas_threads: 0` starts from.
int blas_default_threads();

}  // namespace areq
