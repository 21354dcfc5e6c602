#include "hvt/haptics/peer_tracker.hpp"

namespace hvt::haptics {

PeerTracker::Entry& PeerTracker::Find(uint64_t incarnation, int64_t arrival_ns) noexcept {
  Entry* oldest = &table_[0];
  for (Entry& e : table_) {
    if (e.used && e.incarnation == incarnation) return e;
  }
  for (Entry& e : table_) {
    if (!e.used) {
      oldest = &e;
      break;
    }
    if (e.last_arrival_ns < oldest->last_arrival_ns) oldest = &e;
  }
  *oldest = Entry{incarnation, arrival_ns, 0, true};
  return *oldest;
}

Rejection PeerTracker::Check(const core::HapticStateMsg& m, const device::DeviceLimits& limits,
                             int64_t arrival_ns) noexcept {
  Entry& e = Find(m.incarnation, arrival_ns);
  e.last_arrival_ns = arrival_ns;
  int live = 0;
  for (const Entry& o : table_) {
    if (o.used && arrival_ns - o.last_arrival_ns <= config_.live_window_ns) ++live;
  }
  if (live >= 2) {
    if (!duplicate_.load(std::memory_order_relaxed)) {
      duplicates_.fetch_add(1, std::memory_order_relaxed);
    }
    duplicate_.store(true, std::memory_order_relaxed);
    duplicate_until_ns_ = arrival_ns + config_.duplicate_hold_ns;
    return Rejection::kDuplicateUser;
  }
  if (arrival_ns < duplicate_until_ns_) return Rejection::kDuplicateUser;
  duplicate_.store(false, std::memory_order_relaxed);

  const Rejection r = ValidateHapticState(m, limits, e.last_sequence);
  if (r != Rejection::kAccepted) return r;
  if (e.last_sequence != 0 && m.sequence_number > e.last_sequence + 1) {
    lost_.fetch_add(m.sequence_number - e.last_sequence - 1, std::memory_order_relaxed);
  }
  e.last_sequence = m.sequence_number;
  if (!have_current_ || m.incarnation != current_.load(std::memory_order_relaxed)) {
    if (have_current_) restarts_.fetch_add(1, std::memory_order_relaxed);
    have_current_ = true;
    current_.store(m.incarnation, std::memory_order_relaxed);
  }
  return Rejection::kAccepted;
}

}  // namespace hvt::haptics
