#pragma once
/// Internal: a small deterministic random generator (SplitMix64). The same seed gives the same
/// stream on every compiler and standard library, unlike std::uniform_*_distribution.

#include <cstdint>

namespace hvt::identification::internal {

class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  /// Stream `k` of `seed`: independent generators for restarts.
  static Rng Stream(uint64_t seed, uint64_t k) {
    Rng r(seed ^ (0x9E3779B97F4A7C15ULL * (k + 1)));
    r.Next();
    return r;
  }
  uint64_t Next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  /// Uniform integer in [0, n).
  uint64_t Below(uint64_t n) { return n == 0 ? 0 : Next() % n; }

 private:
  uint64_t state_;
};

}  // namespace hvt::identification::internal
