#include "hvt/rt/histogram.hpp"

#include <algorithm>
#include <cmath>

namespace hvt::rt {

double Histogram::PercentileUs(double q) const noexcept {
  if (count_ == 0) return 0.0;
  q = std::clamp(q, 0.0, 1.0);
  const uint64_t rank = std::max<uint64_t>(1, static_cast<uint64_t>(std::ceil(q * count_)));
  uint64_t seen = 0;
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    seen += bins_[i];
    if (seen >= rank) {
      if (i == kMaxUs) return max_us();
      return std::min(static_cast<double>(i) + 0.5, max_us());
    }
  }
  return max_us();
}

uint64_t Histogram::CountAbove(double threshold_us) const noexcept {
  uint64_t n = 0;
  const std::size_t first = static_cast<std::size_t>(std::max(0.0, std::floor(threshold_us)));
  for (std::size_t i = first; i < bins_.size(); ++i) n += bins_[i];
  return n;
}

void Histogram::Merge(const Histogram& o) noexcept {
  for (std::size_t i = 0; i < bins_.size(); ++i) bins_[i] += o.bins_[i];
  count_ += o.count_;
  max_ns_ = std::max(max_ns_, o.max_ns_);
  sum_ns_ += o.sum_ns_;
}

}  // namespace hvt::rt
