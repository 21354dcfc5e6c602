#include "hvt/device/simulated_display.hpp"

#include <gtest/gtest.h>

namespace hvt::device {
namespace {

TEST(SimulatedDisplay, TracksDesiredPositionWithinAFewPeriods) {
  SimulatedDisplayConfig c;
  c.sensor_noise_N = 0.0;
  SimulatedDisplay d(c);
  DeviceCommand cmd;
  cmd.x_d_W = Eigen::Vector3d(0.001, 0, 0);
  for (int i = 0; i < 200; ++i) d.Write(cmd);
  core::ToolState s;
  d.Read(s);
  EXPECT_NEAR(s.p_W.x(), 0.001, 2e-5);
  EXPECT_NEAR(s.v_W.norm(), 0.0, 1e-3);
}

TEST(SimulatedDisplay, MotorForceIsSaturated) {
  SimulatedDisplayConfig c;
  c.sensor_noise_N = 0.0;
  c.damping_Ns_per_m = 0.0;
  SimulatedDisplay d(c);
  DeviceCommand cmd;
  cmd.x_d_W = Eigen::Vector3d(0.5, 0, 0);  // far: Kp·e ≫ 170 N
  d.Write(cmd);
  core::ToolState s;
  d.Read(s);
  // a = F_max/m over 1 ms at most.
  EXPECT_LE(s.v_W.x(), c.limits.max_force_N / c.mass_kg * 1e-3 + 1e-9);
}

TEST(SimulatedDisplay, VelocityIsLimited) {
  SimulatedDisplayConfig c;
  c.limits.max_velocity_mps = 0.1;
  SimulatedDisplay d(c);
  DeviceCommand cmd;
  cmd.x_d_W = Eigen::Vector3d(0.5, 0, 0);
  for (int i = 0; i < 500; ++i) d.Write(cmd);
  core::ToolState s;
  d.Read(s);
  EXPECT_LE(s.v_W.norm(), 0.1 + 1e-12);
}

TEST(SimulatedDisplay, NeverLeavesItsWorkspace) {
  // A command far outside the workspace (or a hand pushing into a free axis): the device stops
  // at its end stop and can move back at once.
  SimulatedDisplayConfig c;
  c.sensor_noise_N = 0.0;
  SimulatedDisplay d(c);
  DeviceCommand cmd;
  cmd.x_d_W = Eigen::Vector3d(0, 0, 5.0);
  cmd.v_d_W = Eigen::Vector3d(0, 0, 1.0);
  core::ToolState s;
  for (int i = 0; i < 3000; ++i) {
    d.Write(cmd);
    d.Read(s);
    ASSERT_LE(s.p_W.z(), c.limits.workspace_half_m);
  }
  EXPECT_DOUBLE_EQ(s.p_W.z(), c.limits.workspace_half_m);
  EXPECT_LE(s.v_W.z(), 0.0);
  cmd.x_d_W = Eigen::Vector3d(0, 0, 0.0);
  cmd.v_d_W.setZero();
  for (int i = 0; i < 50; ++i) d.Write(cmd);
  d.Read(s);
  EXPECT_LT(s.p_W.z(), c.limits.workspace_half_m) << "the end stop must not hold the device";
}

TEST(SimulatedDisplay, SensorMeasuresHumanForceWithNoise) {
  SimulatedDisplayConfig c;
  c.human = ParseOperator("force:force=40,ramp=0");
  c.sensor_noise_N = 0.5;
  SimulatedDisplay d(c);
  DeviceCommand cmd;
  double sum = 0, sum2 = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    d.Write(cmd);
    core::ToolState s;
    d.Read(s);
    sum += s.f_meas_W.z();
    sum2 += s.f_meas_W.z() * s.f_meas_W.z();
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 40.0, 0.1);
  EXPECT_NEAR(std::sqrt(var), 0.5, 0.05);
}

TEST(SimulatedDisplay, SameSeedSameNoise) {
  SimulatedDisplayConfig c;
  SimulatedDisplay a(c), b(c);
  core::ToolState sa, sb;
  a.Read(sa);
  b.Read(sb);
  EXPECT_EQ(sa.f_meas_W, sb.f_meas_W);
}

}  // namespace
}  // namespace hvt::device
