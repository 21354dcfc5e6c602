#include "hvt/collision/collision_world.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/bv/OBB.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/math/bv/RSS.h>

#include <cmath>
#include <set>
#include <sstream>
#include <utility>

#include "collision_world_internal.hpp"
#include "hvt/collision/generated_meshes.hpp"
#include "hvt/core/error.hpp"

namespace hvt::collision {

const char* BoundingVolumeName(BoundingVolume bv) noexcept {
  switch (bv) {
    case BoundingVolume::kOBBRSS:
      return "obbrss";
    case BoundingVolume::kRSS:
      return "rss";
    case BoundingVolume::kOBB:
      return "obb";
  }
  return "unknown";
}

BoundingVolume ParseBoundingVolume(const std::string& name) {
  for (BoundingVolume bv : {BoundingVolume::kOBBRSS, BoundingVolume::kRSS, BoundingVolume::kOBB}) {
    if (name == BoundingVolumeName(bv)) return bv;
  }
  throw core::InputError("bounding volume '" + name + "': accepted values are obbrss, rss, obb");
}

namespace {

void CheckMesh(const TriangleMesh& mesh, const std::string& what) {
  if (mesh.triangles.empty()) throw core::InputError(what + ": mesh has no triangles");
  const int n = static_cast<int>(mesh.vertices_m.size());
  for (std::size_t i = 0; i < mesh.vertices_m.size(); ++i) {
    if (!mesh.vertices_m[i].allFinite()) {
      throw core::InputError(what + ": vertex " + std::to_string(i) + " is not finite");
    }
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    if ((tri.array() < 0).any() || (tri.array() >= n).any()) {
      throw core::InputError(what + ": triangle " + std::to_string(t) +
                             " has a vertex index outside [0, " + std::to_string(n) + ")");
    }
  }
}

template <typename BV>
std::shared_ptr<fcl::CollisionGeometryd> BuildBvhT(const TriangleMesh& mesh) {
  auto model = std::make_shared<fcl::BVHModel<BV>>();
  std::vector<fcl::Vector3d> points(mesh.vertices_m.begin(), mesh.vertices_m.end());
  std::vector<fcl::Triangle> tris;
  tris.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    tris.emplace_back(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                      static_cast<std::size_t>(t[2]));
  }
  HVT_DEMAND(model->beginModel(static_cast<int>(tris.size()), static_cast<int>(points.size())) ==
                 fcl::BVH_OK,
             "fcl beginModel");
  HVT_DEMAND(model->addSubModel(points, tris) == fcl::BVH_OK, "fcl addSubModel");
  HVT_DEMAND(model->endModel() == fcl::BVH_OK, "fcl endModel");
  model->computeLocalAABB();
  return model;
}

std::shared_ptr<fcl::CollisionGeometryd> BuildBvh(const TriangleMesh& mesh, BoundingVolume bv) {
  switch (bv) {
    case BoundingVolume::kRSS:
      return BuildBvhT<fcl::RSSd>(mesh);
    case BoundingVolume::kOBB:
      return BuildBvhT<fcl::OBBd>(mesh);
    case BoundingVolume::kOBBRSS:
      break;
  }
  return BuildBvhT<fcl::OBBRSSd>(mesh);
}

bool IsRigid(const Eigen::Isometry3d& X) {
  if (!X.matrix().allFinite()) return false;
  const Eigen::Matrix3d R = X.linear();
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9 &&
         R.determinant() > 0.0 && X.matrix().row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1));
}

/// The cast segment's sliver in T (see internal::WorldData::axis_sliver_bvh).
TriangleMesh AxisSliver(const Eigen::Vector3d& p_TTip, double length) {
  constexpr double kHalfWidth = 5e-5;       // 0.1 mm wide: cheap to traverse, far above round-off
  const double ext = 1e-4 + 1e-3 * length;  // past both ends, so the ends are interior
  TriangleMesh m;
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ(), x = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d back = p_TTip - (length + ext) * z, front = p_TTip + ext * z;
  m.vertices_m = {back - kHalfWidth * x, back + kHalfWidth * x, front + kHalfWidth * x,
                  front - kHalfWidth * x};
  m.triangles = {Eigen::Vector3i(0, 1, 2), Eigen::Vector3i(0, 2, 3)};
  return m;
}

}  // namespace

