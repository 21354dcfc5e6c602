#include "hvt/collision/contact_query.hpp"

#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_request.h>
#include <fcl/narrowphase/collision_result.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "collision_world_internal.hpp"
#include "hvt/collision/ray_triangle.hpp"
#include "hvt/core/clock.hpp"
#include "hvt/core/error.hpp"

namespace hvt::collision {

const char* ContactStatusName(ContactStatus status) noexcept {
  switch (status) {
    case ContactStatus::kFree:
      return "free";
    case ContactStatus::kContactStarted:
      return "contact_started";
    case ContactStatus::kDrilling:
      return "drilling";
    case ContactStatus::kReleased:
      return "released";
    case ContactStatus::kInvalidPose:
      return "invalid_pose";
  }
  return "unknown";
}

bool IsValidPose(const core::ToolState& tool, const ContactQueryConfig& config) noexcept {
  // Written so that NaN fails every comparison.
  if (!(tool.p_W.cwiseAbs().maxCoeff() <= config.max_abs_position_m)) return false;
  if (!tool.p_W.allFinite()) return false;
  const double norm = tool.q_WT.coeffs().norm();
  return std::abs(norm - 1.0) <= config.quaternion_norm_tolerance;
}

struct ContactQuery::State {
  std::shared_ptr<const CollisionWorld> world;
  const internal::WorldData* data = nullptr;
  ContactQueryConfig config;

  // FCL request/result objects, reused every update. clear() keeps the contact vector's
  // capacity, which the constructor grows to max_candidates once.
  fcl::CollisionRequestd axis_request;
  fcl::CollisionResultd axis_result;
  fcl::CollisionRequestd body_request;
  fcl::CollisionResultd body_result;

  QueryDiagnostics diag;

  // The latch (per user).
  bool latched = false;
  uint32_t object_id = 0;
  Eigen::Vector3d entry_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d axis_W = Eigen::Vector3d::UnitZ();

  int64_t Now() const noexcept { return config.record_phase_times ? core::MonotonicNs() : 0; }

  /// The pose as an isometry; @pre IsValidPose.
  static Eigen::Isometry3d PoseOf(const core::ToolState& tool) noexcept {
    Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
    X_WT.linear() = tool.q_WT.normalized().toRotationMatrix();
    X_WT.translation() = tool.p_W;
    return X_WT;
  }

