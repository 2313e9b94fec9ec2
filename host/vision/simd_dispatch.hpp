#pragma once
// Runtime dispatch for the auto-vectorised kernels. On x86-64 a kernel marked
// GE_VECTOR_CLONES is compiled three times (baseline SSE2, AVX2, and x86-64-v4: AVX-512 F/BW/
// DQ/VL, whose unsigned byte compares and mask registers shorten the byte kernels) and the
// loader picks the best one for the CPU (GCC/Clang target_clones, an ifunc), so one portable
// binary uses AVX2 or AVX-512 where they exist. ARM64 has NEON in its baseline, so nothing is
// needed there. The helpers a dispatched kernel calls are GE_INLINE so each clone gets its own
// vectorised copy. Kernels stay plain C++ loops: no intrinsics per instruction set.

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__SANITIZE_THREAD__) && \
    !defined(__SANITIZE_ADDRESS__)
#define GE_VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#else
#define GE_VECTOR_CLONES
#endif

#define GE_INLINE inline __attribute__((always_inline))
