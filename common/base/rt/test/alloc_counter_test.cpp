#include "hvt/rt/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

namespace hvt::rt {
namespace {

TEST(AllocCounter, CountsNewAndMallocOnArmedThreadOnly) {
  ASSERT_TRUE(AllocCounter::Available());
  const uint64_t before = AllocCounter::ArmedAllocations();
  std::thread other([] {
    for (int i = 0; i < 100; ++i) std::make_unique<int>(i);
  });
  AllocCounter::ArmThisThread();
  int* volatile p = new int(3);  // volatile: the compiler may not elide the pair
  void* volatile m = std::malloc(16);
  AllocCounter::DisarmThisThread();
  other.join();
  std::free(m);
  delete p;
  EXPECT_EQ(AllocCounter::ArmedAllocations() - before, 2u);
}

TEST(AllocCounter, VectorGrowthIsCaught) {
  const uint64_t before = AllocCounter::ArmedAllocations();
  std::vector<int> v;
  AllocCounter::ArmThisThread();
  v.push_back(1);
  AllocCounter::DisarmThisThread();
  EXPECT_GE(AllocCounter::ArmedAllocations() - before, 1u);
}

// The tests of this file share one process: the first kMaxSites counted allocations are the
// ones recorded, so this test looks for its size among them.
TEST(AllocCounter, RecordsWhereTheFirstAllocationsCameFrom) {
  AllocCounter::ArmThisThread();
  void* volatile m = std::malloc(4321);
  AllocCounter::DisarmThisThread();
  std::free(m);
  const auto sites = AllocCounter::Sites();
  ASSERT_GE(sites.size(), 1u);
  ASSERT_LE(sites.size(), static_cast<std::size_t>(AllocCounter::kMaxSites));
  bool found = false;
  for (const auto& s : sites) found = found || s.rfind("size 4321:\n  ", 0) == 0;
  EXPECT_TRUE(found) << sites.front();
  // Each has a stack: at least the interposed malloc and its caller.
  EXPECT_GE(std::count(sites.front().begin(), sites.front().end(), '\n'), 2);
}

}  // namespace
}  // namespace hvt::rt
