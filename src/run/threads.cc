// OpenBLAS thread control through dlsym (DESIGN §6).
#include "run/threads.h"

#include <dlfcn.h>

namespace areq {

bool set_blas_threads(int threads) {
  using Setter = void (*)(int);
  auto fn = reinterpret_cast<Setter>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  if (!fn) return false;
  fn(threads);
  return true;
}

int blas_threads() {
  using Getter = int (*)();
  auto fn = reinterpret_cast<Getter>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  return fn ? fn() : -1;
}

}  // namespace areq
