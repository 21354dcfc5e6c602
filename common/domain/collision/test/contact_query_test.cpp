#include "hvt/collision/contact_query.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <thread>
#include <vector>

#include "hvt/collision/generated_meshes.hpp"
#include "hvt/collision/ray_triangle.hpp"
#include "hvt/core/error.hpp"

namespace hvt::collision {
namespace {

using Eigen::Vector3d;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Tool pose with the tip (the origin of T for the generated drill) at tip_W and z_T = axis.
core::ToolState Pose(const Vector3d& tip_W, const Vector3d& axis_W) {
  core::ToolState t;
  t.p_W = tip_W;
  t.q_WT = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis_W.normalized());
  return t;
}

/// Built once per BV type for the whole test program (the skull BVH takes ~0.1 s).
std::shared_ptr<const CollisionWorld> DefaultWorld(BoundingVolume bv = BoundingVolume::kOBBRSS) {
  static std::map<BoundingVolume, std::shared_ptr<const CollisionWorld>> cache;
  auto& w = cache[bv];
  if (!w) {
    CollisionWorldConfig c;
    c.bounding_volume = bv;
    w = CollisionWorld::CreateDefault(c);
  }
  return w;
}

// ---- Brute-force reference: every triangle, a different formulation than eq. 2.2–2.4 -------
// (plane intersection, then inside-test by edge cross products).
struct RefHit {
  bool hit = false;
  double rho = kInf;
  std::size_t object = 0;
  int triangle = -1;
  Vector3d point = Vector3d::Zero();
  Vector3d face_normal = Vector3d::Zero();  // unit, mesh winding
};

void BruteForce(const TriangleMesh& mesh_O, const Eigen::Isometry3d& X_WO, std::size_t object,
                const Vector3d& a_W, const Vector3d& b_W, RefHit& best) {
  for (std::size_t i = 0; i < mesh_O.triangles.size(); ++i) {
    const auto& t = mesh_O.triangles[i];
    const Vector3d p0 = X_WO * mesh_O.vertices_m[t[0]];
    const Vector3d p1 = X_WO * mesh_O.vertices_m[t[1]];
    const Vector3d p2 = X_WO * mesh_O.vertices_m[t[2]];
    const Vector3d n = (p1 - p0).cross(p2 - p0);
    if (n.norm() == 0.0) continue;
    const Vector3d nh = n.normalized();
    const double denom = nh.dot(b_W - a_W);
    if (std::abs(denom) < 1e-14 * (b_W - a_W).norm()) continue;
    const double rho = nh.dot(p0 - a_W) / denom;
    if (rho < 0.0 || rho > 1.0) continue;
    const Vector3d p = a_W + rho * (b_W - a_W);
    if ((p1 - p0).cross(p - p0).dot(n) < 0.0 || (p2 - p1).cross(p - p1).dot(n) < 0.0 ||
        (p0 - p2).cross(p - p2).dot(n) < 0.0) {
      continue;
    }
    if (rho < best.rho) {
      best.hit = true;
      best.rho = rho;
      best.object = object;
      best.triangle = static_cast<int>(i);
      best.point = p;
      best.face_normal = nh;
    }
  }
}

RefHit BruteForceWorld(const CollisionWorld& world, const core::ToolState& tool) {
  const Eigen::Matrix3d R = tool.q_WT.normalized().toRotationMatrix();
  const Vector3d tip = tool.p_W + R * world.ToolTip_T();
  const Vector3d start = tip - world.CastLength() * R.col(2);
  RefHit best;
  for (std::size_t o = 0; o < world.NumObjects(); ++o) {
    BruteForce(world.ObjectMesh(o), world.Object(o).X_WO, o, start, tip, best);
  }
  return best;
}

/// Random poses near the skull surface (fixed seed): the tip within −3…+8 cm of a random
/// surface point along an axis within 70° of the inward normal; every 5th pose fully random.
std::vector<core::ToolState> RandomPosesNearSkull(int n, unsigned seed) {
  const TriangleMesh& skull = DefaultWorld()->ObjectMesh(0);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<std::size_t> tri(0, skull.triangles.size() - 1);
  std::vector<core::ToolState> poses;
  for (int i = 0; i < n; ++i) {
    if (i % 5 == 4) {
      const Vector3d p(0.3 * (u(rng) - 0.5), 0.35 * (u(rng) - 0.5), 0.45 * (u(rng) - 0.5));
      const Vector3d axis = Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
      poses.push_back(Pose(p, axis.norm() > 1e-3 ? axis : Vector3d::UnitZ()));
      continue;
    }
    const auto& t = skull.triangles[tri(rng)];
    double m1 = u(rng), m2 = u(rng);
    if (m1 + m2 > 1.0) {
      m1 = 1.0 - m1;
      m2 = 1.0 - m2;
    }
    const Vector3d& p0 = skull.vertices_m[t[0]];
    const Vector3d s = p0 + m1 * (skull.vertices_m[t[1]] - p0) + m2 * (skull.vertices_m[t[2]] - p0);
    const Vector3d n =
        (skull.vertices_m[t[1]] - p0).cross(skull.vertices_m[t[2]] - p0).normalized();
    const Vector3d perp = n.unitOrthogonal();
    const double tilt = 70.0 * M_PI / 180.0 * u(rng);
    const Eigen::AngleAxisd spin(2.0 * M_PI * u(rng), n);
    const Vector3d axis = Eigen::AngleAxisd(tilt, spin * perp) * (-n);
    const double along = -0.03 + 0.11 * u(rng);
    poses.push_back(Pose(s + along * axis, axis));
  }
  return poses;
}

// ---- eq. 2.2–2.4 ------------------------------------------------------------------------------

TEST(IntersectSegmentTriangle, FindsRhoAndBarycentrics) {
  const Vector3d p0(0, 0, 0), p1(1, 0, 0), p2(0, 1, 0);
  SegmentTriangleHit h;
  ASSERT_TRUE(IntersectSegmentTriangle({0.2, 0.3, 1.0}, {0.2, 0.3, -1.0}, p0, p1, p2, h));
  EXPECT_DOUBLE_EQ(h.rho, 0.5);
  EXPECT_DOUBLE_EQ(h.mu1, 0.2);
  EXPECT_DOUBLE_EQ(h.mu2, 0.3);
  // Either direction through the plane (the test does not depend on the winding).
  ASSERT_TRUE(IntersectSegmentTriangle({0.2, 0.3, -1.0}, {0.2, 0.3, 3.0}, p0, p1, p2, h));
  EXPECT_DOUBLE_EQ(h.rho, 0.25);
}

TEST(IntersectSegmentTriangle, AppliesEveryCondition) {
  const Vector3d p0(0, 0, 0), p1(1, 0, 0), p2(0, 1, 0);
  SegmentTriangleHit h;
  EXPECT_FALSE(IntersectSegmentTriangle({-0.1, 0.3, 1}, {-0.1, 0.3, -1}, p0, p1, p2, h));  // μ1<0
  EXPECT_FALSE(IntersectSegmentTriangle({0.3, -0.1, 1}, {0.3, -0.1, -1}, p0, p1, p2, h));  // μ2<0
  EXPECT_FALSE(IntersectSegmentTriangle({0.6, 0.6, 1}, {0.6, 0.6, -1}, p0, p1, p2, h));  // μ1+μ2>1
  EXPECT_FALSE(IntersectSegmentTriangle({0.2, 0.2, 2}, {0.2, 0.2, 1}, p0, p1, p2, h));   // ρ<0…
  EXPECT_FALSE(IntersectSegmentTriangle({0.2, 0.2, -1}, {0.2, 0.2, -2}, p0, p1, p2, h));  // ρ>1
  EXPECT_FALSE(IntersectSegmentTriangle({-1, 0.2, 0}, {2, 0.2, 0}, p0, p1, p2, h));  // l·n = 0
  EXPECT_FALSE(IntersectSegmentTriangle({0, 0, 1}, {0, 0, -1}, p0, p1, p1, h));      // degenerate
  // Closed bounds: a hit exactly on an edge and exactly at the segment end counts.
  EXPECT_TRUE(IntersectSegmentTriangle({0.5, 0.5, 1}, {0.5, 0.5, 0}, p0, p1, p2, h));
  EXPECT_DOUBLE_EQ(h.rho, 1.0);
}

// ---- world construction ----------------------------------------------------------------------

TEST(CollisionWorld, DefaultWorldHasTheSkullAsObject1) {
  const auto world = DefaultWorld();
  ASSERT_EQ(world->NumObjects(), 1u);
  EXPECT_EQ(world->Object(0).id, 1u);
  EXPECT_EQ(world->Object(0).name, "skull");
  EXPECT_EQ(world->Object(0).num_triangles, 48752u);
  EXPECT_EQ(world->ToolMesh().triangles.size(), 4288u);
  EXPECT_DOUBLE_EQ(world->CastLength(), 0.12);
  EXPECT_EQ(world->GetBoundingVolume(), BoundingVolume::kOBBRSS);
}

TEST(CollisionWorld, RejectsBadInput) {
  auto object = [](uint32_t id) {
    SceneObject o;
    o.id = id;
    o.name = "cube";
    o.mesh = MakeDrillMesh();
    return o;
  };
  ToolModel tool;
  tool.mesh = MakeDrillMesh();
  auto create = [&](std::vector<SceneObject> objs, ToolModel t) {
    return CollisionWorld::Create(std::move(objs), std::move(t));
  };
  EXPECT_THROW(create({}, tool), core::InputError);
  EXPECT_THROW(create({object(0)}, tool), core::InputError);
  EXPECT_THROW(create({object(3), object(3)}, tool), core::InputError);
  auto bad_pose = object(2);
  bad_pose.X_WO.linear() *= 2.0;
  EXPECT_THROW(create({bad_pose}, tool), core::InputError);
  auto bad_index = object(2);
  bad_index.mesh.triangles[5][1] = 1 << 20;
  EXPECT_THROW(create({bad_index}, tool), core::InputError);
  auto nan_vertex = object(2);
  nan_vertex.mesh.vertices_m[7].x() = kNaN;
  EXPECT_THROW(create({nan_vertex}, tool), core::InputError);
  ToolModel bad_tool = tool;
  bad_tool.cast_length_m = 0.0;
  EXPECT_THROW(create({object(2)}, bad_tool), core::InputError);
  bad_tool = tool;
  bad_tool.p_TTip_m.x() = kInf;
  EXPECT_THROW(create({object(2)}, bad_tool), core::InputError);
  EXPECT_THROW(ParseBoundingVolume("aabb"), core::InputError);
  EXPECT_EQ(ParseBoundingVolume("rss"), BoundingVolume::kRSS);
}

TEST(ContactQuery, RejectsBadConfig) {
  ContactQueryConfig c;
  c.max_candidates = 0;
  EXPECT_THROW(ContactQuery(DefaultWorld(), c), core::InputError);
  c = {};
  c.release_margin_m = -1.0;
  EXPECT_THROW(ContactQuery(DefaultWorld(), c), core::InputError);
  EXPECT_THROW(ContactQuery(nullptr), core::InputError);
}

// ---- agreement with the brute-force reference -------------------------------------------------

class AgreesWithBruteForce : public ::testing::TestWithParam<BoundingVolume> {};

TEST_P(AgreesWithBruteForce, OnRandomPosesNearTheSkull) {
#if defined(__SANITIZE_ADDRESS__)
  if (GetParam() == BoundingVolume::kRSS) {
    // FCL 0.7 copies both BVHModels per RSS collide; the copy constructor allocates with malloc
    // and the destructor frees with delete[]: ASan aborts inside libfcl (not our code).
    GTEST_SKIP() << "FCL 0.7 RSS collide has an alloc/dealloc mismatch under ASan";
  }
#endif
  const auto world = DefaultWorld(GetParam());
  ContactQuery query(world);
  const auto poses = RandomPosesNearSkull(400, 20240613u);
  int hits = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const core::ToolState& tool = poses[i];
    const RefHit ref = BruteForceWorld(*world, tool);
    query.Reset();
    core::ContactInfo out;
    const ContactStatus status = query.Update(tool, out);
    ASSERT_EQ(out.in_contact, ref.hit) << "pose " << i;
    EXPECT_FALSE(query.Diagnostics().candidates_truncated);
    if (!ref.hit) {
      EXPECT_EQ(status, ContactStatus::kFree);
      continue;
    }
    ++hits;
    EXPECT_EQ(status, ContactStatus::kContactStarted);
    EXPECT_EQ(out.object_id, 1u);
    EXPECT_LT((out.entry_point_W - ref.point).norm(), 1e-6) << "pose " << i;
    const Vector3d axis = tool.q_WT * Vector3d::UnitZ();
    EXPECT_LT((out.axis_W - axis).norm(), 1e-12);
    // Same face normal, turned against the incoming axis.
    const Vector3d expected_n = ref.face_normal.dot(axis) > 0 ? -ref.face_normal : ref.face_normal;
    EXPECT_GT(out.normal_W.dot(expected_n), 1.0 - 1e-9) << "pose " << i;
    EXPECT_LT(out.normal_W.dot(axis), 0.0);
    EXPECT_NEAR(out.depth_m, (1.0 - ref.rho) * world->CastLength(), 1e-9);
    const auto cast = query.CastAxis(tool);
    ASSERT_TRUE(cast.has_value());
    EXPECT_EQ(cast->triangle, ref.triangle);
  }
  // The pose generator gives a real mix of hits and misses.
  EXPECT_GT(hits, 150);
  EXPECT_LT(hits, 350);
}

