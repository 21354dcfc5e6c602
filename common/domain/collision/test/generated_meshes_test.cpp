#include "hvt/collision/generated_meshes.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <utility>

#include "hvt/core/error.hpp"

namespace hvt::collision {
namespace {

// Thesis §2.4, Table 2.3.
constexpr int kSkullTriangles = 48752, kSkullVertices = 40561;
constexpr int kDrillTriangles = 4288, kDrillVertices = 2175;
constexpr double kMillimetre = 1e-3;

double SignedVolume(const TriangleMesh& m) {
  double v6 = 0.0;
  for (const auto& t : m.triangles) {
    v6 += m.vertices_m[t[0]].dot(m.vertices_m[t[1]].cross(m.vertices_m[t[2]]));
  }
  return v6 / 6.0;
}

/// Every directed edge, keyed by vertex *positions* (duplicated seam vertices are the same
/// point), must be matched by exactly one opposite edge: closed and consistently wound.
void ExpectClosedByPosition(const TriangleMesh& m) {
  using P = std::array<double, 3>;
  auto key = [&](int i) {
    const auto& v = m.vertices_m[static_cast<std::size_t>(i)];
    return P{v.x(), v.y(), v.z()};
  };
  std::map<std::pair<P, P>, int> directed;
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{key(t[k]), key(t[(k + 1) % 3])}];
  }
  int bad = 0;
  for (const auto& [edge, count] : directed) {
    const auto it = directed.find({edge.second, edge.first});
    if (count != 1 || it == directed.end() || it->second != 1) ++bad;
  }
  EXPECT_EQ(bad, 0) << "open, non-manifold or inconsistently wound edges";
}

void ExpectNoDegenerateTriangle(const TriangleMesh& m) {
  int degenerate = 0;
  for (const auto& t : m.triangles) {
    const auto& a = m.vertices_m[t[0]];
    if ((m.vertices_m[t[1]] - a).cross(m.vertices_m[t[2]] - a).norm() < 1e-14) ++degenerate;
  }
  EXPECT_EQ(degenerate, 0);
}

class GeneratedMeshes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    skull_ = new TriangleMesh(MakeSkullMesh());
    drill_ = new TriangleMesh(MakeDrillMesh());
  }
  static void TearDownTestSuite() {
    delete skull_;
    delete drill_;
  }
  static const TriangleMesh* skull_;
  static const TriangleMesh* drill_;
};
const TriangleMesh* GeneratedMeshes::skull_ = nullptr;
const TriangleMesh* GeneratedMeshes::drill_ = nullptr;

TEST_F(GeneratedMeshes, SkullHasTable23Counts) {
  EXPECT_EQ(static_cast<int>(skull_->triangles.size()), kSkullTriangles);  // exact
  EXPECT_EQ(static_cast<int>(skull_->vertices_m.size()), 40590);
  EXPECT_NEAR(static_cast<double>(skull_->vertices_m.size()), kSkullVertices,
              0.001 * kSkullVertices);  // stated tolerance: 0.1 %
}

TEST_F(GeneratedMeshes, SkullHasTable23Size) {
  const Eigen::AlignedBox3d box = skull_->Bounds();
  EXPECT_NEAR(box.sizes().x(), 0.1921, kMillimetre);
  EXPECT_NEAR(box.sizes().y(), 0.2420, kMillimetre);
  EXPECT_NEAR(box.sizes().z(), 0.3225, kMillimetre);
  EXPECT_NEAR(box.center().norm(), 0.0, 1e-12);  // centred on O
}

TEST_F(GeneratedMeshes, SkullIsClosedOutwardAndNotDegenerate) {
  ExpectClosedByPosition(*skull_);
  ExpectNoDegenerateTriangle(*skull_);
  // Between the inscribed and the bounding ellipsoid volume (4/3 π abc with ±relief).
  const double ellipsoid = 4.0 / 3.0 * M_PI * 0.1921 * 0.2420 * 0.3225 / 8.0;
  EXPECT_GT(SignedVolume(*skull_), 0.85 * ellipsoid);
  EXPECT_LT(SignedVolume(*skull_), 1.1 * ellipsoid);
}

