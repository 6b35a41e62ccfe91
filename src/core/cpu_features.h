// Which instruction-set extensions this CPU (and its OS) offers, for the kernels that have a version per
// instruction set (the accurate integrator's block path, the span crossings). Each kernel picks once; every version
// gives the same bits (their tests compare them).
#pragma once

namespace tetscan {

inline bool cpuHasAvx2() {
    __builtin_cpu_init(); // needed when this runs before main (a static integrator)
    return __builtin_cpu_supports("avx2");
}

// avx512f, avx512dq and avx512vl (the subsets the AVX-512 kernels use). libgcc's (and compiler-rt's) test also
// checks that the OS saves the zmm and mask registers (XGETBV).
inline bool cpuHasAvx512() {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
           __builtin_cpu_supports("avx512vl");
}

} // namespace tetscan
