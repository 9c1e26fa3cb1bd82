#pragma once

// The baseline the golden model's speed is measured against: the force pass as anyone would
// first write it. Structure-of-arrays positions and velocities, one scatter pass over the
// element table, compiled with -O3 -march=native and FMA allowed (textbook_force_pass.cpp).

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <vector>

#include "sw/util/huge_page_allocation.hpp"

namespace rheosim::bench {

// The textbook's arrays are allocated as a plain program's would be, not by the programs'
// allocation policy (sw/util/huge_page_allocation.cpp), which puts every block of 128 KB or
// more on a 2 MB boundary. That placement is the golden model's, chosen for its
// array-of-structures rows: here it would start the nine per-point arrays (512 KB each at
// 40^3) at the same offset, and the loop ran at 0.93 instead of 1.35 x 10^8 element
// evaluations/s. Blocks of 2 MB and more still go on huge pages, as they did for both before,
// so that the baseline keeps what it had. The policy's heap thresholds (large blocks from the
// heap, freed ones kept) are process-wide and apply here too; the loop's rate did not move
// with them (1.77 x 10^8 before, 1.75-1.76 after).
template <class T>
struct PlainAllocator {
  using value_type = T;
  static_assert(alignof(T) <= alignof(std::max_align_t), "malloc aligns no further");
  PlainAllocator() = default;
  template <class U>
  PlainAllocator(const PlainAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    if (n > SIZE_MAX / sizeof(T)) throw std::bad_array_new_length();
    const std::size_t bytes = n * sizeof(T);
    constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
    void* block = bytes < kHugePageBytes ? std::malloc(bytes ? bytes : 1)
                                         : allocate_on_huge_page_boundary(bytes);
    if (!block) throw std::bad_alloc();
    return static_cast<T*>(block);
  }
  void deallocate(T* p, std::size_t) { std::free(p); }
  template <class U>
  bool operator==(const PlainAllocator<U>&) const {
    return true;
  }
  template <class U>
  bool operator!=(const PlainAllocator<U>&) const {
    return false;
  }
};

template <class T>
using PlainArray = std::vector<T, PlainAllocator<T>>;

struct TextbookLattice {
  PlainArray<double> x, y, z, vx, vy, vz;  // per point
  PlainArray<double> fx, fy, fz;           // per point, written by the pass
  struct Element {
    std::uint32_t start, end, material;
    double natural_length;
  };
  PlainArray<Element> elements;
  PlainArray<double> damper_length, damper_rate;  // per element
  struct Material {
    double k1, c1, c2, inv_c1_plus_c2;
  };
  PlainArray<Material> materials;
};

// An n^3 cube with face diagonals in generator order (ordered), at rest with D = l - L, the
// points moved a little so that forces are not zero.
TextbookLattice make_textbook_lattice(int n);

// One force pass: zero the forces, then for every element f e to its end and -f e to its start.
void textbook_force_pass(TextbookLattice& lattice);

}  // namespace rheosim::bench
