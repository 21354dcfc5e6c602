#pragma once
/// Figures of one haptic loop run: latency of the peer exchange, loop timing, validation.

#include <array>
#include <atomic>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hvt/haptics/peer_validation.hpp"
#include "hvt/rt/histogram.hpp"

namespace hvt::haptics {

struct LoopStats {
  // Written by the receive thread (peer filter).
  rt::Histogram oneway;               ///< send time → hand-over in this process
  std::atomic<uint64_t> received{0};  ///< peer samples that arrived (accepted or not)
  std::atomic<uint64_t> lost{0};      ///< gaps in the peer's sequence numbers
  std::array<std::atomic<uint64_t>, static_cast<std::size_t>(Rejection::kCount)> rejected{};
  rt::Histogram contact_latency;      ///< own pose sent → its Contact back from vr_server
  std::atomic<uint64_t> contacts{0};  ///< Contact samples received for this user
  std::atomic<uint64_t> contacts_rejected{0};        ///< of those, dropped by IsValidContact
  std::atomic<uint64_t> presence_write_failures{0};  ///< twin watch writes refused (its thread)

  // Written by the loop thread.
  rt::Histogram age_at_use;  ///< send time → the tick that first used the sample
  rt::Histogram period;      ///< tick-to-tick period
  rt::Histogram jitter;      ///< |period − nominal|
  rt::Histogram tick_work;   ///< compute time of one tick
  uint64_t ticks = 0;
  uint64_t missed_deadlines = 0;      ///< periods over 2× nominal
  uint64_t stale = 0;                 ///< ticks with no new peer sample since the last tick
  uint64_t fresh = 0;                 ///< ticks that used a new peer sample
  uint64_t records_dropped = 0;       ///< trial records the full ring refused (record_dropped)
  uint64_t events_dropped = 0;        ///< loop events the full ring refused
  uint64_t state_write_failures = 0;  ///< inline state writes the vendor refused
  uint64_t loop_allocations = 0;      ///< heap allocations on the loop thread after warm-up
  /// Allocations inside the vendor's state write (Cyclone's message pool, README "The 1 kHz
  /// thread"), not in loop_allocations; match_allocations are those right after a new match.
  uint64_t write_allocations = 0;
  uint64_t match_allocations = 0;
  /// Where the first counted allocations (write and loop) came from (rt::AllocCounter::Sites()),
  /// filled when the loop ends.
  std::vector<std::string> loop_allocation_sites;
  bool allocations_counted = false;  ///< the counting allocator was linked in

  uint64_t TotalRejected() const noexcept;
  /// Every figure as JSON (µs): oneway_us.{p50,p90,p99,p999,max}, age_at_use_us, ...
  nlohmann::json ToJson() const;
};

}  // namespace hvt::haptics