CollisionWorld::CollisionWorld(std::unique_ptr<internal::WorldData> data)
    : data_(std::move(data)) {}

CollisionWorld::~CollisionWorld() = default;

std::shared_ptr<const CollisionWorld> CollisionWorld::Create(std::vector<SceneObject> objects,
                                                             ToolModel tool,
                                                             const CollisionWorldConfig& config) {
  if (objects.empty()) throw core::InputError("collision world: no scene object given");
  if (!(std::isfinite(tool.cast_length_m) && tool.cast_length_m > 0.0)) {
    std::ostringstream os;
    os << "collision world: tool cast_length_m must be finite and > 0, got " << tool.cast_length_m;
    throw core::InputError(os.str());
  }
  if (!tool.p_TTip_m.allFinite()) {
    throw core::InputError("collision world: tool p_TTip_m is not finite");
  }
  CheckMesh(tool.mesh, "collision world: tool");

  auto data = std::make_unique<internal::WorldData>();
  data->bounding_volume = config.bounding_volume;
  std::set<uint32_t> ids;
  for (auto& obj : objects) {
    const std::string what =
        "collision world: object " + std::to_string(obj.id) + " '" + obj.name + "'";
    if (obj.id == 0) throw core::InputError(what + ": id 0 is reserved for 'no object'");
    if (!ids.insert(obj.id).second) throw core::InputError(what + ": id used twice");
    if (!IsRigid(obj.X_WO)) throw core::InputError(what + ": X_WO is not a finite rigid transform");
    CheckMesh(obj.mesh, what);
    internal::ObjectData od;
    od.info.id = obj.id;
    od.info.name = obj.name;
    od.info.num_triangles = obj.mesh.triangles.size();
    od.info.num_vertices = obj.mesh.vertices_m.size();
    od.info.X_WO = obj.X_WO;
    od.X_WO = obj.X_WO;
    od.X_OW = obj.X_WO.inverse(Eigen::Isometry);
    od.bvh = BuildBvh(obj.mesh, config.bounding_volume);
    od.mesh = std::move(obj.mesh);
    data->objects.push_back(std::move(od));
  }
  data->tool_bvh = BuildBvh(tool.mesh, config.bounding_volume);
  data->tool_mesh = std::move(tool.mesh);
  data->p_TTip = tool.p_TTip_m;
  data->cast_length_m = tool.cast_length_m;
  data->axis_sliver_bvh =
      BuildBvh(AxisSliver(tool.p_TTip_m, tool.cast_length_m), config.bounding_volume);
  return std::shared_ptr<const CollisionWorld>(new CollisionWorld(std::move(data)));
}

std::shared_ptr<const CollisionWorld> CollisionWorld::CreateDefault(
    const CollisionWorldConfig& config) {
  std::vector<SceneObject> objects(1);
  objects[0].id = 1;
  objects[0].name = "skull";
  objects[0].mesh = MakeSkullMesh();
  ToolModel tool;
  const DrillMeshConfig drill;
  tool.mesh = MakeDrillMesh(drill);
  tool.cast_length_m = drill.bit_exposed_m;
  return Create(std::move(objects), std::move(tool), config);
}

std::size_t CollisionWorld::NumObjects() const noexcept { return data_->objects.size(); }

const SceneObjectInfo& CollisionWorld::Object(std::size_t index) const {
  HVT_DEMAND(index < data_->objects.size(), "object index out of range");
  return data_->objects[index].info;
}

const TriangleMesh& CollisionWorld::ObjectMesh(std::size_t index) const {
  HVT_DEMAND(index < data_->objects.size(), "object index out of range");
  return data_->objects[index].mesh;
}

const TriangleMesh& CollisionWorld::ToolMesh() const noexcept { return data_->tool_mesh; }
const Eigen::Vector3d& CollisionWorld::ToolTip_T() const noexcept { return data_->p_TTip; }
double CollisionWorld::CastLength() const noexcept { return data_->cast_length_m; }
BoundingVolume CollisionWorld::GetBoundingVolume() const noexcept { return data_->bounding_volume; }

}  // namespace hvt::collision
