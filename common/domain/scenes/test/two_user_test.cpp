#include "hvt/scenes/two_user.hpp"

#include <gtest/gtest.h>

namespace hvt::scenes {
namespace {

TEST(PullSpring, BothUsersFeelHookesLaw) {  // f = k(Δx1 − Δx2)
  PullSpringConfig c1, c2;
  c1.user = 1;
  c2.user = 2;
  PullSpringScene s1(c1, DeviceLimits{}), s2(c2, DeviceLimits{});
  SceneInput in1, in2;
  in1.peer_valid = in2.peer_valid = true;
  SceneOutput o1, o2;
  s1.Update(in1, o1);  // origins
  s2.Update(in2, o2);
  // User 1 pulls 10 cm to −x, user 2 10 cm to +x: the spring is 20 cm longer.
  const Eigen::Vector3d p1(-0.1, 0.05, 0), p2(0.1, 0, 0.02);
  in1.self.p_W = in2.peer.p_W = p1;
  in2.self.p_W = in1.peer.p_W = p2;
  s1.Update(in1, o1);
  s2.Update(in2, o2);
  EXPECT_NEAR(o1.f_d_W.x(), 200 * 0.2, 1e-9);   // pulls user 1 towards +x
  EXPECT_NEAR(o2.f_d_W.x(), -200 * 0.2, 1e-9);  // and user 2 towards −x
  EXPECT_NEAR(o1.f_d_W.y(), 0.0, 1e-12);        // 1 DoF
  EXPECT_NEAR(o1.stored_energy_J, 0.5 * 200 * 0.04, 1e-12);
  EXPECT_NEAR(o1.progress_m, 0.2, 1e-12);
}

struct LoadPair {
  explicit LoadPair(bool rotation = true) {
    LoadTransportConfig c;
    c.rotation = rotation;
    c.user = 1;
    s1 = std::make_unique<LoadTransportScene>(c, DeviceLimits{});
    c.user = 2;
    s2 = std::make_unique<LoadTransportScene>(c, DeviceLimits{});
    in1.peer_valid = in2.peer_valid = true;
    Tick(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());  // origins at 0
  }
  void Tick(const Eigen::Vector3d& f1, const Eigen::Vector3d& f2) {
    in1.self.f_meas_W = in2.peer.f_meas_W = f1;
    in2.self.f_meas_W = in1.peer.f_meas_W = f2;
    in1.peer.p_W = in2.self.p_W;
    in2.peer.p_W = in1.self.p_W;
    s1->Update(in1, o1);
    s2->Update(in2, o2);
  }
  std::unique_ptr<LoadTransportScene> s1, s2;
  SceneInput in1, in2;
  SceneOutput o1, o2;
};

TEST(LoadTransport, HoldingTheWeightKeepsTheLoadStill) {
  LoadPair pair;
  const double G = 2.0 * 9.81;
  pair.Tick(Eigen::Vector3d(0, 0, G / 2), Eigen::Vector3d(0, 0, G / 2));
  EXPECT_EQ(pair.o1.causality, Causality::kAdmittance);
  EXPECT_LT(pair.o1.v_d_W.norm(), 1e-12);
  EXPECT_LT(pair.o2.v_d_W.norm(), 1e-12);
  pair.Tick(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());  // let go: it falls
  EXPECT_NEAR(pair.o1.v_d_W.z(), -0.005 * G, 1e-12);
}

TEST(LoadTransport, BothDevicesGetTheSameVelocity) {
  LoadPair pair(/*rotation=*/false);
  pair.Tick(Eigen::Vector3d(4, 1, 12), Eigen::Vector3d(2, -3, 8));
  EXPECT_TRUE(pair.o1.v_d_W.isApprox(pair.o2.v_d_W, 1e-12));
  const Eigen::Vector3d F(6, -2, 20 - 2.0 * 9.81);
  EXPECT_TRUE(pair.o1.v_d_W.isApprox(0.005 * F, 1e-12));  // v = μ·F
}

TEST(LoadTransport, LoadRotatesAboutTheGripOfAUserWhoHoldsStill) {
  LoadPair pair;
  const double G = 2.0 * 9.81;
  // User 2 exactly carries his share (no net force), user 1 lifts 10 N more.
  pair.Tick(Eigen::Vector3d(0, 0, G / 2 + 10), Eigen::Vector3d(0, 0, G / 2));
  EXPECT_NEAR(pair.o2.v_d_W.norm(), 0.0, 1e-12);          // pivot
  EXPECT_NEAR(pair.o1.v_d_W.z(), 2 * 0.005 * 10, 1e-12);  // rigid bar about grip 2
  // Follow the motion for a while: the load tilts (grip 1 higher, grip 2 lower: α > 0).
  for (int k = 0; k < 200; ++k) {
    pair.in1.self.p_W += pair.o1.v_d_W * 1e-3;
    pair.in2.self.p_W += pair.o2.v_d_W * 1e-3;
    pair.Tick(Eigen::Vector3d(0, 0, G / 2 + 10), Eigen::Vector3d(0, 0, G / 2));
  }
  EXPECT_GT(pair.s1->tilt_rad(), 0.01);
  EXPECT_NEAR(pair.s1->tilt_rad(), pair.s2->tilt_rad(), 1e-12);
}

TEST(LoadTransport, ReactionsFollowTheTiltFormulas) {
  LoadTransportScene s(LoadTransportConfig{}, DeviceLimits{});
  const double G = 2.0 * 9.81, a = 0.4;
  Eigen::Vector3d r1, r2;
  s.Reactions(a, 0.0, r1, r2);
  EXPECT_NEAR(r1.x(), -0.25 * G * std::sin(2 * a), 1e-12);
  EXPECT_NEAR(r2.x(), -0.25 * G * std::sin(2 * a), 1e-12);
  EXPECT_NEAR(-r1.z(), 0.5 * G * (1 - std::sin(a) * std::sin(a)), 1e-12);
  EXPECT_NEAR(-r2.z(), 0.5 * G * (1 + std::sin(a) * std::sin(a)), 1e-12);
}

TEST(LoadTransport, InvisibleWallStopsMotionIntoIt) {
  LoadPair pair(false);
  pair.in1.self.p_W = Eigen::Vector3d(0, 0, 0.3);  // at workspace_max z
  pair.Tick(Eigen::Vector3d(5, 0, 40), Eigen::Vector3d(5, 0, 40));
  EXPECT_EQ(pair.o1.v_d_W.z(), 0.0);
  EXPECT_GT(pair.o1.v_d_W.x(), 0.0);  // other directions still move
  EXPECT_EQ(pair.o1.state, 1u);
  EXPECT_GT(pair.o2.v_d_W.z(), 0.0);  // user 2 is not at the wall
}

}  // namespace
}  // namespace hvt::scenes
