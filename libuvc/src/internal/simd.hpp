// Batch kernels are built twice on x86-64 ELF targets (AVX2 and baseline), chosen at load time.
// IEEE add/mul/div/sqrt round the same in vector and scalar form and nothing is contracted into
// FMA, so both builds give bit-identical results (tests compare them with scalar code).
#pragma once

#if defined(__x86_64__) && defined(__ELF__) && !defined(__clang__) && !defined(UVC_NO_CLONES)
// (hidden spelled out: GCC gives the clones' resolver default visibility despite -fvisibility=hidden)
#define UVC_CLONES __attribute__((target_clones("avx2", "default"), visibility("hidden")))
#else
#define UVC_CLONES
#endif
