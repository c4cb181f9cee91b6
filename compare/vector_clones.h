#pragma once
/// SHADECHECK_VECTOR_CLONES marks a hot loop's function to be built for
/// AVX2/FMA as well as for the baseline, the version picked at load time (GCC
/// function multiversioning), so that the machine need not have AVX2.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SHADECHECK_VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define SHADECHECK_VECTOR_CLONES
#endif
