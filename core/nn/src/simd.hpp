#pragma once
// The element-wise loops are compiled for AVX-512 and AVX2 beside the baseline and picked at
// run time (GCC function multi-versioning): the build stays portable.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define FLOWCALIB_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define FLOWCALIB_SIMD_CLONES
#endif
