#include "hvt/scenes/stability.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hvt/core/error.hpp"
#include "hvt/scenes/drilling.hpp"
#include "hvt/scenes/push_button.hpp"
#include "hvt/scenes/wall.hpp"

namespace hvt::scenes {
namespace {

TEST(Colgate, RefusesAnUnstableSetNamingTheFields) {
  DeviceLimits d;
  d.b_md_Nspm = 5.0;
  const ColgateResult r = EvaluateColgate(50000.0, 0.0, d);  // 50000·1e-3/2 = 25 > 5
  EXPECT_FALSE(r.stable);
  EXPECT_DOUBLE_EQ(r.required_Nspm, 25.0);
  try {
    CheckColgate(50000.0, "k_s_Npm", 100.0, "b_s_Nspm", d, "wall.json: scene 'wall'");
    FAIL();
  } catch (const core::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("wall.json"), std::string::npos);
    EXPECT_NE(m.find("k_s_Npm"), std::string::npos);
    EXPECT_NE(m.find("b_s_Nspm"), std::string::npos);
    EXPECT_NE(m.find("2.20"), std::string::npos);
  }
  WallConfig w;
  EXPECT_THROW(WallScene(w, d), core::InputError);  // 20 000 N/m + 100 Ns/m on b_md = 5
}

TEST(Colgate, AcceptsAStableSet) {
  DeviceLimits d;
  d.b_md_Nspm = 5.0;
  EXPECT_TRUE(EvaluateColgate(2000.0, 2.0, d).stable);  // 1 + 2 < 5
  EXPECT_NO_THROW(CheckColgate(2000.0, "k", 2.0, "b", d, "ctx"));
  WallConfig w;
  w.k_s_Npm = 2000.0;
  w.b_s_Nspm = 2.0;
  EXPECT_NO_THROW(WallScene(w, d));
  // The defaults are stable on the default (ViSHaRD10) device.
  EXPECT_NO_THROW(WallScene(WallConfig{}, DeviceLimits{}));
}

TEST(Colgate, HigherRateAllowsMoreStiffness) {
  DeviceLimits d;
  d.b_md_Nspm = 5.0;
  d.haptic_rate_Hz = 10000.0;
  EXPECT_TRUE(EvaluateColgate(50000.0, 0.0, d).stable);  // 2.5 < 5
}

TEST(Passivity, DrillingSumNeverNegativeForRandomForces) {  // eq. 2.26–2.27
  DrillingScene scene({}, DeviceLimits{});
  SceneInput in;
  in.contact_valid = true;
  in.contact.in_contact = true;
  in.contact.axis_W = Eigen::Vector3d(0.3, -0.2, 0.9).normalized();
  std::mt19937 rng(20070101);
  std::uniform_real_distribution<double> f(-120.0, 120.0);
  PassivityMonitor monitor(0.0);
  SceneOutput out;
  double previous = 0.0;
  for (int k = 0; k < 20000; ++k) {
    in.self.f_meas_W = Eigen::Vector3d(f(rng), f(rng), f(rng));
    scene.Update(in, out);
    monitor.Step(in, out);
    ASSERT_GE(monitor.margin_J(), 0.0) << "tick " << k;
    ASSERT_GE(monitor.energy_in_J(), previous);  // every term Λ|f|³ ≥ 0
    previous = monitor.energy_in_J();
    in.self.p_W += out.v_d_W * in.dt_s;
    if (out.state == kDrillFree) break;  // retracted out: stays passive, nothing to sum
  }
  EXPECT_TRUE(monitor.passive());
  EXPECT_EQ(monitor.violations(), 0u);
  EXPECT_GT(monitor.energy_in_J(), 0.0);
}

// Impedance scenes sampled at 1 kHz: pressing a button through both layers into the wall and
// releasing it, at a random-walk speed (seed 5). The dampers dissipate far more than the
// sampling injects, so the discrete margin stays ≥ 0.
TEST(Passivity, ButtonPressAndReleaseIsPassive) {
  for (int button = 1; button <= 3; ++button) {
    PushButtonConfig c;
    c.button = button;
    PushButtonScene scene(c, DeviceLimits{});
    SceneInput in;
    SceneOutput out;
    PassivityMonitor monitor;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> jitter(-0.02, 0.02);
    double x = 0.0;
    for (int k = 0; k < 6000; ++k) {
      const double v = (k < 3000 ? 0.04 : -0.04) + jitter(rng);  // in to ≈ 12 cm, then out
      in.self.p_W = Eigen::Vector3d(0, 0, -x);
      in.self.v_W = Eigen::Vector3d(0, 0, -v);
      scene.Update(in, out);
      monitor.Step(in, out);
      x += v * in.dt_s;
    }
    EXPECT_TRUE(monitor.passive()) << "button " << button << " min " << monitor.min_margin_J();
    EXPECT_GT(monitor.energy_in_J(), 0.0);
  }
}

TEST(Passivity, WallPressAndReleaseIsPassive) {
  WallConfig c;
  c.step_heights_m = {0.0};
  WallScene scene(c, DeviceLimits{});
  SceneInput in;
  SceneOutput out;
  PassivityMonitor monitor;
  double z = 0.02;
  for (int k = 0; k < 2000; ++k) {  // 1 cm into the wall (force saturates at 170 N) and out
    const double v = k < 1000 ? -0.03 : 0.03;
    in.self.p_W = Eigen::Vector3d(0, 0, z);
    in.self.v_W = Eigen::Vector3d(0, 0, v);
    scene.Update(in, out);
    monitor.Step(in, out);
    z += v * in.dt_s;
  }
  EXPECT_TRUE(monitor.passive()) << monitor.min_margin_J();
}

TEST(Passivity, SaturatedSpringEnergy) {
  EXPECT_DOUBLE_EQ(SaturatedSpringEnergy(1000.0, 0.01, 100.0), 0.05);        // ½kx²
  EXPECT_DOUBLE_EQ(SaturatedSpringEnergy(1000.0, 0.2, 100.0), 5.0 + 10.0);   // sat. at 0.1 m
  EXPECT_DOUBLE_EQ(SaturatedSpringEnergy(1000.0, 0.01, 100.0, 20.0), 0.25);  // preload
  EXPECT_DOUBLE_EQ(SaturatedSpringEnergy(1000.0, -0.01, 100.0), 0.0);
}

TEST(Passivity, DetectsAnActiveEnvironment) {
  PassivityMonitor monitor(1e-9);
  monitor.Reset(0.0);
  // Force pushing along the motion of the human = energy out of the scene.
  for (int k = 0; k < 10; ++k) {
    monitor.Step(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(-5, 0, 0), 1e-3, 0.0);
  }
  EXPECT_FALSE(monitor.passive());
  EXPECT_EQ(monitor.violations(), 10u);
  EXPECT_NEAR(monitor.energy_in_J(), -5e-3, 1e-12);
}

TEST(Passivity, StoredEnergyCountsAgainstTheMargin) {
  PassivityMonitor monitor;
  monitor.Reset(0.0);
  // Compressing a 1000 N/m spring from 0 to 1 cm at 0.1 m/s: the work in equals ½kx².
  const double k = 1000.0, dt = 1e-4;
  double x = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const double f = k * (x + 0.5 * 0.1 * dt);  // midpoint force: exact work
    x += 0.1 * dt;
    monitor.Step(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(f, 0, 0), dt, 0.5 * k * x * x);
  }
  EXPECT_NEAR(monitor.margin_J(), 0.0, 1e-9);
  EXPECT_TRUE(monitor.passive());
}

