// Function multi-versioning for the hot kernels: with GCC on x86-64 Linux, DSRSIC_TARGET_CLONES builds an
// x86-64-v3 (AVX2/FMA) clone next to the baseline one and picks it at load time (ifunc), so one binary runs
// everywhere and uses the wider vectors where they exist. No -march flag is needed. Results are
// deterministic on a given machine for any thread count; FMA contraction may change the last bits between
// machines with and without AVX2. Disable with -DDSRSIC_MULTIVERSION=OFF.
#pragma once

#if defined(DSRSIC_USE_MULTIVERSION) && defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
    defined(__linux__)
#define DSRSIC_TARGET_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define DSRSIC_TARGET_CLONES
#endif
