#pragma once
// The widest SIMD instruction set of this CPU that afford's kernels have a copy for: 2 AVX-512
// (AVX-512F), 1 AVX2, 0 the baseline (any other CPU or compiler). Kernels with several copies
// compute the same bits on every level; tests step their level down to check it.
namespace afford {

inline int cpu_simd_level() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  static const int level = __builtin_cpu_supports("avx512f") ? 2 : __builtin_cpu_supports("avx2") ? 1 : 0;
  return level;
#else
  return 0;
#endif
}

}  // namespace afford
