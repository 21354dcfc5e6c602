#include "hvt/scenes/deformable_box.hpp"

#include <gtest/gtest.h>

#include "hvt/core/error.hpp"

namespace hvt::scenes {
namespace {

TEST(DeformableBox, PushingDeformsAndPushesBack) {
  DeformableBoxScene box(DeformableBoxConfig{}, DeviceLimits{});
  SceneInput in;
  SceneOutput out;
  // Sphere (r = 1.5 cm) centred 1 cm above the surface centre: 5 mm overlap with the centre node.
  in.self.p_W = Eigen::Vector3d(0, 0, 0.010);
  for (int k = 0; k < 500; ++k) box.Update(in, out);
  EXPECT_EQ(out.causality, Causality::kImpedance);
  EXPECT_GT(out.f_d_W.z(), 0.1);             // pushes the avatar up, out of the box
  EXPECT_LT(std::abs(out.f_d_W.x()), 1e-6);  // symmetric
  EXPECT_GT(out.state, 0u);                  // nodes in contact
  EXPECT_GT(box.MaxDisplacement(), 1e-3);    // the surface gave way
  EXPECT_GT(out.stored_energy_J, 0.0);
}

TEST(DeformableBox, ReturnsToRestAfterRelease) {
  DeformableBoxScene box(DeformableBoxConfig{}, DeviceLimits{});
  SceneInput in;
  SceneOutput out;
  for (int k = 0; k < 500; ++k) {  // press 2 cm deep off-centre, then let go
    in.self.p_W = Eigen::Vector3d(0.02, -0.01, 0.015 - 0.02 * k / 500.0);
    box.Update(in, out);
  }
  ASSERT_GT(box.MaxDisplacement(), 5e-3);
  in.self.p_W = Eigen::Vector3d(0, 0, 0.5);  // far away
  for (int k = 0; k < 3000; ++k) box.Update(in, out);
  EXPECT_LT(box.MaxDisplacement(), 1e-6);
  EXPECT_LT(box.last_energy_J(), 1e-9);
  EXPECT_EQ(out.f_d_W.norm(), 0.0);
}

TEST(DeformableBox, RejectsAnUnstableIntegrationStep) {
  DeformableBoxConfig c;
  c.node_mass_kg = 1e-4;  // ω·dt ≫ 2 at 1 kHz
  try {
    DeformableBoxScene box(c, DeviceLimits{}, "box.json");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("node_mass_kg"), std::string::npos) << e.what();
  }
  c.substeps = 20;  // smaller step: stable again
  c.node_mass_kg = 1e-3;
  EXPECT_NO_THROW(DeformableBoxScene(c, DeviceLimits{}));
}

}  // namespace
}  // namespace hvt::scenes