INSTANTIATE_TEST_SUITE_P(BvTypes, AgreesWithBruteForce,
                         ::testing::Values(BoundingVolume::kOBBRSS, BoundingVolume::kRSS,
                                           BoundingVolume::kOBB),
                         [](const auto& info) { return BoundingVolumeName(info.param); });

TEST(ContactQuery, FirstHitWinsAcrossSeveralPosedObjects) {
  // The skull (id 1) plus a 5 cm cube (id 7) above it, rotated 30° about x.
  SceneObject skull;
  skull.id = 1;
  skull.name = "skull";
  skull.mesh = MakeSkullMesh();
  SceneObject cube;
  cube.id = 7;
  cube.name = "cube";
  cube.mesh.vertices_m = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                          {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (auto& v : cube.mesh.vertices_m) v = 0.05 * v - Vector3d(0.025, 0.025, 0.025);
  cube.mesh.triangles = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                         {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  cube.X_WO = Eigen::Translation3d(0.0, 0.0, 0.22) * Eigen::AngleAxisd(M_PI / 6, Vector3d::UnitX());
  ToolModel tool;
  tool.mesh = MakeDrillMesh();
  const auto world = CollisionWorld::Create({skull, cube}, tool);
  ContactQuery query(world);
  std::mt19937 rng(7u);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int cube_hits = 0, skull_hits = 0;
  for (int i = 0; i < 200; ++i) {
    const Vector3d tip(0.04 * u(rng), 0.04 * u(rng), 0.12 + 0.1 * u(rng));
    const Vector3d axis = (Vector3d(0.3 * u(rng), 0.3 * u(rng), -1.0)).normalized();
    const core::ToolState pose = Pose(tip, axis);
    const RefHit ref = BruteForceWorld(*world, pose);
    query.Reset();
    core::ContactInfo out;
    query.Update(pose, out);
    ASSERT_EQ(out.in_contact, ref.hit) << i;
    if (!ref.hit) continue;
    EXPECT_EQ(out.object_id, world->Object(ref.object).id);
    EXPECT_LT((out.entry_point_W - ref.point).norm(), 1e-6);
    (out.object_id == 7 ? cube_hits : skull_hits)++;
  }
  EXPECT_GT(cube_hits, 20);
  EXPECT_GT(skull_hits, 20);
}

// ---- the latch -------------------------------------------------------------------------------

/// The skull surface point under the tool axis through `above` along `axis`.
AxisHit SurfaceAlong(const Vector3d& above, const Vector3d& axis) {
  ContactQuery q(DefaultWorld());
  const auto hit = q.CastAxis(Pose(above, axis));
  EXPECT_TRUE(hit.has_value());
  return hit.value_or(AxisHit{});
}

TEST(ContactQuery, DepthGrowsLinearlyWhileDrillingThenReleases) {
  const Vector3d axis = Vector3d(0.2, -0.1, -1.0).normalized();  // oblique, from the top
  const AxisHit surface = SurfaceAlong(Vector3d(0.01, 0.02, 0.10), axis);
  ContactQuery query(DefaultWorld());
  core::ContactInfo out;
  // Approach from 5.5 mm above the surface in 1 mm steps, drill 5 cm.
  int first_contact = -1;
  for (int k = 0; k <= 56; ++k) {
    const double s = -0.0055 + 0.001 * k;  // tip position along the axis, 0 at the surface
    const ContactStatus status = query.Update(Pose(surface.point_W + s * axis, axis), out);
    if (s < 0.0) {
      EXPECT_EQ(status, ContactStatus::kFree) << k;
      EXPECT_FALSE(out.in_contact);
      continue;
    }
    if (first_contact < 0) {
      first_contact = k;
      EXPECT_EQ(status, ContactStatus::kContactStarted);
    } else {
      EXPECT_EQ(status, ContactStatus::kDrilling);
      EXPECT_FALSE(query.Diagnostics().axis_cast);  // no FCL query while latched
    }
    ASSERT_TRUE(out.in_contact);
    EXPECT_LT((out.entry_point_W - surface.point_W).norm(), 1e-9);
    EXPECT_NEAR(out.depth_m, s, 1e-12);
    EXPECT_LT((out.axis_W - axis).norm(), 1e-12);
    EXPECT_LT((out.normal_W - surface.normal_W).norm(), 1e-12);
  }
  EXPECT_EQ(first_contact, 6);
  EXPECT_TRUE(query.Latched());
  // Retract: still drilling at the entry, released just above it, free further out.
  EXPECT_EQ(query.Update(Pose(surface.point_W + 1e-6 * axis, axis), out), ContactStatus::kDrilling);
  EXPECT_EQ(query.Update(Pose(surface.point_W - 1e-4 * axis, axis), out), ContactStatus::kReleased);
  EXPECT_FALSE(out.in_contact);
  EXPECT_EQ(out.object_id, 0u);
  EXPECT_EQ(out.depth_m, 0.0);
  EXPECT_EQ(query.Update(Pose(surface.point_W - 1e-2 * axis, axis), out), ContactStatus::kFree);
  EXPECT_FALSE(query.Latched());
}

TEST(ContactQuery, ReleaseMarginHoldsTheLatchAgainstJitter) {
  const Vector3d axis = -Vector3d::UnitZ();
  const AxisHit surface = SurfaceAlong(Vector3d(0.0, 0.0, 0.10), axis);
  ContactQueryConfig c;
  c.release_margin_m = 0.5e-3;
  ContactQuery query(DefaultWorld(), c);
  core::ContactInfo out;
  EXPECT_EQ(query.Update(Pose(surface.point_W + 1e-3 * axis, axis), out),
            ContactStatus::kContactStarted);
  EXPECT_EQ(query.Update(Pose(surface.point_W - 0.4e-3 * axis, axis), out),
            ContactStatus::kDrilling);
  EXPECT_EQ(out.depth_m, 0.0);  // clamped while inside the margin
  EXPECT_EQ(query.Update(Pose(surface.point_W - 0.6e-3 * axis, axis), out),
            ContactStatus::kReleased);
}

TEST(ContactQuery, ResetForgetsTheLatch) {
  const Vector3d axis = -Vector3d::UnitZ();
  const AxisHit surface = SurfaceAlong(Vector3d(0.0, 0.0, 0.10), axis);
  ContactQuery query(DefaultWorld());
  core::ContactInfo out;
  query.Update(Pose(surface.point_W + 0.01 * axis, axis), out);
  ASSERT_TRUE(query.Latched());
  query.Reset();
  EXPECT_FALSE(query.Latched());
}

// ---- malformed poses -------------------------------------------------------------------------

TEST(ContactQuery, MalformedPosesAreFlaggedNeverCrash) {
  const Vector3d axis = -Vector3d::UnitZ();
  const AxisHit surface = SurfaceAlong(Vector3d(0.0, 0.0, 0.10), axis);
  ContactQuery query(DefaultWorld());
  core::ContactInfo out;
  const core::ToolState drilling = Pose(surface.point_W + 0.01 * axis, axis);
  ASSERT_EQ(query.Update(drilling, out), ContactStatus::kContactStarted);

  std::vector<core::ToolState> bad;
  for (double v : {kNaN, kInf, -kInf, 1e9}) {
    core::ToolState t = drilling;
    t.p_W.y() = v;
    bad.push_back(t);
  }
  for (const Eigen::Vector4d& q :
       {Eigen::Vector4d(kNaN, 0, 0, 1), Eigen::Vector4d(0, 0, 0, 0), Eigen::Vector4d(0, 0, 0, 1.1),
        Eigen::Vector4d(kInf, 0, 0, 0), Eigen::Vector4d(0.5, 0.5, 0.5, 0.4)}) {
    core::ToolState t = drilling;
    t.q_WT.coeffs() = q;
    bad.push_back(t);
  }
  for (const auto& t : bad) {
    EXPECT_FALSE(IsValidPose(t, query.Config()));
    EXPECT_EQ(query.Update(t, out), ContactStatus::kInvalidPose);
    EXPECT_FALSE(out.in_contact);
    EXPECT_EQ(out.object_id, 0u);
    EXPECT_TRUE(out.entry_point_W.allFinite() && out.normal_W.allFinite() &&
                out.axis_W.allFinite() && std::isfinite(out.depth_m));
    EXPECT_FALSE(query.CastAxis(t).has_value());
    EXPECT_EQ(query.ToolBodyContact(t), 0u);
  }
  // The latch survives the bad samples: drilling resumes at the same entry point.
  EXPECT_EQ(query.Update(drilling, out), ContactStatus::kDrilling);
  EXPECT_LT((out.entry_point_W - surface.point_W).norm(), 1e-9);
  EXPECT_NEAR(out.depth_m, 0.01, 1e-12);
}

TEST(ContactQuery, NearlyUnitQuaternionIsNormalised) {
  const Vector3d axis = -Vector3d::UnitZ();
  const AxisHit surface = SurfaceAlong(Vector3d(0.0, 0.0, 0.10), axis);
  core::ToolState t = Pose(surface.point_W + 0.01 * axis, axis);
  t.q_WT.coeffs() *= 1.0 + 1e-4;  // within the default 1e-3 tolerance
  ContactQuery query(DefaultWorld());
  core::ContactInfo out;
  EXPECT_EQ(query.Update(t, out), ContactStatus::kContactStarted);
  EXPECT_NEAR(out.depth_m, 0.01, 1e-9);
  EXPECT_NEAR(out.axis_W.norm(), 1.0, 1e-12);
}

// ---- tool body -------------------------------------------------------------------------------

TEST(ContactQuery, ToolBodyContactWithoutAxisContact) {
  // The drill lies flat above the skull top (z_T = +x_W, x_T = −z_W): the bit passes above the
  // curved top, the 5.74 cm wide handle dips into it.
  const AxisHit top = SurfaceAlong(Vector3d(0.0, 0.0, 0.10), -Vector3d::UnitZ());
  const core::ToolState lying =
      Pose(Vector3d(0.185, 0.0, top.point_W.z() + 0.02), Vector3d::UnitX());
  ContactQueryConfig c;
  c.check_tool_body = true;
  ContactQuery query(DefaultWorld(), c);
  core::ContactInfo out;
  EXPECT_EQ(query.Update(lying, out), ContactStatus::kFree);
  EXPECT_FALSE(out.in_contact);
  EXPECT_TRUE(query.Diagnostics().tool_body_checked);
  EXPECT_TRUE(query.Diagnostics().tool_body_contact);
  EXPECT_EQ(query.Diagnostics().tool_body_object_id, 1u);
  EXPECT_EQ(query.ToolBodyContact(lying), 1u);
  const core::ToolState far = Pose(Vector3d(0.0, 0.0, 0.8), -Vector3d::UnitZ());
  EXPECT_EQ(query.ToolBodyContact(far), 0u);
  EXPECT_EQ(query.Update(far, out), ContactStatus::kFree);
  EXPECT_FALSE(query.Diagnostics().tool_body_contact);
}

// ---- thread-safety of the shared world --------------------------------------------------------

TEST(ContactQuery, UsersOnTwoThreadsShareOneWorld) {
  const auto world = DefaultWorld();
  const auto poses = RandomPosesNearSkull(300, 99u);
  auto run = [&](std::vector<core::ContactInfo>& results) {
    ContactQuery q(world);
    for (const auto& p : poses) {
      core::ContactInfo out;
      q.Update(p, out);  // keeps its latch: a realistic sequence of contact states
      results.push_back(out);
    }
  };
  std::vector<core::ContactInfo> sequential, a, b;
  run(sequential);
  std::thread ta([&] { run(a); });
  std::thread tb([&] { run(b); });
  ta.join();
  tb.join();
  ASSERT_EQ(a.size(), sequential.size());
  ASSERT_EQ(b.size(), sequential.size());
  for (std::size_t i = 0; i < sequential.size(); ++i) {
    for (const auto* r : {&a[i], &b[i]}) {
      EXPECT_EQ(r->in_contact, sequential[i].in_contact);
      EXPECT_EQ(r->entry_point_W, sequential[i].entry_point_W);
      EXPECT_EQ(r->depth_m, sequential[i].depth_m);
    }
  }
}

}  // namespace
}  // namespace hvt::collision
