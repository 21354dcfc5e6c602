#pragma once
/// The immutable collision model (MuJoCo mjModel / Pinocchio GeometryModel style): every scene
/// object's mesh and FCL bounding-volume hierarchy, and the tool's, built once by Create() and
/// then only read. One CollisionWorld is shared (std::shared_ptr<const CollisionWorld>) by the
/// ContactQuery objects of all users; every member function is const and thread-safe.
/// FCL stays behind the pImpl: no FCL header is included here.
///
/// Frames: W world (the virtual scene); O a scene object's frame (its mesh coordinates), placed
/// by X_WO; T the tool frame, posed by core::ToolState (p_W, q_WT). T's z axis is the drill
/// axis, pointing from the handle towards the tip (the feed direction).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hvt/collision/triangle_mesh.hpp"

namespace hvt::collision {

/// One rigid scene object (e.g. the skull).
struct SceneObject {
  uint32_t id = 0;    ///< reported in core::ContactInfo::object_id; unique, not 0
  std::string name;   ///< for logs and viewers, e.g. "skull"
  TriangleMesh mesh;  ///< in the object frame O [m]
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();  ///< pose of O in W
};

/// The tool (drill): its mesh and the part of its axis that can enter material.
struct ToolModel {
  TriangleMesh mesh;  ///< in the tool frame T [m]
  /// The drill tip in T [m]. The generated drill has its tip at the origin.
  Eigen::Vector3d p_TTip_m = Eigen::Vector3d::Zero();
  /// Length of the axis segment cast for contact: from p_TTip − cast_length_m·z_T to p_TTip,
  /// normally the exposed bit (the generated drill: 0.12 m). Must be > 0.
  double cast_length_m = 0.12;
};

/// Bounding volume type of the FCL hierarchies. OBBRSS is the default; OBB measured as fast.
/// kRSS is for the benchmark comparison only — do not use it: FCL 0.7 has no oriented
/// mesh-mesh path for RSS, so every collide copies and transforms both models (≈1000× slower,
/// allocates, and ASan reports an alloc/dealloc mismatch inside FCL's BVHModel copy). AABB and
/// kDOP take the same copying path and are not offered. Figures: README.md.
enum class BoundingVolume : uint8_t { kOBBRSS = 0, kRSS = 1, kOBB = 2 };

/// Name as used in configuration and benchmark output: "obbrss", "rss", "obb".
const char* BoundingVolumeName(BoundingVolume bv) noexcept;
/// Parses "obbrss" / "rss" / "obb". @throws core::InputError listing the accepted values.
BoundingVolume ParseBoundingVolume(const std::string& name);

struct CollisionWorldConfig {
  BoundingVolume bounding_volume = BoundingVolume::kOBBRSS;
};

/// Read-only facts about one scene object.
struct SceneObjectInfo {
  uint32_t id = 0;
  std::string name;
  std::size_t num_triangles = 0;
  std::size_t num_vertices = 0;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
};

namespace internal {
struct WorldData;  // FCL models; defined in src/collision_world_internal.hpp
}

class CollisionWorld {
 public:
  /// Builds the BVHs of every object and of the tool (allocates; ~0.1 s for the Table 2.3
  /// meshes). Not real-time.
  /// @throws core::InputError if there is no object, an id is 0 or repeated, a mesh is empty,
  ///   has an index out of range or a non-finite vertex, X_WO is not a finite rigid transform,
  ///   the tool's cast length is not finite and > 0, or p_TTip is not finite.
  static std::shared_ptr<const CollisionWorld> Create(std::vector<SceneObject> objects,
                                                      ToolModel tool,
                                                      const CollisionWorldConfig& config = {});

  /// The default bone-drilling world: MakeSkullMesh() as object id 1 "skull" at X_WO = I
  /// (centred on the world origin) and MakeDrillMesh() as the tool.
  static std::shared_ptr<const CollisionWorld> CreateDefault(
      const CollisionWorldConfig& config = {});

  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  std::size_t NumObjects() const noexcept;
  /// @pre index < NumObjects().
  const SceneObjectInfo& Object(std::size_t index) const;
  /// The object's mesh in O, as given to Create (for viewers and reference computations).
  const TriangleMesh& ObjectMesh(std::size_t index) const;
  const TriangleMesh& ToolMesh() const noexcept;
  const Eigen::Vector3d& ToolTip_T() const noexcept;
  double CastLength() const noexcept;
  BoundingVolume GetBoundingVolume() const noexcept;

  /// Implementation access for ContactQuery (internal; not part of the API).
  const internal::WorldData& Data() const noexcept { return *data_; }

 private:
  explicit CollisionWorld(std::unique_ptr<internal::WorldData> data);
  std::unique_ptr<internal::WorldData> data_;
};

}  // namespace hvt::collision
