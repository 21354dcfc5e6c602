#pragma once
/// App-level link shaper for tests and experiments (issue 10, part 4): the receiving haptic
/// loop passes every newly received peer sample through it and renders what it releases, so
/// a one-way delay, jitter and packet loss can be put on the user–user link without netem.
///
///   Offer(sample, arrival):  dropped with probability `loss` (seeded RNG), otherwise held
///                            until arrival + delay + U(0, jitter).
///   Release(now, out):       the newest held sample that is due; held samples older than it
///                            are discarded, as a keep-last-1 reader would (with jitter a
///                            sample can overtake an older one, which is then never shown).
///
/// Capacity (samples in flight) is fixed and preallocated at construction; Offer and Release
/// are real-time safe (noexcept, no allocation, no lock, no I/O). Deterministic for a seed.
/// Header-only, no DDS.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hvt/core/error.hpp"

namespace hvt::transport {

/// Link model of one direction. The flag names in error messages are the haptic node's.
struct LinkShaperConfig {
  double delay_ms = 0.0;   ///< constant one-way delay [ms], ≥ 0 (--link-delay-ms)
  double jitter_ms = 0.0;  ///< extra delay uniform in [0, jitter] [ms], ≥ 0 (--link-jitter-ms)
  double loss = 0.0;       ///< probability that a sample is dropped, in [0, 1] (--link-loss)
  uint64_t seed = 1;       ///< RNG seed for loss and jitter
  /// Highest rate at which samples are offered [Hz] (the peer's loop rate); with the delay it
  /// sets how many samples can be in flight.
  double sample_rate_hz = 1000.0;
  /// Fixed number of samples in flight; (delay + jitter)·rate + 2 must fit.
  std::size_t capacity = 1024;
};

/// Throws core::InputError naming the flag (--link-delay-ms, --link-jitter-ms, --link-loss)
/// for non-finite or negative values, a loss outside [0, 1], a non-positive sample rate or
/// capacity, and a delay + jitter that does not fit into the capacity.
inline void ValidateLinkShaperConfig(const LinkShaperConfig& c) {
  auto bad = [](const char* flag, double v, const std::string& accepted) {
    return core::InputError(std::string(flag) + " " + core::FormatNumber(v) + ": must be " +
                            accepted);
  };
  if (!std::isfinite(c.delay_ms) || c.delay_ms < 0.0) {
    throw bad("--link-delay-ms", c.delay_ms, "a finite delay >= 0 ms");
  }
  if (!std::isfinite(c.jitter_ms) || c.jitter_ms < 0.0) {
    throw bad("--link-jitter-ms", c.jitter_ms, "a finite jitter >= 0 ms");
  }
  if (!std::isfinite(c.loss) || c.loss < 0.0 || c.loss > 1.0) {
    throw bad("--link-loss", c.loss, "a probability in [0, 1]");
  }
  if (!std::isfinite(c.sample_rate_hz) || c.sample_rate_hz <= 0.0 || c.capacity < 2) {
    throw core::InputError("link shaper: sample rate must be > 0 Hz and capacity >= 2");
  }
  const double in_flight = (c.delay_ms + c.jitter_ms) * 1e-3 * c.sample_rate_hz + 2.0;
  if (in_flight > static_cast<double>(c.capacity)) {
    const double max_ms = (static_cast<double>(c.capacity) - 2.0) / c.sample_rate_hz * 1e3;
    throw core::InputError("--link-delay-ms " + core::FormatNumber(c.delay_ms) + " with " +
                           "--link-jitter-ms " + core::FormatNumber(c.jitter_ms) +
                           ": delay + jitter must be at most " + core::FormatNumber(max_ms) +
                           " ms (link shaper capacity " +
                           core::FormatNumber(static_cast<double>(c.capacity)) + " samples at " +
                           core::FormatNumber(c.sample_rate_hz) + " Hz)");
  }
}

template <class T>
class LinkShaper {
 public:
  /// Validates `config` (see ValidateLinkShaperConfig, throws core::InputError) and
  /// preallocates its capacity. T must be default-constructible and copy-assignable.
  explicit LinkShaper(const LinkShaperConfig& config) : config_(config) {
    ValidateLinkShaperConfig(config);
    slots_.resize(config.capacity);
    delay_ns_ = static_cast<int64_t>(std::llround(config.delay_ms * 1e6));
    jitter_ns_ = config.jitter_ms * 1e6;
    Reset();
  }

