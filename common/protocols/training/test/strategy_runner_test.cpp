// StrategyRunner: preallocated strategies, bumpless switching (cross-fade over blend_ms).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "hvt/core/error.hpp"
#include "hvt/training/strategy.hpp"
#include "strategy_fixture.hpp"

namespace hvt::training {
namespace {

using testing::Tick;

TEST(StrategyRunner, StartsWithTheInitialStrategyAndRejectsUnknownNames) {
  StrategyRunner r("fvl_model");
  EXPECT_STREQ(r.active_name(), "fvl_model");
  EXPECT_EQ(r.IndexOf("fvl_model"), r.active());
  EXPECT_EQ(r.IndexOf("nope"), -1);
  EXPECT_THROW(StrategyRunner("nope"), core::InputError);
  EXPECT_FALSE(r.Select(-1, {}));
  EXPECT_FALSE(r.Select(99, {}));
  EXPECT_STREQ(r.active_name(), "fvl_model");
  EXPECT_NE(r.strategy(r.active()), nullptr);
  EXPECT_EQ(r.strategy(99), nullptr);
}

/// A drilling-like session on the student node: thrust ≈ 40 N with a slow wobble and force
/// sensor noise (σ = 0.5 N); the trainer's perpendicular displacement Δy ≈ 2 cm (σ = 0.2 mm).
/// `impedance`: the scene renders −f (a reaction force); else admittance v = Λ f² (eq. 2.23).
struct Session {
  explicit Session(bool impedance) : impedance_(impedance) {}
  Tick t{Role::kStudent};
  std::mt19937 rng{7};
  std::normal_distribution<double> noise{0.0, 1.0};
  bool impedance_;
  int k = 0;
  /// One tick through the runner; returns the output along the task axis (f_d or v_d).
  double Step(StrategyRunner& r) {
    const double time = 1e-3 * k++;
    t.scene.t_s = time;
    const double f = 40.0 + 2.0 * std::sin(2.0 * M_PI * 0.5 * time) + 0.5 * noise(rng);
    t.Forces(f, 41.0 + 0.5 * noise(rng));
    t.scene.peer.p_W = Eigen::Vector3d(0.0, 0.02 + 0.0002 * noise(rng), 0.0);
    if (impedance_) {
      t.Impedance(-f);
    } else {
      t.Admittance(5.67e-6 * f * f);
    }
    t.fx = StrategyEffects{};
    r.Apply(t.in, t.out, t.fx);
    return impedance_ ? t.out.f_d_W.z() : t.out.v_d_W.z();
  }
};

/// Runs `from` for 1 s, switches to `to` and runs 1 s more. Returns {step at the switching
/// tick, largest step in the 100 ms before it, largest step during the blend, jump between
/// the two strategies' outputs}.
struct SwitchResult {
  double at_switch, before_max, blend_max;
};
SwitchResult RunSwitch(const char* from, const char* to, bool impedance, double blend_ms) {
  StrategyParams p;
  p.blend_ms = blend_ms;
  p.f0_N = 50.5;  // fd2 enters mid-trial with Δy = 0 (from the switch): f_s,ref = f0
  StrategyRunner r(from, p);
  Session s(impedance);
  std::vector<double> y;
  for (int i = 0; i < 1000; ++i) y.push_back(s.Step(r));
  EXPECT_TRUE(r.Select(r.IndexOf(to), p));
  EXPECT_EQ(r.blending(), blend_ms > 0.0);
  for (int i = 0; i < 1000; ++i) y.push_back(s.Step(r));
  EXPECT_FALSE(r.blending());
  EXPECT_STREQ(r.active_name(), to);
  SwitchResult res{std::abs(y[1000] - y[999]), 0.0, 0.0};
  for (int i = 900; i < 1000; ++i)
    res.before_max = std::max(res.before_max, std::abs(y[i] - y[i - 1]));
  const int n_blend = static_cast<int>(blend_ms) + 1;
  for (int i = 1000; i < 1000 + n_blend; ++i) {
    res.blend_max = std::max(res.blend_max, std::abs(y[i] - y[i - 1]));
  }
  return res;
}

TEST(StrategyRunner, SwitchControlToFd2IsBumpless) {
  // fd2 presses f0 = 50.5 N (Δy is 0 at the switch) against the hand where the scene
  // rendered ≈ 40 N.
  const SwitchResult r = RunSwitch("control", "fd2", true, 200.0);
  EXPECT_LE(r.at_switch, r.before_max);
  EXPECT_LE(r.blend_max, 1.5 * r.before_max);
  // Without a blend the same switch is a ≈ 10 N step: the test can tell.
  const SwitchResult hard = RunSwitch("control", "fd2", true, 0.0);
  EXPECT_GT(hard.at_switch, 3.0 * hard.before_max);
}

TEST(StrategyRunner, SwitchFvlToControlIsBumplessInForceAndVelocity) {
  for (bool impedance : {true, false}) {
    const SwitchResult r = RunSwitch("fvl", "control", impedance, 200.0);
    EXPECT_LE(r.at_switch, r.before_max) << impedance;
    EXPECT_LE(r.blend_max, 1.5 * r.before_max) << impedance;
    const SwitchResult hard = RunSwitch("fvl", "control", impedance, 0.0);
    EXPECT_GT(hard.at_switch, 3.0 * hard.before_max) << impedance;
  }
}

TEST(StrategyRunner, SwitchFromAdmittanceToImpedanceStartsFromTheReaction) {
  // Drilling in contact (admittance, v = Λf²) → fd2 (impedance): the force on the hand is the
  // reaction −f_meas before the switch and must not drop to the scene's f_d = 0.
  StrategyParams p;
  p.f0_N = 50.5;  // Δy is measured from the switch: f_s,ref = f0 after it
  StrategyRunner r("control", p);
  Session s(false);
  std::vector<double> f;
  for (int i = 0; i < 1000; ++i) {
    s.Step(r);
    f.push_back(-s.t.scene.self.f_meas_W.z());
  }
  ASSERT_TRUE(r.Select(r.IndexOf("fd2"), p));
  for (int i = 0; i < 400; ++i) {
    s.Step(r);
    EXPECT_EQ(s.t.out.causality, scenes::Causality::kImpedance);
    f.push_back(s.t.out.f_d_W.z());
  }
  double before = 0.0, after = 0.0;
  for (int i = 900; i < 1000; ++i) before = std::max(before, std::abs(f[i] - f[i - 1]));
  for (int i = 1000; i < 1400; ++i) after = std::max(after, std::abs(f[i] - f[i - 1]));
  EXPECT_LE(std::abs(f[1000] - f[999]), before);
  EXPECT_LE(after, 1.5 * before);
  EXPECT_NEAR(f.back(), -50.5, 0.5);
}

TEST(StrategyRunner, AStrategyEnteringMidTrialMeasuresDyFromTheSwitch) {
  // The trainer is 2 cm off his trial-start position on the observation axis when FVL is
  // switched on mid-trial: Δy counts from the switch (v_c = 0 there), not from the trial start
  // (v_c = γ·2 cm at once). A strategy selected before the trial starts measures from the
  // trial start.
  StrategyParams p;
  p.blend_ms = 0.0;
  StrategyRunner r("control", p);
  Tick t(Role::kStudent);
  t.in.peer_origin_W.setZero();
  t.scene.peer.p_W = Eigen::Vector3d(0.0, 0.02, 0.0);
  t.Forces(40.0, 41.0).Admittance(0.005);
  r.Apply(t.in, t.out, t.fx);
  ASSERT_TRUE(r.Select(r.IndexOf("fvl"), p));
  t.Admittance(0.005);
  t.fx = {};
  r.Apply(t.in, t.out, t.fx);
  EXPECT_TRUE(r.origin_from_switch());
  EXPECT_EQ(t.fx.correction_W.z(), 0.0);
  EXPECT_DOUBLE_EQ(t.out.v_d_W.z(), 0.005);
  t.scene.peer.p_W.y() = 0.03;  // 1 cm further after the switch
  t.Admittance(0.005);
  r.Apply(t.in, t.out, t.fx);
  EXPECT_NEAR(t.fx.correction_W.z(), p.gamma_per_s * 0.01, 1e-12);
  // A new trial: Reset, Δy from the trial's origin again.
  r.Reset();
  EXPECT_FALSE(r.origin_from_switch());
  t.Admittance(0.005);
  r.Apply(t.in, t.out, t.fx);
  EXPECT_NEAR(t.fx.correction_W.z(), p.gamma_per_s * 0.03, 1e-12);
  // Selected between trials, then the trial starts (Reset): from the trial start.
  ASSERT_TRUE(r.Select(r.IndexOf("fd2"), p));
  r.Reset();
  t.Admittance(0.005);
  r.Apply(t.in, t.out, t.fx);
  EXPECT_NEAR(t.out.f_d_W.z(), -(p.f0_N + p.beta_N_per_m * 0.03), 1e-12);
}

TEST(StrategyRunner, SwitchDuringABlendIsBumpless) {
  StrategyParams p;
  StrategyRunner r("control", p);
  Session s(true);
  std::vector<double> y;
  for (int i = 0; i < 1000; ++i) y.push_back(s.Step(r));
  ASSERT_TRUE(r.Select(r.IndexOf("fd2"), p));
  for (int i = 0; i < 80; ++i) y.push_back(s.Step(r));
  ASSERT_TRUE(r.blending());
  ASSERT_TRUE(r.Select(r.IndexOf("fvl"), p));  // half-way: back towards the scene's force
  for (int i = 0; i < 500; ++i) y.push_back(s.Step(r));
  double before = 0.0, after = 0.0;
  for (int i = 900; i < 1000; ++i) before = std::max(before, std::abs(y[i] - y[i - 1]));
  for (int i = 1000; i < 1580; ++i) after = std::max(after, std::abs(y[i] - y[i - 1]));
  EXPECT_LE(after, 1.5 * before);
}

TEST(StrategyRunner, NewStrategysEffectsAreReportedAndResetClearsTrialState) {
  StrategyParams p;
  StrategyRunner r("control", p);
  Tick t(Role::kStudent);
  t.Forces(30.0, 40.0).Admittance(0.005);
  ASSERT_TRUE(r.Select(r.IndexOf("fvl_model"), p));
  StrategyEffects fx;
  r.Apply(t.in, t.out, fx);
  EXPECT_TRUE(fx.pause_model);
  for (int i = 0; i < 99; ++i) {
    fx = {};
    t.Admittance(0.005);
    r.Apply(t.in, t.out, fx);
  }
  EXPECT_NEAR(r.strategy(r.active())->paused_s(), 0.1, 1e-9);
  r.Reset();
  EXPECT_DOUBLE_EQ(r.strategy(r.active())->paused_s(), 0.0);
  EXPECT_FALSE(r.blending());
}

TEST(StrategyRunner, SelectingTheActiveStrategyOnlyChangesParameters) {
  StrategyParams p;
  StrategyRunner r("fvl", p);
  p.gamma_per_s = 0.5;
  EXPECT_TRUE(r.Select(r.IndexOf("fvl"), p));
  EXPECT_FALSE(r.blending());
  EXPECT_DOUBLE_EQ(r.params().gamma_per_s, 0.5);
}

}  // namespace
}  // namespace hvt::training