TEST(CoupledProxy, TheSceneIsStableOnTheProxyExactlyWithinColgatesBoundForBmdTwoMOverT) {
  // The proxy is a mass integrated semi-implicitly under the scene's force: stable iff
  // b_s + k_s*T/2 < 2*m/T (Jury), the form of eq. 2.20 with b_md = 2*m/T.
  core::DeviceLimits display;  // 1 kHz
  CoupledProxyConfig cfg;
  cfg.coupling = {0.0, 0.0};  // the bare proxy: the coupling only adds implicit stiffness
  cfg.proxy_mass_kg = 1.0;
  const core::DeviceLimits seen = ProxyAsDisplay(display, cfg);
  EXPECT_DOUBLE_EQ(seen.b_md_Nspm, 2000.0);
  EXPECT_DOUBLE_EQ(seen.max_force_N, display.max_force_N);
  const double b_s = 500.0, k_limit = 2.0 * (seen.b_md_Nspm - b_s) / display.period_s();
  auto peak_after = [&](double k_s) {
    CoupledProxy proxy(cfg);
    core::ToolState device;
    device.p_W = Eigen::Vector3d(1e-3, 0, 0);
    proxy.Follow(device);
    device.p_W.setZero();
    double peak = 0.0;
    for (int i = 0; i < 4000; ++i) {
      const core::ToolState& s = proxy.SceneState(device);
      const Eigen::Vector3d f = -k_s * s.p_W - b_s * s.v_W;  // a wall spring-damper at 0
      proxy.Step(device, f, display.period_s());
      if (i > 3000) peak = std::max(peak, proxy.x_p().norm());
    }
    return peak;
  };
  EXPECT_TRUE(EvaluateColgate(0.95 * k_limit, b_s, seen).stable);
  EXPECT_LT(peak_after(0.95 * k_limit), 1e-3);  // decays
  EXPECT_FALSE(EvaluateColgate(1.05 * k_limit, b_s, seen).stable);
  EXPECT_GT(peak_after(1.05 * k_limit), 1.0);  // diverges
}

