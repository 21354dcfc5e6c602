#include "hvt/rt/alloc_counter.hpp"

#include <gtest/gtest.h>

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
  int* volatile p = new int(3);   // volatile: the compiler may not elide the pair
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

}  // namespace
}  // namespace hvt::rt
