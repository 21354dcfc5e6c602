#include "hvt/scenes/saw_blade.hpp"

#include <gtest/gtest.h>

#include "hvt/core/error.hpp"

namespace hvt::scenes {
namespace {

// Tool z (the blade's length axis) pointing straight down onto the object plane z = 0.
SceneInput BladeDown(double tip_depth_m) {
  SceneInput in;
  in.self.q_WT = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
  in.self.p_W = Eigen::Vector3d(0, 0, 0.10 - tip_depth_m);
  return in;
}

TEST(SawBlade, DefaultMeshHasAtLeast200Elements) {
  SawBladeScene saw(SawBladeConfig{}, DeviceLimits{});
  EXPECT_GE(saw.model()->fem->mesh().elements.size(), 200u);
  EXPECT_EQ(saw.nodal_displacements().size(), 2 * 41 * 6);
}

TEST(SawBlade, FreeBladeDoesNotDeform) {
  SawBladeScene saw(SawBladeConfig{}, DeviceLimits{});
  SceneOutput out;
  saw.Update(BladeDown(-0.01), out);  // tip 1 cm above the object
  EXPECT_EQ(out.f_d_W.norm(), 0.0);
  EXPECT_EQ(saw.nodal_displacements().norm(), 0.0);
}

TEST(SawBlade, TheToolDeformsUnderTheContactForce) {
  SawBladeScene saw(SawBladeConfig{}, DeviceLimits{});
  SceneOutput out;
  saw.Update(BladeDown(0.001), out);  // 1 mm penetration of the undeformed tip
  EXPECT_EQ(out.causality, Causality::kImpedance);
  EXPECT_GT(out.f_d_W.z(), 19.0);  // ≈ k_c·1 mm, softened by the blade in series
  EXPECT_LT(out.f_d_W.z(), 20.0);
  EXPECT_TRUE(out.events & kEventCollision);
  // Tip deflection = compliance × load, pushed back along the object normal.
  const Eigen::Vector2d u_tip = saw.tip_deflection();
  EXPECT_GT(out.deflection_W.z(), 0.0);
  EXPECT_NEAR(out.deflection_W.norm(), u_tip.norm(), 1e-15);
  // Axial compression of a 100×20×1 mm steel strip, P·L/(E·A) ≈ 20 N · 2.5e-8 m/N = 0.5 µm,
  // plus the bending of the eccentric corner load.
  EXPECT_GT(-u_tip.x(), 0.9 * out.f_d_W.z() * 0.1 / (200e9 * 0.02 * 0.001));
  // Clamped root nodes do not move.
  for (int d = 0; d < 12; ++d) EXPECT_EQ(saw.nodal_displacements()[d], 0.0);
}

TEST(SawBlade, EdgewiseBendingMatchesTheTipCompliance) {
  SawBladeConfig c;
  c.tip_node_iy = 0;
  SawBladeScene saw(c, DeviceLimits{});
  // Blade horizontal along world x (tool z → world x), width along world −z: the plane z = 0
  // touches the lower blade edge from below, a bending load across the blade.
  SceneInput in;
  in.self.q_WT = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY());  // tool z → world x
  // tool x → world −z; tip node iy = 0 sits at width −W/2 → world z = +W/2 above p_W.
  in.self.p_W = Eigen::Vector3d(0, 0, -0.01 - 0.0005);
  SceneOutput out;
  saw.Update(in, out);
  ASSERT_GT(out.f_d_W.z(), 0.0);
  const Eigen::Matrix2d& C = saw.model()->tip_compliance;
  // Load −f along blade y (tool x = world −z ⇒ world +z force is blade −y).
  EXPECT_NEAR(saw.tip_deflection().y(), -C(1, 1) * out.f_d_W.z(), 1e-12);
  // Edgewise stiffness of the strip, 3EI/L³ ≈ 4e5 N/m (beam), FE a few percent stiffer.
  EXPECT_GT(1.0 / C(1, 1), 3.0e5);
  EXPECT_LT(1.0 / C(1, 1), 4.5e5);
}

TEST(SawBlade, ModelIsSharedBetweenUsers) {
  const auto model = BuildSawBladeModel(SawBladeConfig{});
  SawBladeScene a(SawBladeConfig{}, DeviceLimits{}, "", model);
  SawBladeScene b(SawBladeConfig{}, DeviceLimits{}, "", model);
  EXPECT_EQ(a.model().get(), b.model().get());
}

TEST(SawBlade, RejectsATipNodeOutsideTheMesh) {
  EXPECT_THROW(ParseSawBladeConfig({{"tip_node_iy", 9}}), core::InputError);
}

}  // namespace
}  // namespace hvt::scenes
