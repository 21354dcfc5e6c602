#pragma once
/// Start-up of a real-time thread and the periodic timer on absolute deadlines.

#include <time.h>

#include <cstdint>
#include <string>

namespace hvt::rt {

struct RealtimeOptions {
  bool enable = false;  ///< --rt: SCHED_FIFO + mlockall + CPU affinity
  int priority = 80;    ///< SCHED_FIFO priority
  int cpu = -1;         ///< CPU to pin to (-1 = leave as is)
  /// With enable: also give the process's other (DDS) threads SCHED_FIFO (RaiseOtherThreads).
  /// false: they stay under CFS. Chosen by measurement: README "The 1 kHz thread".
  bool fifo_other_threads = true;
};

/// Applies `opt` to the calling thread. Never fails hard: for each step that is not
/// permitted, prints one clear line on stderr (prefixed with `who`) and continues.
/// Returns a one-line summary ("rt: SCHED_FIFO 80, memory locked, cpu 1").
std::string ApplyRealtime(const RealtimeOptions& opt, const char* who);

/// mlockall(MCL_CURRENT | MCL_FUTURE): no page fault on a real-time path. Prints one line
/// (prefixed with `who`) and returns false when not permitted.
bool LockMemory(const char* who);

/// Gives every thread of this process that still runs under SCHED_OTHER the policy
/// SCHED_FIFO at `priority` — used with --rt for the DDS vendors' receive and event threads,
/// which otherwise wait behind ordinary load before handing a sample over. Threads created
/// later by a SCHED_FIFO thread inherit its policy. Returns how many threads were raised;
/// prints one line and returns 0 when not permitted. `skip_caller`: leave the calling thread
/// as it is (vr_server's main thread, which goes on to start the HTTP threads under CFS).
int RaiseOtherThreads(int priority, const char* who, bool skip_caller = false);

/// Periodic wake-ups on absolute CLOCK_MONOTONIC deadlines (clock_nanosleep TIMER_ABSTIME),
/// so jitter never accumulates. Real-time safe.
class PeriodicTimer {
 public:
  explicit PeriodicTimer(int64_t period_ns) noexcept : period_ns_(period_ns) {}
  /// Sets the first deadline one period from now.
  void Start() noexcept;
  /// Sleeps until the next deadline. If the thread is more than one period late the deadline
  /// is moved forward (the missed periods are counted, not replayed). Returns the wake time.
  int64_t WaitNext() noexcept;
  int64_t period_ns() const noexcept { return period_ns_; }
  uint64_t skipped_periods() const noexcept { return skipped_; }

 private:
  int64_t period_ns_;
  timespec next_{};
  uint64_t skipped_ = 0;
};

}  // namespace hvt::rt
