// The programs' allocation policy (sw/util/huge_page_allocation.cpp), linked into this test
// program as into rheosim: blocks of 2 MB and more start on a 2 MB boundary and their mapping
// is marked for transparent huge pages; blocks from 128 KB start on such a boundary too, so
// that their placement does not vary from process to process; smaller ones are ordinary; and
// large blocks come from the heap. The kernel's own record of the mappings (/proc/self/smaps
// and maps) is the independent witness of the mark and of where a block lies.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <new>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sw/util/huge_page_allocation.hpp"

namespace {

constexpr std::uintptr_t kHugePageBytes = std::uintptr_t{2} << 20;

// The VmFlags of the mapping that holds `address`, as /proc/self/smaps lists them.
std::set<std::string> mapping_flags(const void* address) {
  const auto at = reinterpret_cast<std::uintptr_t>(address);
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    std::uintptr_t begin = 0, end = 0;
    char dash = 0;
    std::istringstream header(line);
    if (header >> std::hex >> begin >> dash >> end && dash == '-') {
      inside = begin <= at && at < end;
    } else if (inside && line.rfind("VmFlags:", 0) == 0) {
      std::istringstream words(line.substr(8));
      std::set<std::string> flags;
      for (std::string flag; words >> flag;)
        flags.insert(flag);
      return flags;
    }
  }
  return {};
}

// The name of the mapping that holds `address`, as /proc/self/maps gives it (empty for none).
std::string mapping_name(const void* address) {
  const auto at = reinterpret_cast<std::uintptr_t>(address);
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    std::uintptr_t begin = 0, end = 0;
    char dash = 0;
    std::istringstream fields(line);
    if (!(fields >> std::hex >> begin >> dash >> end) || dash != '-' || at < begin || at >= end)
      continue;
    std::string permissions, offset, device, inode, name;
    fields >> permissions >> offset >> device >> inode >> name;
    return name;
  }
  return {};
}

TEST(HugePageAllocation, LargeBlocksStartOnAHugePageAndAreMarkedForHugePages) {
  if (!rheosim::kHugePageAllocationPolicy) GTEST_SKIP() << "a sanitizer's operator new is in use";
  std::vector<double> large(std::size_t{1} << 20);  // 8 MB
  std::unique_ptr<char[]> array(new (std::nothrow) char[3 << 20]);
  ASSERT_NE(array, nullptr);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(large.data()) % kHugePageBytes, 0u);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(array.get()) % kHugePageBytes, 0u);
  // A block of a lattice's per-point arrays (30^3 points' positions) is placed the same way,
  // as is one of exactly the threshold, 128 KB.
  std::vector<double> per_point(3 * 27000, 1.0);
  std::unique_ptr<char[]> threshold(new char[128 << 10]);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(per_point.data()) % kHugePageBytes, 0u);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(threshold.get()) % kHugePageBytes, 0u);
  EXPECT_EQ(per_point.back(), 1.0);
  // A small block is an ordinary one, usable as any.
  std::vector<int> small(1000, 7);
  EXPECT_EQ(small[999], 7);
  // Large blocks come from the heap (glibc's brk heap, "[heap]" in the kernel's map), so that
  // a freed one's pages serve the next.
  EXPECT_TRUE(rheosim::large_blocks_kept_in_heap());
  EXPECT_EQ(mapping_name(large.data()), "[heap]");
  EXPECT_EQ(mapping_name(per_point.data()), "[heap]");
  if (!std::filesystem::exists("/sys/kernel/mm/transparent_hugepage"))
    GTEST_SKIP() << "this kernel has no transparent huge pages";
  EXPECT_EQ(mapping_flags(large.data()).count("hg"), 1u) << "the 8 MB block is not marked";
  EXPECT_EQ(mapping_flags(array.get()).count("hg"), 1u) << "the nothrow array is not marked";
}

}  // namespace
