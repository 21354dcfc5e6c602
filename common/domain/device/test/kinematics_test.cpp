// Kinematics mapping, thesis §2.4.4: eq. 2.28–2.30 pinned on rotations with known results,
// velocity fixing (2.32) carried to the end-effector's z axis, the power through the port kept,
// and MappedDevice reading and commanding a display in the scene's frame without allocating.
#include "hvt/device/kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hvt/core/error.hpp"
#include "hvt/rt/alloc_counter.hpp"

namespace hvt::device {
namespace {

constexpr double kTol = 1e-12;

std::string ErrorOf(const nlohmann::json& j) {
  try {
    ParseKinematicsConfig(j, "kin.json");
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Kinematics, TheIdentityMapChangesNothing) {
  KinematicsMap m;
  core::ToolState d;
  d.p_W = {0.1, -0.2, 0.3};
  d.q_WT = RotationFromRpyDeg(10, 20, 30);
  d.v_W = {1, 2, 3};
  d.f_meas_W = {4, 5, 6};
  core::ToolState v;
  m.ToVirtual(d, v);
  EXPECT_TRUE(v.p_W.isApprox(d.p_W, kTol));
  EXPECT_LT(v.q_WT.angularDistance(d.q_WT), 1e-9);
  EXPECT_TRUE(v.v_W.isApprox(d.v_W, kTol));
  EXPECT_TRUE(v.f_meas_W.isApprox(d.f_meas_W, kTol));
  EXPECT_TRUE(KinematicsConfig{}.identity());
}

// A display mounted turned 90° about the scene's z axis: its x is the scene's y.
TEST(Kinematics, AMountTurned90DegreesMapsTheDisplaysXOntoTheScenesY) {
  KinematicsConfig c;
  c.R_wv_wh = RotationFromRpyDeg(0, 0, 90);
  c.t_wv = {0, 0, 0.5};
  KinematicsMap m(c);
  EXPECT_TRUE(m.PositionToVirtual({0.1, 0, 0}).isApprox(Eigen::Vector3d(0, 0.1, 0.5), 1e-12));
  EXPECT_TRUE(m.PositionToDevice({0, 0.1, 0.5}).isApprox(Eigen::Vector3d(0.1, 0, 0), 1e-12));
  core::ToolState d, v;
  d.f_meas_W = {10, 0, 0};
  m.ToVirtual(d, v);
  EXPECT_TRUE(v.f_meas_W.isApprox(Eigen::Vector3d(0, 10, 0), 1e-12));
}

// Eq. 2.28–2.29: the calibrated ^eh R_ev makes eq. 2.30 give the virtual tool's initial
// orientation at the end-effector's initial orientation, and the chain of eq. 2.28 holds.
TEST(Kinematics, CalibrationSolvesEq229AndEq230ReproducesTheInitialToolOrientation) {
  KinematicsConfig c;
  c.R_wv_wh = RotationFromRpyDeg(0, 0, 90);
  KinematicsMap m(c);
  const Eigen::Quaterniond R_wh_eh = RotationFromRpyDeg(10, 20, 30);
  const Eigen::Quaterniond R_wv_ev0 = RotationFromRpyDeg(0, -90, 0);
  m.CalibrateTool(R_wh_eh, R_wv_ev0);
  EXPECT_LT(m.ToolOrientation(R_wh_eh).angularDistance(R_wv_ev0), 1e-9);
  // Eq. 2.28: ^ev R_eh = ^ev R_wv · ^wv R_wh · ^wh R_eh.
  const Eigen::Quaterniond R_ev_eh = m.config().R_eh_ev.conjugate();
  EXPECT_LT(R_ev_eh.angularDistance(R_wv_ev0.conjugate() * c.R_wv_wh * R_wh_eh), 1e-9);
  // The end-effector turned by 25° about its own x: the virtual tool turns by 25° too.
  const Eigen::Quaterniond turned =
      R_wh_eh * Eigen::Quaterniond(Eigen::AngleAxisd(25.0 * M_PI / 180, Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(m.ToolOrientation(turned).angularDistance(R_wv_ev0), 25.0 * M_PI / 180, 1e-9);
}

// Eq. 2.32: with the drill along the end-effector's z axis (^eh R_ev = I), a velocity along the
// virtual drill's axis reaches the display as a velocity along its end-effector's z axis.
TEST(Kinematics, VelocityFixingAlongTheDrillAxisIsAlongTheEndEffectorsZ) {
  KinematicsConfig c;
  c.R_wv_wh = RotationFromRpyDeg(90, 0, 0);  // display's z is the scene's −y
  KinematicsMap m(c);
  const Eigen::Quaterniond R_wh_eh = RotationFromRpyDeg(0, 30, 0);
  const Eigen::Vector3d drill_axis_wv = m.ToolOrientation(R_wh_eh) * Eigen::Vector3d::UnitZ();
  DeviceCommand v, d;
  v.v_d_W = 0.01 * drill_axis_wv;  // 1 cm/s along the drill (42 N at Λ = 5.67e-6)
  m.ToDevice(v, d);
  const Eigen::Vector3d z_eh_in_wh = R_wh_eh * Eigen::Vector3d::UnitZ();
  EXPECT_TRUE(d.v_d_W.isApprox(0.01 * z_eh_in_wh, 1e-12)) << d.v_d_W.transpose();
}

// Scaled workspace: velocities ×s, forces ÷s, so f·v through the port is unchanged.
TEST(Kinematics, AScaledWorkspaceKeepsThePowerThroughThePort) {
  KinematicsConfig c;
  c.R_wv_wh = RotationFromRpyDeg(15, -40, 70);
  c.scale = 2.5;
  c.t_wv = {0.1, 0.2, 0.3};
  KinematicsMap m(c);
  core::ToolState d, v;
  d.v_W = {0.03, -0.02, 0.05};
  d.f_meas_W = {12, -7, 40};
  m.ToVirtual(d, v);
  EXPECT_NEAR(v.v_W.dot(v.f_meas_W), d.v_W.dot(d.f_meas_W), 1e-12);
  DeviceCommand cv, cd;
  cv.x_d_W = m.PositionToVirtual({0.01, 0.02, 0.03});
  cv.v_d_W = v.v_W;
  cv.f_render_W = v.f_meas_W;
  m.ToDevice(cv, cd);
  EXPECT_TRUE(cd.x_d_W.isApprox(Eigen::Vector3d(0.01, 0.02, 0.03), 1e-12));
  EXPECT_TRUE(cd.v_d_W.isApprox(d.v_W, 1e-12));
  EXPECT_TRUE(cd.f_render_W.isApprox(d.f_meas_W, 1e-12));
}

TEST(Kinematics, TheJsonNamesEveryBadKey) {
  const KinematicsConfig c = ParseKinematicsConfig(
      nlohmann::json::parse(R"({"mount_rpy_deg":[0,0,90],"offset_m":[0,0,0.2],"scale":2,
                                "calibrate_tool_rpy_deg":[0,0,0]})"),
      "kin.json");
  EXPECT_LT(c.R_wv_wh.angularDistance(RotationFromRpyDeg(0, 0, 90)), 1e-12);
  EXPECT_TRUE(c.calibrate_tool);
  EXPECT_EQ(c.scale, 2.0);
  EXPECT_NE(ErrorOf({{"mount", {0, 0, 90}}}).find("accepted: mount_rpy_deg"), std::string::npos);
  EXPECT_NE(ErrorOf({{"scale", 0}}).find("'scale': must be in [0.01, 100]"), std::string::npos);
  EXPECT_NE(ErrorOf({{"offset_m", {0, 0}}}).find("'offset_m': expected an array of 3"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf({{"tool_rpy_deg", {0, 0, 0}}, {"calibrate_tool_rpy_deg", {0, 0, 0}}}).find("either"),
      std::string::npos);
  EXPECT_NE(ErrorOf(nlohmann::json::array()).find("kin.json: expected a JSON object"),
            std::string::npos);
}

// A display that reports a fixed state and keeps the last command.
class FixedDevice final : public Device {
 public:
  const char* Name() const noexcept override { return "fixed"; }
  const DeviceLimits& limits() const noexcept override { return limits_; }
  void Read(core::ToolState& out) noexcept override { out = state; }
  void Write(const DeviceCommand& cmd) noexcept override { last = cmd; }
  core::ToolState state;
  DeviceCommand last;

 private:
  DeviceLimits limits_;
};

TEST(MappedDevice, ReadsInTheScenesFrameCommandsInTheDisplaysAndDoesNotAllocate) {
  auto inner = std::make_unique<FixedDevice>();
  FixedDevice* raw = inner.get();
  raw->state.p_W = {0.1, 0, 0};
  raw->state.q_WT = RotationFromRpyDeg(0, 0, 0);
  KinematicsConfig c;
  c.R_wv_wh = RotationFromRpyDeg(0, 0, 90);
  c.scale = 2.0;
  c.calibrate_tool = true;
  c.initial_R_wv_ev = RotationFromRpyDeg(180, 0, 0);  // the drill points down in the scene
  MappedDevice dev(std::move(inner), c);
  EXPECT_EQ(dev.limits().max_velocity_mps, 2.0 * DeviceLimits{}.max_velocity_mps);
  EXPECT_EQ(dev.limits().max_force_N, DeviceLimits{}.max_force_N / 2.0);
  ASSERT_TRUE(rt::AllocCounter::Available());
  core::ToolState v;
  DeviceCommand cmd;
  cmd.x_d_W = {0, 0.4, 0};
  cmd.shown.task_axis_W = {0, 1, 0};
  const uint64_t before = rt::AllocCounter::ArmedAllocations();
  rt::AllocCounter::ArmThisThread();
  dev.Read(v);
  dev.Write(cmd);
  rt::AllocCounter::DisarmThisThread();
  EXPECT_EQ(rt::AllocCounter::ArmedAllocations() - before, 0u);
  EXPECT_TRUE(v.p_W.isApprox(Eigen::Vector3d(0, 0.2, 0), 1e-12)) << v.p_W.transpose();
  EXPECT_LT(v.q_WT.angularDistance(c.initial_R_wv_ev), 1e-9);  // calibrated at the first Read
  EXPECT_TRUE(raw->last.x_d_W.isApprox(Eigen::Vector3d(0.2, 0, 0), 1e-12));
  // The person at the display pushes along the task axis in his own frame.
  EXPECT_TRUE(raw->last.shown.task_axis_W.isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
  EXPECT_THROW(MappedDevice(nullptr, c), core::InputError);
}

}  // namespace
}  // namespace hvt::device