TEST_F(GeneratedMeshes, SkullHasSurfaceRelief) {
  // Radial distance in the normalised ellipsoid metric varies by more than the 2 % relief
  // would allow if it were a plain ellipsoid (≈ 1 everywhere).
  double lo = 1e9, hi = 0.0;
  for (const auto& v : skull_->vertices_m) {
    const double r = v.cwiseQuotient(Eigen::Vector3d(0.1921, 0.2420, 0.3225) / 2).norm();
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  EXPECT_GT(hi - lo, 0.02);
  EXPECT_LT(hi, 1.1);
}

TEST_F(GeneratedMeshes, DrillHasTable23CountsExactly) {
  EXPECT_EQ(static_cast<int>(drill_->triangles.size()), kDrillTriangles);
  EXPECT_EQ(static_cast<int>(drill_->vertices_m.size()), kDrillVertices);
}

TEST_F(GeneratedMeshes, DrillHasTable23SizeAndTipAtOrigin) {
  const Eigen::AlignedBox3d box = drill_->Bounds();
  EXPECT_NEAR(box.sizes().x(), 0.0574, kMillimetre);
  EXPECT_NEAR(box.sizes().y(), 0.0268, kMillimetre);
  EXPECT_NEAR(box.sizes().z(), 0.2504, kMillimetre);
  // The tip is the apex (0, 0, 0), the most forward point along +z_T.
  EXPECT_EQ(box.max().z(), 0.0);
  bool has_apex = false;
  for (const auto& v : drill_->vertices_m) has_apex |= v.isZero(0.0);
  EXPECT_TRUE(has_apex);
}

TEST_F(GeneratedMeshes, DrillIsClosedOutwardAndNotDegenerate) {
  ExpectClosedByPosition(*drill_);
  ExpectNoDegenerateTriangle(*drill_);
  const DrillMeshConfig c;
  const double handle = c.size_m.x() * c.size_m.y() * (c.size_m.z() - c.bit_exposed_m);
  const double bit = M_PI * c.bit_radius_m * c.bit_radius_m * (c.bit_exposed_m + c.bit_inset_m);
  EXPECT_NEAR(SignedVolume(*drill_), handle + bit, 0.01 * bit);
}

TEST(GeneratedMeshesConfig, CountsFollowTheDocumentedFormulas) {
  SkullMeshConfig s;
  s.segments = 40;
  s.bands = 21;
  s.strip_borders = 7;
  const TriangleMesh skull = MakeSkullMesh(s);
  EXPECT_EQ(skull.triangles.size(), 2u * 40 * 20);
  EXPECT_EQ(skull.vertices_m.size(), 2u + 41 * (20 + 7));
  ExpectClosedByPosition(skull);

  DrillMeshConfig d;
  d.bit_segments = 12;
  d.bit_rings = 5;
  d.handle_segments = 3;
  const TriangleMesh drill = MakeDrillMesh(d);
  EXPECT_EQ(drill.triangles.size(), 2u * 12 * 5 + 8 * 3 + 4);
  EXPECT_EQ(drill.vertices_m.size(), 13u * 5 + 2 + 4 * 4);
  ExpectClosedByPosition(drill);
}

TEST(GeneratedMeshesConfig, IsDeterministic) {
  const TriangleMesh a = MakeDrillMesh(), b = MakeDrillMesh();
  ASSERT_EQ(a.vertices_m.size(), b.vertices_m.size());
  for (std::size_t i = 0; i < a.vertices_m.size(); ++i) {
    ASSERT_EQ(a.vertices_m[i], b.vertices_m[i]);
  }
  ASSERT_EQ(a.triangles, b.triangles);
}

TEST(GeneratedMeshesConfig, RejectsBadConfig) {
  SkullMeshConfig s;
  s.strip_borders = 200;
  EXPECT_THROW(MakeSkullMesh(s), core::InputError);
  s = {};
  s.size_m.x() = 0.0;
  EXPECT_THROW(MakeSkullMesh(s), core::InputError);
  DrillMeshConfig d;
  d.bit_radius_m = 0.02;  // thicker than the 2.68 cm handle
  EXPECT_THROW(MakeDrillMesh(d), core::InputError);
  d = {};
  d.bit_exposed_m = 0.3;
  EXPECT_THROW(MakeDrillMesh(d), core::InputError);
}

}  // namespace
}  // namespace hvt::collision