TEST(CoupledProxy, TheCouplingIsCheckedOnTheDisplay) {
  core::DeviceLimits display;
  display.b_md_Nspm = 2.0;  // a backdrivable impedance display
  CoupledProxyConfig cfg;   // k_c 2000 N/m, b_c 60 Ns/m
  EXPECT_THROW(CheckCouplingOnDisplay(cfg, display), core::InputError);
  cfg.coupling = {2000.0, 0.5};  // 1 + 0.5 < 2
  EXPECT_NO_THROW(CheckCouplingOnDisplay(cfg, display));
}

TEST(VirtualCoupling, SpringDamperBetweenDeviceAndProxy) {
  VirtualCoupling vc({1000.0, 10.0});
  const Eigen::Vector3d f = vc.ForceOnDevice(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 1),
                                             Eigen::Vector3d(0, 0, 0.01), Eigen::Vector3d::Zero());
  EXPECT_NEAR(f.z(), 10.0 - 10.0, 1e-12);
  EXPECT_NEAR(vc.StoredEnergy(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0.02, 0)), 0.2, 1e-12);
  EXPECT_THROW(VirtualCoupling({-1.0, 0.0}), core::InputError);
}

// The proxy against a wall at z = 0 of stiffness k_w, the display held at depth d: the display
// feels the series stiffness k_c·k_w/(k_c + k_w), not the wall's.
double WallForce(double k_w, const Eigen::Vector3d& x) { return x.z() < 0 ? -k_w * x.z() : 0.0; }

TEST(CoupledProxy, TheDisplayFeelsTheSeriesStiffnessOfCouplingAndWall) {
  for (const double k_w : {5e3, 5e4, 5e5}) {
    CoupledProxy proxy({{2000.0, 60.0}, 1.0});
    core::ToolState dev;
    proxy.Follow(dev);
    dev.p_W = {0, 0, -0.005};
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (int i = 0; i < 5000; ++i) {
      const core::ToolState& seen = proxy.SceneState(dev);
      f = proxy.Step(dev, {0, 0, WallForce(k_w, seen.p_W)}, 1e-3);
    }
    const double k_series = 2000.0 * k_w / (2000.0 + k_w);
    EXPECT_NEAR(f.z(), k_series * 0.005, 1e-6 * k_series) << "k_w " << k_w;
    EXPECT_LT(f.z(), 2000.0 * 0.005) << "never stiffer than the coupling";
  }
}

TEST(CoupledProxy, InFreeSpaceTheProxyFollowsAndTheForceVanishesAtConstantVelocity) {
  CoupledProxy proxy({});
  core::ToolState dev;
  proxy.Follow(dev);
  dev.v_W = {0.05, 0, 0};
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3000; ++i) {
    dev.p_W += 1e-3 * dev.v_W;
    f = proxy.Step(dev, Eigen::Vector3d::Zero(), 1e-3);
  }
  EXPECT_LT(f.norm(), 1e-6);
  EXPECT_NEAR(proxy.x_p().x(), dev.p_W.x(), 1e-6);
  EXPECT_NEAR(proxy.StoredEnergy(dev.p_W), 0.5 * 1.0 * 0.05 * 0.05, 1e-6);  // only its motion
}

// A display oscillating into a very stiff wall: the coupling stays bounded and the proxy never
// sinks deeper than the display (the wall holds it), and its energy stays finite.
TEST(CoupledProxy, StaysBoundedAgainstAVeryStiffWall) {
  CoupledProxy proxy({});
  core::ToolState dev;
  proxy.Follow(dev);
  double worst = 0.0;
  for (int i = 0; i < 10000; ++i) {
    const double t = i * 1e-3;
    dev.p_W = {0, 0, -0.01 * (1 - std::cos(2 * M_PI * 2 * t))};
    dev.v_W = {0, 0, -0.01 * 2 * M_PI * 2 * std::sin(2 * M_PI * 2 * t)};
    const core::ToolState& seen = proxy.SceneState(dev);
    const Eigen::Vector3d f = proxy.Step(dev, {0, 0, WallForce(1e6, seen.p_W)}, 1e-3);
    worst = std::max(worst, f.norm());
    EXPECT_GT(proxy.x_p().z(), -2e-4);  // the wall holds the proxy near its surface
  }
  EXPECT_LT(worst, 2000.0 * 0.02 + 60.0 * 0.13 + 1.0);  // ≤ k_c·depth + b_c·|v|
}

TEST(CoupledProxy, RefusesAnInvalidConfiguration) {
  EXPECT_THROW(CoupledProxy({{2000.0, 60.0}, 0.0}), core::InputError);
  EXPECT_THROW(CoupledProxy({{-1.0, 60.0}, 1.0}), core::InputError);
}

}  // namespace
}  // namespace hvt::scenes
