#pragma once

// What the CPU the program runs on can do, for the passes that choose their instructions at
// run time (the build itself stays portable x86-64).

// Marks a function compiled for AVX2, to be called only where cpu_has_avx2(): only such
// functions use AVX2 instructions. (A file built with -mavx2 would also compile for AVX2 the
// inline functions it shares with the rest of the program, std::min or a vector's data(), and
// unoptimised builds emit those as weak symbols, one of which the linker keeps for every
// caller: a CPU without AVX2 would then fault in portable code.) Intrinsics inlined into it
// need the mark on every function that calls them, lambdas included, which GCC does not mark.
#define RHEOSIM_TARGET_AVX2 __attribute__((target("avx2")))

namespace rheosim {

inline bool cpu_has_avx2() {
#if defined(__x86_64__) || defined(__i386__)
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

}  // namespace rheosim
