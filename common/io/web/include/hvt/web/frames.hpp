#pragma once
/// What the pages' frames share: a role's name and the offset that turns a sample's
/// CLOCK_MONOTONIC send time into the wall clock a browser reads (same host).
#include <time.h>

#include <cstdint>

#include "hvt/core/messages.hpp"

namespace hvt::web {

inline const char* RoleName(core::WireRole r) noexcept {
  return r == core::WireRole::kTrainer ? "trainer"
         : r == core::WireRole::kModel ? "model"
                                       : "student";
}

/// CLOCK_REALTIME − CLOCK_MONOTONIC [ns], read now.
inline int64_t RealtimeMinusMonotonicNs() noexcept {
  timespec rt, mono;
  clock_gettime(CLOCK_REALTIME, &rt);
  clock_gettime(CLOCK_MONOTONIC, &mono);
  return (static_cast<int64_t>(rt.tv_sec) - mono.tv_sec) * 1'000'000'000LL +
         (rt.tv_nsec - mono.tv_nsec);
}

}  // namespace hvt::web
