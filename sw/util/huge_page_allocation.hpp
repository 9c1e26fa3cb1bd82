#pragma once

// Whether this build carries the programs' huge-page allocation policy
// (huge_page_allocation.cpp): not under a sanitizer, which brings its own operator new.

#include <cstddef>

namespace rheosim {

// A block of `bytes` on a 2 MB boundary, its mapping marked for transparent huge pages where
// it is 2 MB or more; nullptr if there is no memory. Released with std::free. The policy's own
// allocation from 128 KB, and the one a caller outside the policy can ask for by name.
void* allocate_on_huge_page_boundary(std::size_t bytes) noexcept;

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define RHEOSIM_NO_ALLOCATION_POLICY
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define RHEOSIM_NO_ALLOCATION_POLICY
#endif

// Whether large blocks come from the heap and freed ones stay there for the next (the policy's
// mallopt settings took); false without the policy. Defined with the policy's object, so only
// programs that link it may call this.
bool large_blocks_kept_in_heap();

#ifdef RHEOSIM_NO_ALLOCATION_POLICY
inline constexpr bool kHugePageAllocationPolicy = false;
#else
inline constexpr bool kHugePageAllocationPolicy = true;
#endif

}  // namespace rheosim
