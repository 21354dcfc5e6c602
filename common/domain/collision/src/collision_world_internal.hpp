#pragma once
/// INTERNAL to hvt_collision: the FCL side of CollisionWorld. Never include from outside src/.

#include <fcl/common/types.h>
#include <fcl/geometry/collision_geometry.h>

#include <memory>
#include <vector>

#include "hvt/collision/collision_world.hpp"

namespace hvt::collision::internal {

struct ObjectData {
  SceneObjectInfo info;
  TriangleMesh mesh;                             ///< in O, for the exact tests
  std::shared_ptr<fcl::CollisionGeometryd> bvh;  ///< BVHModel<BV> of mesh, in O
  fcl::Transform3d X_WO = fcl::Transform3d::Identity();
  fcl::Transform3d X_OW = fcl::Transform3d::Identity();
};

struct WorldData {
  BoundingVolume bounding_volume = BoundingVolume::kOBBRSS;
  std::vector<ObjectData> objects;
  TriangleMesh tool_mesh;
  std::shared_ptr<fcl::CollisionGeometryd> tool_bvh;  ///< in T
  /// A 0.1 mm wide, two-triangle sliver in T whose centre line is the cast segment (slightly
  /// longer at both ends): every triangle the segment crosses also intersects the sliver, so
  /// FCL's mesh–mesh collide returns a superset of the triangles the segment can hit.
  std::shared_ptr<fcl::CollisionGeometryd> axis_sliver_bvh;
  Eigen::Vector3d p_TTip = Eigen::Vector3d::Zero();
  double cast_length_m = 0.0;
};

}  // namespace hvt::collision::internal
