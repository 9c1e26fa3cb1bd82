#pragma once

// Whether this build carries the programs' huge-page allocation policy
// (huge_page_allocation.cpp): not under a sanitizer, which brings its own operator new.

namespace rheosim {

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define RHEOSIM_NO_ALLOCATION_POLICY
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define RHEOSIM_NO_ALLOCATION_POLICY
#endif

#ifdef RHEOSIM_NO_ALLOCATION_POLICY
inline constexpr bool kHugePageAllocationPolicy = false;
#else
inline constexpr bool kHugePageAllocationPolicy = true;
#endif

}  // namespace rheosim
