#pragma once
/// Fixed-memory latency histogram: 1 µs bins up to kMaxUs, one overflow bin, exact max.
/// Record() is real-time safe (no allocation, no lock). One writer thread per histogram;
/// read the figures after the writer has stopped (or accept a slightly torn snapshot).

#include <array>
#include <cstdint>

namespace hvt::rt {

class Histogram {
 public:
  static constexpr int kMaxUs = 20000;

  /// Records one value in nanoseconds (negative values count as 0). Real-time safe.
  void Record(int64_t ns) noexcept {
    if (ns < 0) ns = 0;
    const int64_t us = ns / 1000;
    ++bins_[us < kMaxUs ? static_cast<std::size_t>(us) : kMaxUs];
    ++count_;
    if (ns > max_ns_) max_ns_ = ns;
    sum_ns_ += ns;
  }
  /// Adds `n` values of `ns` at once (rebuilding a histogram from its sparse form).
  void RecordMany(int64_t ns, uint64_t n) noexcept {
    if (n == 0) return;
    if (ns < 0) ns = 0;
    const int64_t us = ns / 1000;
    bins_[us < kMaxUs ? static_cast<std::size_t>(us) : kMaxUs] += static_cast<uint32_t>(n);
    count_ += n;
    if (ns > max_ns_) max_ns_ = ns;
    sum_ns_ += ns * static_cast<int64_t>(n);
  }
  /// Non-empty bins as (lower bound µs, count) pairs, in increasing order. Not real-time safe.
  template <class F>
  void ForEachBin(F&& f) const {
    for (std::size_t i = 0; i < bins_.size(); ++i) {
      if (bins_[i]) f(static_cast<int64_t>(i), static_cast<uint64_t>(bins_[i]));
    }
  }
  int64_t max_ns() const noexcept { return max_ns_; }
  /// Raises the recorded maximum (after RecordMany of bin lower bounds).
  void NoteMax(int64_t ns) noexcept {
    if (ns > max_ns_) max_ns_ = ns;
  }
  uint64_t count() const noexcept { return count_; }
  double max_us() const noexcept { return static_cast<double>(max_ns_) / 1000.0; }
  double mean_us() const noexcept {
    return count_ ? static_cast<double>(sum_ns_) / 1000.0 / static_cast<double>(count_) : 0.0;
  }
  /// Quantile q in [0, 1], in µs: the midpoint of the bin holding it (max for the top bin).
  double PercentileUs(double q) const noexcept;
  /// Values above `threshold_us` (bin resolution).
  uint64_t CountAbove(double threshold_us) const noexcept;
  void Merge(const Histogram& other) noexcept;
  void Reset() noexcept { *this = Histogram(); }

 private:
  std::array<uint32_t, kMaxUs + 1> bins_{};
  uint64_t count_ = 0;
  int64_t max_ns_ = 0;
  int64_t sum_ns_ = 0;
};

}  // namespace hvt::rt