  /// Empties the link and restarts the RNG from the seed. Real-time safe.
  void Reset() noexcept {
    head_ = count_ = 0;
    rng_ = config_.seed ^ 0x9E3779B97F4A7C15ull;
    offered_ = dropped_ = overflowed_ = released_ = superseded_ = 0;
  }

  /// Empties the link (held samples are never released) but keeps the counters and the RNG:
  /// a lost or restarted peer starts on an empty link. Real-time safe.
  void Flush() noexcept { head_ = count_ = 0; }

  /// One newly received sample, `arrival_ns` on the caller's clock. Returns false when the
  /// sample was dropped (loss). A full link drops its oldest held sample (counted in
  /// overflowed()). Real-time safe.
  bool Offer(const T& sample, int64_t arrival_ns) noexcept {
    ++offered_;
    // Always draw both numbers, so the loss pattern does not depend on the jitter setting.
    const double u_loss = Uniform();
    const double u_jitter = Uniform();
    if (u_loss < config_.loss) {
      ++dropped_;
      return false;
    }
    if (count_ == slots_.size()) {
      head_ = Next(head_);
      --count_;
      ++overflowed_;
    }
    Slot& s = slots_[(head_ + count_) % slots_.size()];
    s.sample = sample;
    s.release_ns = arrival_ns + delay_ns_ + static_cast<int64_t>(u_jitter * jitter_ns_);
    ++count_;
    return true;
  }

  /// The newest held sample with release time ≤ now_ns, copied to `out`; older held samples
  /// are discarded. Returns false (out untouched) when none is due. Real-time safe.
  bool Release(int64_t now_ns, T& out) noexcept {
    for (std::size_t k = count_; k-- > 0;) {  // newest first
      const std::size_t i = (head_ + k) % slots_.size();
      if (slots_[i].release_ns <= now_ns) {
        out = slots_[i].sample;
        superseded_ += k;  // the older ones a keep-last-1 reader never shows
        head_ = Next(i);
        count_ -= k + 1;
        ++released_;
        return true;
      }
    }
    return false;
  }

  const LinkShaperConfig& config() const noexcept { return config_; }
  std::size_t in_flight() const noexcept { return count_; }
  uint64_t offered() const noexcept { return offered_; }
  uint64_t dropped() const noexcept { return dropped_; }        ///< by `loss`
  uint64_t overflowed() const noexcept { return overflowed_; }  ///< capacity exceeded
  uint64_t released() const noexcept { return released_; }
  uint64_t superseded() const noexcept { return superseded_; }  ///< overtaken (jitter)

 private:
  struct Slot {
    T sample{};
    int64_t release_ns = 0;
  };
  std::size_t Next(std::size_t i) const noexcept { return (i + 1) % slots_.size(); }
  /// splitmix64 → uniform in [0, 1): deterministic on every platform.
  double Uniform() noexcept {
    uint64_t z = (rng_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }

  LinkShaperConfig config_;
  std::vector<Slot> slots_;
  int64_t delay_ns_ = 0;
  double jitter_ns_ = 0.0;
  std::size_t head_ = 0, count_ = 0;
  uint64_t rng_ = 0;
  uint64_t offered_ = 0, dropped_ = 0, overflowed_ = 0, released_ = 0, superseded_ = 0;
};

}  // namespace hvt::transport
