#pragma once
/// Latest-value slot between one producer side (DDS receive threads) and one real-time
/// consumer. A sequence lock: the consumer never blocks and never takes a lock; producers
/// serialise among themselves with a spin flag (they are never the real-time thread).

#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace hvt::transport {

template <class T>
class LatestSlot {
  static_assert(std::is_trivially_copyable_v<T>, "LatestSlot needs a trivially copyable T");

 public:
  /// Producer side. Not real-time: may spin briefly against another producer.
  void Store(const T& value, int64_t stamp_ns) noexcept {
    while (producer_busy_.test_and_set(std::memory_order_acquire)) {
    }
    const uint64_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    std::memcpy(&value_, &value, sizeof(T));
    stamp_ns_ = stamp_ns;
    seq_.store(s + 2, std::memory_order_release);
    producer_busy_.clear(std::memory_order_release);
  }

  /// Consumer side, real-time safe: copies the latest value if one was stored.
  /// `version` is a counter that increases with each Store (0 = nothing stored yet); compare
  /// it with the previous call's to tell a fresh sample from a stale one. Returns false if
  /// nothing was stored yet or the producer kept the slot busy for every retry.
  bool TryLoad(T& out, int64_t& stamp_ns, uint64_t& version) const noexcept {
    for (int attempt = 0; attempt < 8; ++attempt) {
      const uint64_t s1 = seq_.load(std::memory_order_acquire);
      if (s1 == 0) return false;
      if (s1 & 1u) continue;
      std::memcpy(&out, &value_, sizeof(T));
      const int64_t stamp = stamp_ns_;
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == s1) {
        stamp_ns = stamp;
        version = s1 / 2;
        return true;
      }
    }
    return false;
  }

 private:
  std::atomic<uint64_t> seq_{0};
  std::atomic_flag producer_busy_ = ATOMIC_FLAG_INIT;
  T value_{};
  int64_t stamp_ns_ = 0;
};

}  // namespace hvt::transport