  /// FCL candidates + exact eq. 2.2–2.4 tests over every object; the smallest ρ wins
  /// (ties: lower object index, then lower triangle index).
  bool Cast(const Eigen::Isometry3d& X_WT, AxisHit& hit) noexcept {
    diag.axis_cast = true;
    const Eigen::Vector3d tip_W = X_WT * data->p_TTip;
    const Eigen::Vector3d axis_W_now = X_WT.linear().col(2);
    const Eigen::Vector3d start_W = tip_W - data->cast_length_m * axis_W_now;
    double best_rho = std::numeric_limits<double>::infinity();
    std::size_t best_obj = 0;
    int best_tri = -1;
    for (std::size_t oi = 0; oi < data->objects.size(); ++oi) {
      const internal::ObjectData& obj = data->objects[oi];
      const int64_t t0 = Now();
      axis_result.clear();
      fcl::collide(data->axis_sliver_bvh.get(), X_WT, obj.bvh.get(), obj.X_WO, axis_request,
                   axis_result);
      const int64_t t1 = Now();
      const std::size_t n = axis_result.numContacts();
      if (n >= config.max_candidates) diag.candidates_truncated = true;
      diag.candidates += static_cast<uint32_t>(n);
      // Exact tests in O, where the mesh lives.
      const Eigen::Vector3d start_O = obj.X_OW * start_W;
      const Eigen::Vector3d end_O = obj.X_OW * tip_W;
      for (std::size_t i = 0; i < n; ++i) {
        const auto& contact = axis_result.getContact(i);
        const int tri = static_cast<int>(contact.b2);
        const Eigen::Vector3i& t = obj.mesh.triangles[static_cast<std::size_t>(tri)];
        SegmentTriangleHit h;
        if (!IntersectSegmentTriangle(start_O, end_O, obj.mesh.vertices_m[t[0]],
                                      obj.mesh.vertices_m[t[1]], obj.mesh.vertices_m[t[2]], h)) {
          continue;
        }
        if (h.rho < best_rho || (h.rho == best_rho && oi == best_obj && tri < best_tri)) {
          best_rho = h.rho;
          best_obj = oi;
          best_tri = tri;
        }
      }
      const int64_t t2 = Now();
      diag.broadphase_ns += t1 - t0;
      diag.ray_ns += t2 - t1;
    }
    if (best_tri < 0) return false;
    const internal::ObjectData& obj = data->objects[best_obj];
    const Eigen::Vector3i& t = obj.mesh.triangles[static_cast<std::size_t>(best_tri)];
    const Eigen::Vector3d& p0 = obj.mesh.vertices_m[t[0]];
    const Eigen::Vector3d n_O =
        (obj.mesh.vertices_m[t[1]] - p0).cross(obj.mesh.vertices_m[t[2]] - p0);
    Eigen::Vector3d n_W = (obj.X_WO.linear() * n_O).normalized();
    if (n_W.dot(axis_W_now) > 0.0) n_W = -n_W;  // face the incoming tool
    hit.object_id = obj.info.id;
    hit.object_index = best_obj;
    hit.triangle = best_tri;
    hit.distance_from_start_m = best_rho * data->cast_length_m;
    hit.point_W = start_W + best_rho * (tip_W - start_W);
    hit.normal_W = n_W;
    return true;
  }

