#pragma once
/// Monotonic time. Every sample carries its send time from CLOCK_MONOTONIC so that one-way
/// latency is exact between processes on one host. Real-time safe.

#include <cstdint>
#include <ctime>

namespace hvt::core {

/// CLOCK_MONOTONIC in nanoseconds. Real-time safe (vDSO, no syscall on x86_64).
inline int64_t MonotonicNs() noexcept {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

}  // namespace hvt::core
