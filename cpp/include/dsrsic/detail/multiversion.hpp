// Compiler-specific code generation for the hot kernels, each with a portable fallback (any C++17 compiler,
// e.g. MSVC, builds the library; only the speed differs, never the summation order).
//
// DSRSIC_TARGET_CLONES: function multi-versioning. With GCC >= 11 (which knows the x86-64-v3 level) on x86-64
// Linux (ifunc), it builds an x86-64-v3 (AVX2/FMA) clone next to the baseline one and picks it at load time,
// so one binary runs everywhere and uses the wider vectors where they exist. No -march flag is needed.
// Results are deterministic on a given machine for any thread count; FMA contraction may change the last
// bits between machines with and without AVX2. Disable with -DDSRSIC_MULTIVERSION=OFF. Elsewhere: nothing.
//
// DSRSIC_ALWAYS_INLINE: force inlining of a small helper into a (cloned) kernel, so that it is compiled for
// the clone's target. GCC/Clang: always_inline; MSVC: __forceinline; otherwise plain inline.
//
// DSRSIC_HAVE_VECTOR_EXT: the GCC/Clang vector extension (__attribute__((vector_size))) is available; code
// using it must provide a scalar fallback with the same operation order.
#pragma once

#if defined(DSRSIC_USE_MULTIVERSION) && defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 11 && \
    defined(__x86_64__) && defined(__linux__)
#define DSRSIC_TARGET_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define DSRSIC_TARGET_CLONES
#endif

// DSRSIC_X86_DISPATCH: 1 where DSRSIC_TARGET_CLONES makes clones; a kernel written with AVX2 intrinsics
// (a function with __attribute__((target("avx2")))) may then be chosen at run time by
// __builtin_cpu_supports, next to a portable version that gives the same results. 0 elsewhere.
#if defined(DSRSIC_USE_MULTIVERSION) && defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 11 && \
    defined(__x86_64__) && defined(__linux__)
#define DSRSIC_X86_DISPATCH 1
#else
#define DSRSIC_X86_DISPATCH 0
#endif

#if defined(__GNUC__) || defined(__clang__)
#define DSRSIC_ALWAYS_INLINE inline __attribute__((always_inline))
#define DSRSIC_HAVE_VECTOR_EXT 1
#elif defined(_MSC_VER)
#define DSRSIC_ALWAYS_INLINE __forceinline
#else
#define DSRSIC_ALWAYS_INLINE inline
#endif
