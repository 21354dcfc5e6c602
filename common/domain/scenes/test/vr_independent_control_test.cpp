#include "hvt/scenes/vr_independent_control.hpp"

#include <gtest/gtest.h>

#include "hvt/core/error.hpp"

namespace hvt::scenes {
namespace {

TEST(VrIndependentControl, ImpedanceIsTheMinimumAdmittance) {
  VrIndependentControl c({5.0, 15.0}, DeviceLimits{});
  core::ToolState tool;
  tool.f_meas_W = Eigen::Vector3d(6, 0, 0);
  SceneOutput out;  // impedance, f_d = −3 N
  out.f_d_W = Eigen::Vector3d(-3, 0, 0);
  Eigen::Vector3d x, v;
  c.Step(tool, out, 1e-3, x, v);
  EXPECT_NEAR(v.x(), 1e-3 * 3.0 / (5.0 + 15e-3), 1e-15);  // first semi-implicit step
  EXPECT_NEAR(x.x(), 1e-3 * v.x(), 1e-18);
  for (int k = 0; k < 20000; ++k) c.Step(tool, out, 1e-3, x, v);
  EXPECT_NEAR(v.x(), 3.0 / 15.0, 1e-6);  // steady state f/b_Y
}

TEST(VrIndependentControl, AdmittanceIntegratesTheVelocity) {
  VrIndependentControl c({}, DeviceLimits{});
  core::ToolState tool;
  tool.p_W = Eigen::Vector3d(0.1, 0.2, 0.3);
  c.Reset(tool);
  SceneOutput out;
  out.causality = Causality::kAdmittance;
  out.v_d_W = Eigen::Vector3d(0, 0, 0.01);
  Eigen::Vector3d x, v;
  for (int k = 0; k < 1000; ++k) c.Step(tool, out, 1e-3, x, v);
  EXPECT_TRUE(x.isApprox(Eigen::Vector3d(0.1, 0.2, 0.31), 1e-12));
  EXPECT_EQ(v, out.v_d_W);
}

TEST(VrIndependentControl, SwitchingCausalityIsBumpless) {
  VrIndependentControl c({}, DeviceLimits{});
  core::ToolState tool;
  tool.f_meas_W = Eigen::Vector3d(0, 0, 20);
  SceneOutput imp, adm;
  adm.causality = Causality::kAdmittance;
  adm.v_d_W = Eigen::Vector3d(0, 0, 0.01);
  Eigen::Vector3d x, v, x_prev = Eigen::Vector3d::Zero();
  double worst_jump = 0.0;
  for (int k = 0; k < 4000; ++k) {
    const bool admittance = (k / 250) % 2 == 1;
    c.Step(tool, admittance ? adm : imp, 1e-3, x, v);
    worst_jump = std::max(worst_jump, (x - x_prev).norm());
    x_prev = x;
  }
  // x_d never jumps: per tick at most v_max·dt.
  EXPECT_LE(worst_jump, DeviceLimits{}.max_velocity_mps * 1e-3 + 1e-15);
  EXPECT_EQ(c.causality(), Causality::kAdmittance);
}

TEST(VrIndependentControl, ClampsToTheDeviceVelocity) {
  DeviceLimits d;
  d.max_velocity_mps = 0.5;
  VrIndependentControl c({}, d);
  core::ToolState tool;
  SceneOutput out;
  out.causality = Causality::kAdmittance;
  out.v_d_W = Eigen::Vector3d(3, 0, 4);
  Eigen::Vector3d x, v;
  c.Step(tool, out, 1e-3, x, v);
  EXPECT_NEAR(v.norm(), 0.5, 1e-12);
}

TEST(VrIndependentControl, HoldsOrientationWhileRotationIsLocked) {
  VrIndependentControl c({}, DeviceLimits{});
  core::ToolState tool;
  tool.q_WT = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  SceneOutput out;
  out.lock_rotation = true;
  Eigen::Vector3d x, v;
  Eigen::Quaterniond q;
  c.Step(tool, out, 1e-3, x, v, q);
  tool.q_WT = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()));
  c.Step(tool, out, 1e-3, x, v, q);
  EXPECT_NEAR(
      q.angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))), 0.0,
      1e-12);
  out.lock_rotation = false;
  c.Step(tool, out, 1e-3, x, v, q);
  EXPECT_NEAR(q.angularDistance(tool.q_WT), 0.0, 1e-12);
}

TEST(VrIndependentControl, RejectsInvalidParameters) {
  EXPECT_THROW(VrIndependentControl({0.0, 1.0}, DeviceLimits{}), core::InputError);
  EXPECT_THROW(ParseVrControlConfig({{"m_Y", 2.0}}), core::InputError);
  EXPECT_EQ(ParseVrControlConfig({{"m_Y_kg", 2.0}}).m_Y_kg, 2.0);
}

}  // namespace
}  // namespace hvt::scenes
