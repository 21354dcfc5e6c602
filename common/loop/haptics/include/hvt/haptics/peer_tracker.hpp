#pragma once
/// Which incarnation of the peer the loop listens to (safety issue, part 2).
///
/// Every haptic_node draws a random incarnation id at start and puts it in each HapticState.
/// The tracker runs on the DDS receive thread for every sample under the peer's name:
///  * a new incarnation (a restarted peer) is accepted at once, and sequence numbers are
///    checked per incarnation, so a restarted peer is never refused as "sequence backwards";
///  * two incarnations live at once under one name (two nodes started as the same user) are a
///    duplicate user: every sample is refused until only one has been live for `hold_ns`.
/// Real-time safe (noexcept, no allocation): a fixed table of the last few incarnations.

#include <array>
#include <atomic>
#include <cstdint>

#include "hvt/core/messages.hpp"
#include "hvt/device/device.hpp"
#include "hvt/haptics/peer_validation.hpp"

namespace hvt::haptics {

struct PeerTrackerConfig {
  /// An incarnation is live while its last sample is younger than this [ns].
  int64_t live_window_ns = 50'000'000;
  /// After two live incarnations were seen, refuse everything for this long [ns].
  int64_t duplicate_hold_ns = 500'000'000;
};

class PeerTracker {
 public:
  explicit PeerTracker(const PeerTrackerConfig& config = {}) noexcept : config_(config) {}

  /// Validates one sample of the peer's name that arrived at `arrival_ns` (receive thread).
  /// Returns kAccepted, a validation rejection, or kDuplicateUser. Real-time safe.
  [[nodiscard]] Rejection Check(const core::HapticStateMsg& m, const device::DeviceLimits& limits,
                                int64_t arrival_ns) noexcept;

  /// Incarnation of the last accepted sample (0 before the first). Any thread.
  uint64_t current() const noexcept { return current_.load(std::memory_order_relaxed); }
  /// How many times a new incarnation was accepted after the first. Any thread.
  uint64_t restarts() const noexcept { return restarts_.load(std::memory_order_relaxed); }
  /// True while samples are refused as a duplicate user. Any thread.
  bool duplicate() const noexcept { return duplicate_.load(std::memory_order_relaxed); }
  /// How many times a duplicate user was detected (rising edges). Any thread.
  uint64_t duplicates_detected() const noexcept {
    return duplicates_.load(std::memory_order_relaxed);
  }
  /// Sequence gaps of the current incarnation (samples lost on the link).
  uint64_t lost() const noexcept { return lost_.load(std::memory_order_relaxed); }

 private:
  struct Entry {
    uint64_t incarnation = 0;
    int64_t last_arrival_ns = 0;
    uint64_t last_sequence = 0;  ///< last accepted sequence of this incarnation
    bool used = false;
  };
  Entry& Find(uint64_t incarnation, int64_t arrival_ns) noexcept;

  PeerTrackerConfig config_;
  std::array<Entry, 4> table_{};
  int64_t duplicate_until_ns_ = 0;
  std::atomic<uint64_t> current_{0};
  std::atomic<uint64_t> restarts_{0};
  std::atomic<uint64_t> duplicates_{0};
  std::atomic<uint64_t> lost_{0};
  std::atomic<bool> duplicate_{false};
  bool have_current_ = false;
};

}  // namespace hvt::haptics
