// The 3D view's display meshes: the skull reduced for software WebGL keeps its shape.
#include "vr_web.hpp"

#include <gtest/gtest.h>

#include "hvt/collision/generated_meshes.hpp"

namespace hvt::vr {
namespace {

TEST(DisplayMesh, TheSkullIsReducedToTheBudgetAndKeepsItsShape) {
  const collision::TriangleMesh full = collision::MakeSkullMesh();
  ASSERT_GT(full.triangles.size(), 40000u);
  const std::size_t budget = ViewConfig{}.max_view_triangles;
  const collision::TriangleMesh d = DisplayMesh(full, budget);
  EXPECT_LE(d.triangles.size(), budget);
  EXPECT_GE(d.triangles.size(), budget / 2) << "simplified far below the budget";
  for (const auto& t : d.triangles) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_GE(t[k], 0);
      ASSERT_LT(t[k], static_cast<int>(d.vertices_m.size()));
    }
  }
  // The outline stays: the bounds within 2 mm, every kept vertex inside the original bounds.
  const Eigen::AlignedBox3d a = full.Bounds(), b = d.Bounds();
  EXPECT_LT((a.min() - b.min()).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_LT((a.max() - b.max()).cwiseAbs().maxCoeff(), 2e-3);
  for (const auto& v : d.vertices_m) {
    ASSERT_TRUE(a.exteriorDistance(v) < 1e-6) << v.transpose();
  }
}

TEST(DisplayMesh, TheDrillIsReducedToTheToolBudgetAndKeepsItsOutline) {
  const collision::TriangleMesh full = collision::MakeDrillMesh();
  ASSERT_EQ(full.triangles.size(), 4288u);  // Table 2.3
  const collision::TriangleMesh d = DisplayMesh(full, ViewConfig{}.max_view_tool_triangles);
  EXPECT_LE(d.triangles.size(), 1500u);
  EXPECT_GE(d.triangles.size(), 750u) << "simplified far below the budget";
  const Eigen::AlignedBox3d a = full.Bounds(), b = d.Bounds();
  EXPECT_LT((a.min() - b.min()).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((a.max() - b.max()).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(DisplayMesh, AMeshWithinTheBudgetOrABudgetOfZeroIsLeftAsItIs) {
  const collision::TriangleMesh full = collision::MakeSkullMesh();
  EXPECT_EQ(DisplayMesh(full, 0).triangles.size(), full.triangles.size());
  EXPECT_EQ(DisplayMesh(full, full.triangles.size()).triangles.size(), full.triangles.size());
  const collision::TriangleMesh empty;
  EXPECT_TRUE(DisplayMesh(empty, 10).triangles.empty());
}

}  // namespace
}  // namespace hvt::vr
