#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "hvt/device/simulated_people.hpp"

namespace hvt::device {
namespace {

// SplitMix64 (Steele, Lea & Flood 2014): decorrelates (seed, index) into a generator seed.
uint64_t Mix(uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

StudentConfig DrawStudent(uint64_t seed, uint32_t index) {
  std::mt19937_64 rng(Mix(Mix(seed) ^ index));
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  StudentConfig c;
  // Fig. 4.16: after the same cue at ≈ −12 N, student A is in the band within 1 s, B needs
  // 4 s (K_A = 4 K_B); Fig. 4.17: K_B = 0.2 K_ref. With the sign cue of kSignCueN and τ ≈ 0.2 s
  // that is K_p ≈ 3 /s (A) and ≈ 0.65 /s (B): log-normal around 1.4 /s, ±1σ spanning them.
  c.kp_per_s = std::clamp(1.4 * std::exp(0.5 * n01(rng)), 0.3, 6.0);
  c.ts_s = std::clamp(0.15 + 0.04 * n01(rng), 0.05, 0.4);
  c.tau_s = std::clamp(0.20 + 0.03 * n01(rng), 0.12, 0.35);
  c.tremor_N = std::clamp(0.6 + 0.2 * n01(rng), 0.1, 1.5);
  c.tremor_frequency_hz = 8.0 + 4.0 * u01(rng);
  // First trials: most apply far too little (Fig. 5.6(a), Fig. 4.16(a): ≈ −12 N), some far too
  // much (Fig. 5.8(a): ≈ 100 N).
  c.bias_N = std::clamp(-8.0 + 10.0 * n01(rng), -30.0, 40.0);
  c.plan_N = c.target_N + c.bias_N;
  c.seed = Mix(Mix(seed) ^ (static_cast<uint64_t>(index) << 32) ^ 0x5EEDull);
  return c;
}

std::vector<StudentConfig> MakePopulation(uint64_t seed, uint32_t n) {
  std::vector<StudentConfig> out;
  out.reserve(n);
  for (uint32_t i = 0; i < n; ++i) out.push_back(DrawStudent(seed, i));
  return out;
}

std::string StudentSpec(const StudentConfig& c) {
  return "student:kp=" + Num(c.kp_per_s) + ",ts=" + Num(c.ts_s) + ",tau=" + Num(c.tau_s) +
         ",tremor=" + Num(c.tremor_N) + ",tremor_frequency=" + Num(c.tremor_frequency_hz) +
         ",bias=" + Num(c.bias_N) + ",plan=" + Num(c.plan_N) + ",seed=" + std::to_string(c.seed) +
         (c.learner == LearnerKind::kEmken
              ? ",learner=emken,emken_f=" + Num(c.emken.f) + ",emken_g=" + Num(c.emken.g)
              : "");
}

}  // namespace hvt::device
