#pragma once
// Runtime dispatch of the hot constraint kernels. Binaries stay portable (no -march=native by
// default), but on x86-64 GCC also compiles each marked kernel for x86-64-v3 (AVX2 + FMA) and picks
// the clone at load time from the CPU (GCC manual, "Common Function Attributes", target_clones).
// With FMA the results differ from the baseline build in the last bits, identically on every
// thread count, so the bit-identical 1-vs-2-thread property holds on any one machine.
// PBDWOOD_NATIVE (which compiles everything for the build machine) and other compilers get plain
// functions.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__AVX2__) && \
    !defined(PBDWOOD_NO_KERNEL_CLONES)
#define PBDWOOD_KERNEL __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define PBDWOOD_KERNEL
#endif
