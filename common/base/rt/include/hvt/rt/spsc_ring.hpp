#pragma once
/// Bounded single-producer/single-consumer ring of trivially copyable values. TryPush() and
/// TryPop() are wait-free and real-time safe; the storage is allocated once at construction.
/// A full ring drops the new value and counts it (the real-time side never waits).

#include <atomic>
#include <cstdint>
#include <memory>
#include <type_traits>

namespace hvt::rt {

template <class T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  explicit SpscRing(std::size_t capacity_pow2)
      : mask_(capacity_pow2 - 1), buf_(std::make_unique<T[]>(capacity_pow2)) {}
  /// false: the ring was full, the value is dropped and counted (dropped()).
  [[nodiscard]] bool TryPush(const T& v) noexcept {
    const uint64_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) > mask_) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    buf_[h & mask_] = v;
    head_.store(h + 1, std::memory_order_release);
    return true;
  }
  bool TryPop(T& out) noexcept {
    const uint64_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return false;
    out = buf_[t & mask_];
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }
  uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  const uint64_t mask_;
  std::unique_ptr<T[]> buf_;
  alignas(64) std::atomic<uint64_t> head_{0};
  alignas(64) std::atomic<uint64_t> tail_{0};
  std::atomic<uint64_t> dropped_{0};
};

}  // namespace hvt::rt
