// The element batch compiled once more with -mavx512ifma: fixed_element_batch_avx512_ifma, the
// same source with its products taken by IFMA's 52-bit multiply-adds where the operands allow
// (fixed_element_batch_avx512.cpp, "mul"). Called only where the processor has IFMA.

#include "hw/datapath/fixed_element_batch_avx512.cpp"  // NOLINT(bugprone-suspicious-include)
