#pragma once
/// Heap-allocation counter for proving that a real-time thread never allocates.
///
/// Linking the target hvt::alloc_counter replaces malloc/calloc/realloc/memalign/
/// posix_memalign/aligned_alloc for the whole executable (operator new goes through malloc).
/// A thread that calls ArmThisThread() has every allocation it makes counted — C and C++,
/// including inside DDS vendor libraries — until DisarmThisThread(). Without that target the
/// functions below are no-ops that report Available() == false.

#include <cstdint>
#include <string>
#include <vector>

namespace hvt::rt {

struct AllocCounter {
  /// True when the counting allocator is linked into this executable.
  static bool Available() noexcept;
  static void ArmThisThread() noexcept;
  static void DisarmThisThread() noexcept;
  /// Allocations made by armed threads since start (all threads together).
  static uint64_t ArmedAllocations() noexcept;
  /// Where the first counted allocations came from (at most kMaxSites, every thread): one
  /// string per allocation, "size N:" and its call stack, innermost first, one frame per line
  /// as glibc's backtrace_symbols prints it (module(symbol+offset) [address]; resolve the
  /// offset with addr2line -e MODULE). The stack is taken with the counting switched off, so
  /// capturing it is never itself counted. Not real-time safe: call after the thread stopped.
  static constexpr int kMaxSites = 4;
  static std::vector<std::string> Sites();
};

}  // namespace hvt::rt