  uint32_t Body(const Eigen::Isometry3d& X_WT) noexcept {
    diag.tool_body_checked = true;
    const int64_t t0 = Now();
    uint32_t found = 0;
    for (const auto& obj : data->objects) {
      body_result.clear();
      if (fcl::collide(data->tool_bvh.get(), X_WT, obj.bvh.get(), obj.X_WO, body_request,
                       body_result) > 0) {
        found = obj.info.id;
        break;
      }
    }
    diag.tool_body_ns += Now() - t0;
    diag.tool_body_contact = found != 0;
    diag.tool_body_object_id = found;
    return found;
  }
};

namespace {

void WriteFree(const Eigen::Vector3d& axis_W, core::ContactInfo& out) noexcept {
  out.in_contact = false;
  out.object_id = 0;
  out.entry_point_W.setZero();
  out.normal_W = Eigen::Vector3d::UnitZ();
  out.axis_W = axis_W;
  out.depth_m = 0.0;
}

}  // namespace

ContactQuery::ContactQuery(std::shared_ptr<const CollisionWorld> world,
                           const ContactQueryConfig& config)
    : s_(std::make_unique<State>()) {
  if (!world) throw core::InputError("contact query: no collision world given");
  if (config.max_candidates == 0) {
    throw core::InputError("contact query: max_candidates must be >= 1");
  }
  if (!(config.quaternion_norm_tolerance > 0.0 && config.max_abs_position_m > 0.0)) {
    throw core::InputError(
        "contact query: quaternion_norm_tolerance and max_abs_position_m must be > 0");
  }
  if (!(std::isfinite(config.release_margin_m) && config.release_margin_m >= 0.0)) {
    throw core::InputError("contact query: release_margin_m must be finite and >= 0");
  }
  s_->world = std::move(world);
  s_->data = &s_->world->Data();
  s_->config = config;
  // Candidate ids only (Contact::b2); contact points are not needed, the exact test finds them.
  s_->axis_request.num_max_contacts = config.max_candidates;
  s_->axis_request.enable_contact = false;
  s_->body_request.num_max_contacts = 1;
  s_->body_request.enable_contact = false;
  // Grow the contact vectors once; CollisionResult::clear() keeps the capacity.
  for (std::size_t i = 0; i < config.max_candidates; ++i) s_->axis_result.addContact({});
  s_->axis_result.clear();
  for (int i = 0; i < 2; ++i) s_->body_result.addContact({});
  s_->body_result.clear();
}

ContactQuery::~ContactQuery() = default;
ContactQuery::ContactQuery(ContactQuery&&) noexcept = default;
ContactQuery& ContactQuery::operator=(ContactQuery&&) noexcept = default;

ContactStatus ContactQuery::Update(const core::ToolState& tool, core::ContactInfo& out) noexcept {
  State& s = *s_;
  s.diag = QueryDiagnostics{};
  if (!IsValidPose(tool, s.config)) {
    WriteFree(Eigen::Vector3d::UnitZ(), out);
    s.diag.status = ContactStatus::kInvalidPose;
    return s.diag.status;
  }
  const Eigen::Isometry3d X_WT = State::PoseOf(tool);
  const Eigen::Vector3d tip_W = X_WT * s.data->p_TTip;
  const Eigen::Vector3d axis_now = X_WT.linear().col(2);

  bool released = false;
  if (s.latched) {
    const double depth = (tip_W - s.entry_W).dot(s.axis_W);
    if (depth >= -s.config.release_margin_m) {
      out.in_contact = true;
      out.object_id = s.object_id;
      out.entry_point_W = s.entry_W;
      out.normal_W = s.normal_W;
      out.axis_W = s.axis_W;
      out.depth_m = std::max(0.0, depth);
      s.diag.status = ContactStatus::kDrilling;
      return s.diag.status;
    }
    s.latched = false;  // the tip is above the entry: release, and look again
    released = true;
  }

  AxisHit hit;
  if (s.Cast(X_WT, hit)) {
    s.latched = true;
    s.object_id = hit.object_id;
    s.entry_W = hit.point_W;
    s.normal_W = hit.normal_W;
    s.axis_W = axis_now;
    out.in_contact = true;
    out.object_id = hit.object_id;
    out.entry_point_W = hit.point_W;
    out.normal_W = hit.normal_W;
    out.axis_W = axis_now;
    out.depth_m = std::max(0.0, (tip_W - hit.point_W).dot(axis_now));  // = (1 − ρ)·L
    s.diag.status = ContactStatus::kContactStarted;
    return s.diag.status;
  }
  WriteFree(axis_now, out);
  if (s.config.check_tool_body) s.Body(X_WT);
  s.diag.status = released ? ContactStatus::kReleased : ContactStatus::kFree;
  return s.diag.status;
}

std::optional<AxisHit> ContactQuery::CastAxis(const core::ToolState& tool) noexcept {
  s_->diag = QueryDiagnostics{};
  if (!IsValidPose(tool, s_->config)) {
    s_->diag.status = ContactStatus::kInvalidPose;
    return std::nullopt;
  }
  AxisHit hit;
  if (s_->Cast(State::PoseOf(tool), hit)) return hit;
  return std::nullopt;
}

std::uint32_t ContactQuery::ToolBodyContact(const core::ToolState& tool) noexcept {
  s_->diag = QueryDiagnostics{};
  if (!IsValidPose(tool, s_->config)) {
    s_->diag.status = ContactStatus::kInvalidPose;
    return 0;
  }
  return s_->Body(State::PoseOf(tool));
}

void ContactQuery::Reset() noexcept {
  s_->latched = false;
  s_->object_id = 0;
  s_->diag = QueryDiagnostics{};
}

bool ContactQuery::Latched() const noexcept { return s_->latched; }
const QueryDiagnostics& ContactQuery::Diagnostics() const noexcept { return s_->diag; }
const ContactQueryConfig& ContactQuery::Config() const noexcept { return s_->config; }
const std::shared_ptr<const CollisionWorld>& ContactQuery::World() const noexcept {
  return s_->world;
}

}  // namespace hvt::collision
