// AREQ_SIMD_CLONES: compiles a hot element loop twice, for AVX2 and for the baseline x86-64 ISA
// (SSE2, what the build targets), and lets the loader pick the AVX2 one on CPUs that have it
// (GCC's target_clones, an ifunc). The build cannot use -mavx2 globally: the binary must still
// run on any x86-64 CPU. "avx2" does not enable FMA, so both versions round every multiply and
// add the same way and give bitwise identical results. Elsewhere (other compilers, other
// architectures) the macro is empty.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__CUDACC__)
#define AREQ_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define AREQ_SIMD_CLONES
#endif
