// OpenBLAS and MKL thread control through dlsym (see threads.h; DESIGN §6).
#include "run/threads.h"

#include <dlfcn.h>

namespace areq {

namespace {

using Setter = void (*)(int);
using Getter = int (*)();

template <typename Fn>
Fn lookup(const char* name) {
  return reinterpret_cast<Fn>(dlsym(RTLD_DEFAULT, name));
}

}  // namespace

BlasLibrary loaded_blas() {
  if (lookup<Getter>("openblas_get_num_threads")) return BlasLibrary::kOpenBlas;
  if (lookup<Getter>("MKL_Get_Max_Threads")) return BlasLibrary::kMkl;
  return BlasLibrary::kUnknown;
}

std::string blas_name() {
  switch (loaded_blas()) {
    case BlasLibrary::kOpenBlas:
      return "OpenBLAS";
    case BlasLibrary::kMkl:
      return "MKL";
    case BlasLibrary::kUnknown:
      break;
  }
  return "an unknown BLAS";
}

bool set_blas_threads(int threads) {
  switch (loaded_blas()) {
    case BlasLibrary::kOpenBlas:
      lookup<Setter>("openblas_set_num_threads")(threads);
      return true;
    case BlasLibrary::kMkl: {
      // MKL's C names are the mixed-case ones (mkl_service.h #defines mkl_set_num_threads_local
      // to MKL_Set_Num_Threads_Local); the lower-case symbols are its Fortran interface, which
      // takes a pointer. The result, the previous count, is ignored.
      using LocalSetter = int (*)(int);
      const auto fn = lookup<LocalSetter>("MKL_Set_Num_Threads_Local");
      if (!fn) return false;
      fn(threads);
      return true;
    }
    case BlasLibrary::kUnknown:
      break;
  }
  return false;
}

int blas_threads() {
  switch (loaded_blas()) {
    case BlasLibrary::kOpenBlas:
      return lookup<Getter>("openblas_get_num_threads")();
    case BlasLibrary::kMkl:
      return lookup<Getter>("MKL_Get_Max_Threads")();
    case BlasLibrary::kUnknown:
      break;
  }
  return -1;
}

int blas_default_threads() {
  static const int threads = blas_threads();
  return threads;
}

}  // namespace areq
