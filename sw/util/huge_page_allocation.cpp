// The program's allocation policy for large blocks: linked into the executables (an object
// library, not part of rheosim_sw), it replaces the global operator new.
//
// Why huge pages: a large object's arrays (positions, element tables, damper lengths:
// megabytes each at 40^3) are touched a 4 KB page at a time. On this kind of machine (a
// virtual machine, Linux with transparent huge pages on "madvise") every first touch of a page
// is a fault costing microseconds, a quarter or more of a large set-up; and the force passes
// then stream their tables through far more TLB entries than the cache can hold. A block of
// 2 MB or more is therefore placed on a 2 MB boundary and marked for huge pages
// (MADV_HUGEPAGE) before this block touches it: a 40^3 set-up took about half the time, and its
// steps 5-7 % less. (Where the block reuses heap memory, below, pages an earlier block already
// touched keep their size; a 40^3 run still held 117 MB in huge pages, against 94 MB while
// every large block was a fresh mapping.) Without transparent huge pages the mark changes nothing.
// It is what glibc's glibc.malloc.hugetlb=1 tunable does, applied without the user having to know
// it.
//
// Why blocks from 128 KB on start on a 2 MB boundary too: glibc used to map such blocks on
// their own, and now takes them from the heap (below), at addresses that address-space
// randomisation moves by whole 4 KB pages from one process to the next. Where the force
// passes' per-point arrays (positions, velocities, forces: 0.2 to 1.5 MB from 20^3 to 40^3)
// then fell relative to each other and to the big tables decided the speed of a whole run.
// On one thread the ordered 20^3 press_platen ran at 1.62 instead of 2.06 x 10^8 element
// evaluations/s in every process, a shuffled 30^3 lattice at 1.52 instead of 1.91, the
// ordered 40^3 at 1.46 instead of 1.79 in about two processes of five; without randomisation
// (setarch -R) every 40^3 run was fast. Which cache structure the placements collide in is
// not known (this CPU's counters are not visible in the virtual machine); on one boundary,
// as here, every run measured was fast.
//
// What that costs: little memory. A placed block is a piece of the heap (from about 30 MB, a
// mapping) of its size plus up to 2 MB, the rest of the 2 MB returned to the heap for other
// blocks, which may touch it. Such a block is not marked for huge pages itself, though it may
// lie in a range an earlier large block marked. Where transparent huge pages are "always" on,
// the kernel may back one alone in its 2 MB with a whole huge page: at most 2 MB a block, the
// trade of memory for speed that setting makes everywhere. (Marking them for none instead
// cost about 1 % at 40^3.)
//
// Blocks come from posix_memalign or malloc, so the library's default operator delete (free)
// releases both kinds. The nothrow and array forms call this one; the aligned forms
// (std::align_val_t, for types aligned beyond 16 bytes, of which the project has none on the
// heap) are the library's own and follow no policy. Under a sanitizer, which brings its own
// operator new, nothing is replaced.

#include "sw/util/huge_page_allocation.hpp"

#include <malloc.h>
#include <sys/mman.h>

#include <climits>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

namespace {

constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
constexpr std::size_t kPageBytes = 4096;

}  // namespace

namespace rheosim {

void* allocate_on_huge_page_boundary(std::size_t bytes) noexcept {
  void* block = nullptr;
  if (posix_memalign(&block, kHugePageBytes, bytes) != 0) return nullptr;
  if (bytes < kHugePageBytes) return block;
  // A hint: where the kernel has no transparent huge pages it fails, and nothing changes.
  const std::size_t advised = (bytes + kPageBytes - 1) / kPageBytes * kPageBytes;
  madvise(block, advised, MADV_HUGEPAGE);
  return block;
}

}  // namespace rheosim

#ifndef RHEOSIM_NO_ALLOCATION_POLICY

namespace {

// glibc's default threshold for mapping a block on its own (M_MMAP_THRESHOLD).
constexpr std::size_t kPlacedBytes = std::size_t{128} << 10;

// Why large blocks come from the heap, and freed ones stay there: a set-up builds many large
// temporaries (the scenario's arrays, the tables in the engine's numbering, their
// permutations), and glibc mapped each on its own and unmapped it when freed, so that the next
// one was a fresh mapping whose every page the kernel zeroed at its first touch. That zeroing
// took a quarter of a 40^3 set-up's samples. From the heap, a freed block's pages serve the
// next one as they are: a one-step 40^3 golden run took 0.240 instead of 0.337 s (median of 11
// alternated pairs). The cost is memory held: its largest resident set went from 146 to 162 MB
// (a checked 40^3 co-simulation's from 336 to 364 MB), and what a set-up frees stays resident
// while the run goes on (up to kKeptFreeBytes at the heap's top; glibc never returns free
// memory inside the heap anyway). Blocks of glibc's largest threshold, 32 MB, and up (with
// posix_memalign's 2 MB of room, from about 30 MB) are still mapped on their own. This
// overrides the user's MALLOC_MMAP_THRESHOLD_ and glibc.malloc tunables for these two values.
constexpr std::size_t kHeapBlockBytes = std::size_t{32} << 20;
constexpr std::size_t kKeptFreeBytes = std::size_t{256} << 20;  // the heap is trimmed beyond
static_assert(kHeapBlockBytes <= INT_MAX && kKeptFreeBytes <= INT_MAX, "mallopt takes an int");

// Set before the first large block (the first call of try_allocate that takes one).
bool keep_large_blocks_in_heap() {
  static const bool kept = mallopt(M_MMAP_THRESHOLD, static_cast<int>(kHeapBlockBytes)) != 0 &&
                           mallopt(M_TRIM_THRESHOLD, static_cast<int>(kKeptFreeBytes)) != 0;
  return kept;
}

void* try_allocate(std::size_t bytes) {
  if (bytes < kPlacedBytes) return std::malloc(bytes ? bytes : 1);
  keep_large_blocks_in_heap();
  return rheosim::allocate_on_huge_page_boundary(bytes);
}

void* allocate(std::size_t bytes) {
  for (;;) {
    if (void* block = try_allocate(bytes)) return block;
    std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}

}  // namespace

void* operator new(std::size_t bytes) {
  return allocate(bytes);
}
void* operator new[](std::size_t bytes) {
  return allocate(bytes);
}

#endif

namespace rheosim {

bool large_blocks_kept_in_heap() {
#ifndef RHEOSIM_NO_ALLOCATION_POLICY
  return keep_large_blocks_in_heap();
#else
  return false;
#endif
}

}  // namespace rheosim
