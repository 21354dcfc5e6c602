#include "hvt/scenes/wall.hpp"

#include <gtest/gtest.h>

#include "hvt/core/error.hpp"

namespace hvt::scenes {
namespace {

WallScene FlatWall() {
  WallConfig c;
  c.step_heights_m = {0.0};
  return WallScene(c, DeviceLimits{});
}

TEST(Wall, PenaltyForceWithDampingOnlyWhileEntering) {  // eq. B.1
  WallScene wall = FlatWall();
  SceneInput in;
  SceneOutput out;
  in.self.p_W = Eigen::Vector3d(0.3, 0.1, 0.01 - 0.002);  // r = 1 cm: 2 mm penetration
  wall.Update(in, out);
  EXPECT_NEAR(out.f_d_W.z(), 20000 * 0.002, 1e-9);
  EXPECT_TRUE(out.events & kEventCollision);
  EXPECT_EQ(out.state, 1u);
  in.self.v_W = Eigen::Vector3d(0, 0, -0.05);  // entering: + b_s·v_s
  wall.Update(in, out);
  EXPECT_NEAR(out.f_d_W.z(), 40.0 + 100 * 0.05, 1e-9);
  in.self.v_W = Eigen::Vector3d(0, 0, 0.05);  // leaving: b_s = 0
  wall.Update(in, out);
  EXPECT_NEAR(out.f_d_W.z(), 40.0, 1e-9);
  EXPECT_NEAR(out.stored_energy_J, 0.5 * 20000 * 0.002 * 0.002, 1e-12);
  in.self.p_W.z() = 0.02;
  wall.Update(in, out);
  EXPECT_EQ(out.f_d_W.norm(), 0.0);
  EXPECT_EQ(out.state, 0u);
}

TEST(Wall, StairsHaveTreadsAndRisers) {
  WallScene stairs(WallConfig{}, DeviceLimits{});  // steps 0, 3, 6 cm high, 5 cm deep
  SceneInput in;
  SceneOutput out;
  in.self.p_W = Eigen::Vector3d(0.075, 0, 0.03 + 0.009);  // on step 1's tread, 1 mm deep
  stairs.Update(in, out);
  EXPECT_EQ(out.state, 2u);
  EXPECT_NEAR(out.f_d_W.z(), 20.0, 1e-9);
  stairs.Reset();
  // Low on step 0, against step 1's riser at s = 5 cm: pushed back along −run.
  in.self.p_W = Eigen::Vector3d(0.05 - 0.009, 0, 0.015);
  stairs.Update(in, out);
  EXPECT_EQ(out.state, 2u);
  EXPECT_NEAR(out.f_d_W.x(), -20.0, 1e-9);
  EXPECT_NEAR(out.f_d_W.z(), 0.0, 1e-12);
  // Pushed into the riser past the sphere centre: the normal is kept, no pop-through
  // (k_s·12 mm = 240 N, clamped at the device's 170 N).
  in.self.p_W.x() = 0.052;
  stairs.Update(in, out);
  EXPECT_NEAR(out.f_d_W.x(), -DeviceLimits{}.max_force_N, 1e-9);
  EXPECT_NEAR(out.f_d_W.z(), 0.0, 1e-12);
}

TEST(Wall, EdgeIsRoundedBySphereNotNormalJump) {
  WallScene stairs(WallConfig{}, DeviceLimits{});
  SceneInput in;
  SceneOutput out;
  // Centre diagonally above/before the edge of step 1 (s = 5 cm, h = 3 cm).
  in.self.p_W = Eigen::Vector3d(0.05 - 0.005, 0, 0.03 + 0.005);
  stairs.Update(in, out);
  const double pen = 0.01 - std::sqrt(2.0) * 0.005;
  EXPECT_NEAR(out.f_d_W.norm(), 20000 * pen, 1e-6);
  EXPECT_NEAR(out.f_d_W.x(), -out.f_d_W.z(), 1e-9);
}

TEST(Wall, RejectsRunParallelToUp) {
  EXPECT_THROW(ParseWallConfig({{"run_W", {0, 0, 1}}}), core::InputError);
  EXPECT_THROW(ParseWallConfig({{"step_heights_m", nlohmann::json::array()}}), core::InputError);
}

}  // namespace
}  // namespace hvt::scenes
