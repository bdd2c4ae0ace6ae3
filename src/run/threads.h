// Thread settings (DESIGN §6): OpenBLAS's thread count, set and read at run time. LibTorch on
// Debian calls the system BLAS (OpenBLAS when libopenblas0-pthread is installed); its
// openblas_set_num_threads / openblas_get_num_threads are looked up dynamically, so the code
// also builds and runs against another BLAS (then these report -1 and change nothing).
#pragma once

namespace areq {

// Returns false when the loaded BLAS is not OpenBLAS.
bool set_blas_threads(int threads);
// OpenBLAS's current thread count, or -1 when the loaded BLAS is not OpenBLAS.
int blas_threads();

}  // namespace areq
