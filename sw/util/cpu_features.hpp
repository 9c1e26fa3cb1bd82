#pragma once

// What the CPU the program runs on can do, for the passes that choose their instructions at
// run time (the build itself stays portable x86-64).

namespace rheosim {

inline bool cpu_has_avx2() {
#if defined(__x86_64__) || defined(__i386__)
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

}  // namespace rheosim
