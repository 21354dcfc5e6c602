#pragma once
/// Heap-allocation counter for proving that a real-time thread never allocates.
///
/// Linking the target hvt::alloc_counter replaces malloc/calloc/realloc/memalign/
/// posix_memalign/aligned_alloc for the whole executable (operator new goes through malloc).
/// A thread that calls ArmThisThread() has every allocation it makes counted — C and C++,
/// including inside DDS vendor libraries — until DisarmThisThread(). Without that target the
/// functions below are no-ops that report Available() == false.

#include <cstdint>

namespace hvt::rt {

struct AllocCounter {
  /// True when the counting allocator is linked into this executable.
  static bool Available() noexcept;
  static void ArmThisThread() noexcept;
  static void DisarmThisThread() noexcept;
  /// Allocations made by armed threads since start (all threads together).
  static uint64_t ArmedAllocations() noexcept;
};

}  // namespace hvt::rt
