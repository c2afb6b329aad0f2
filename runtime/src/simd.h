// The instruction sets the renderer's stages use and the CPU checks that choose them at init
// (Renderer::setSimd): SSE2 on every x86-64, AVX2 and AVX-512 (F, BW, VL) when the CPU has them,
// NEON on ARM. Each stage's per-ISA kernels are in headers beside it (texture_from_c_*.h,
// triangle_walk_*.h); every form computes the portable code's integers.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>  // SSE2 always; the AVX2 and AVX-512 kernels only when the CPU has them
#define AAMRT_HAVE_AVX2 1
#elif defined(__SSE2__)
#include <emmintrin.h>
#elif defined(__ARM_NEON)
#include <arm_neon.h>
#endif

namespace aamrt::detail {

#if AAMRT_HAVE_AVX2

#define AAMRT_AVX2 __attribute__((target("avx2")))
#define AAMRT_AVX512 __attribute__((target("avx2,avx512f,avx512bw,avx512vl")))

// GCC 12's AVX-512 headers build their "undefined" registers by self-initialisation, which
// -Wuninitialized reports at every inlined use (GCC bug 105593): silenced for the AVX-512
// kernels only, between AAMRT_AVX512_BEGIN and AAMRT_AVX512_END (texture_from_c_avx512.h,
// triangle_walk_avx512.h).
#if defined(__clang__)
#define AAMRT_AVX512_BEGIN _Pragma("GCC diagnostic push") _Pragma("GCC diagnostic ignored \"-Wuninitialized\"")
#else
#define AAMRT_AVX512_BEGIN                                                                                          \
    _Pragma("GCC diagnostic push") _Pragma("GCC diagnostic ignored \"-Wuninitialized\"")                          \
        _Pragma("GCC diagnostic ignored \"-Wmaybe-uninitialized\"")
#endif
#define AAMRT_AVX512_END _Pragma("GCC diagnostic pop")

// Whether this CPU runs the AVX2 kernels (the OS must also save the AVX state, which
// __builtin_cpu_supports checks through the same cpuid bits the kernel exposes).
inline bool cpuHasAvx2()
{
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2");
}

// Whether this CPU (and the OS) runs the AVX-512 kernels.
inline bool cpuHasAvx512()
{
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl");
}

#else

inline bool cpuHasAvx2() { return false; }
inline bool cpuHasAvx512() { return false; }

#endif

}  // namespace aamrt::detail
