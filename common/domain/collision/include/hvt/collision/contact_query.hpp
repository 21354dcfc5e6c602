#pragma once
/// Per-user contact computation (MuJoCo mjData / Pinocchio GeometryData style): everything one
/// user's tool needs that changes — the latched entry point, FCL request/result objects and
/// candidate scratch — preallocated at construction, over a shared read-only CollisionWorld.
///
/// Contact model (thesis §2.2 shaped proxy, §2.4 bone drilling). The drill axis segment
///   S = [tip − L·z, tip],  tip = X_WT·p_TTip,  z = R_WT·z_T (feed direction),  L = cast length
/// is cast against the scene: FCL's BVH finds candidate triangles (collide of a 0.1 mm wide
/// sliver along S against each object), then the exact segment–triangle test of eq. 2.2–2.4
/// (IntersectSegmentTriangle) gives the first crossing from the back of the bit towards the
/// tip. Mesh–mesh distance is never used.
///   - Free → contact: the first crossing is latched as the entry point, with its face normal
///     (turned to face the incoming tool: normal·axis < 0), the axis and the object id.
///   - Drilling: depth = (tip − entry)·axis_entry ≥ 0 (the axis latched at entry: the drilling
///     scene blocks every other motion, thesis eq. 2.32). No FCL query runs while latched.
///   - Release: when the tip retracts above the entry (depth < −release_margin_m, default 0);
///     the same update then casts again, so a new contact can start at once.
///
/// Thread-safety: one ContactQuery per user, used by one thread at a time; any number of
/// ContactQuery objects may run concurrently on the same CollisionWorld.

#include <cstdint>
#include <memory>
#include <optional>

#include "hvt/collision/collision_world.hpp"
#include "hvt/core/types.hpp"

namespace hvt::collision {

struct ContactQueryConfig {
  /// Also collide the whole tool mesh with the scene while free (FCL boolean collide, first
  /// contact only) and report it in QueryDiagnostics::tool_body_contact. It does not change
  /// ContactInfo: a handle or bit-side touch has no entry point or depth. Off by default: it
  /// costs more than the axis query (p99 24 µs vs 6 µs, README) and the drilling scene does not
  /// need it.
  bool check_tool_body = false;
  /// Candidate triangles kept from the FCL collide per object (FCL num_max_contacts). A straight
  /// 12 cm segment crosses a skull-like surface a few times with ~2–8 candidates each; when
  /// the limit is hit QueryDiagnostics::candidates_truncated is set. Must be ≥ 1.
  std::size_t max_candidates = 64;
  /// A quaternion whose norm differs from 1 by more than this is an invalid pose; within it
  /// the quaternion is normalised.
  double quaternion_norm_tolerance = 1e-3;
  /// A position with any |coordinate| above this is an invalid pose [m].
  double max_abs_position_m = 100.0;
  /// Release the latch only when the tip is more than this above the entry point (depth <
  /// −release_margin_m), so that sensor jitter at the surface does not toggle the contact [m].
  /// 0 = release as soon as the tip is above the entry. Must be ≥ 0.
  double release_margin_m = 0.0;
  /// Measure the FCL and the exact-test phases with the monotonic clock into
  /// QueryDiagnostics (adds ~4 clock reads per update). For benchmarks.
  bool record_phase_times = false;
};

/// What one Update did.
enum class ContactStatus : uint8_t {
  kFree = 0,            ///< no contact
  kContactStarted = 1,  ///< entry point latched in this update
  kDrilling = 2,        ///< latched, depth updated
  kReleased = 3,        ///< the tip retracted above the entry; no contact now
  kInvalidPose = 4,     ///< NaN/inf/out-of-range position or non-unit quaternion: out says
                        ///< no contact; the latch (if any) is kept for the next valid pose
};

/// "free", "contact_started", "drilling", "released", "invalid_pose".
const char* ContactStatusName(ContactStatus status) noexcept;

/// The first crossing of the tool axis segment with the scene.
struct AxisHit {
  uint32_t object_id = 0;
  std::size_t object_index = 0;
  int triangle = -1;                                    ///< index in the object's mesh
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();    ///< [m]
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();  ///< unit, normal_W·axis < 0
  double distance_from_start_m = 0.0;  ///< from the segment start (tip − L·axis) [m]
};

/// Details of the last Update / CastAxis, for diagnostics and benchmarks.
struct QueryDiagnostics {
  ContactStatus status = ContactStatus::kFree;
  bool axis_cast = false;        ///< the FCL + exact axis query ran
  std::uint32_t candidates = 0;  ///< candidate triangles tested exactly (all objects)
  bool candidates_truncated = false;
  bool tool_body_checked = false;
  bool tool_body_contact = false;
  std::uint32_t tool_body_object_id = 0;
  int64_t broadphase_ns = 0;  ///< FCL collide of the axis sliver (record_phase_times)
  int64_t ray_ns = 0;         ///< exact segment–triangle tests (record_phase_times)
  int64_t tool_body_ns = 0;   ///< FCL collide of the tool mesh (record_phase_times)
};

class ContactQuery {
 public:
  /// Preallocates the FCL request/result objects and scratch (allocates; not real-time).
  /// @throws core::InputError if world is null, config.max_candidates is 0, the pose limits
  ///   are not > 0 or release_margin_m is not finite and ≥ 0.
  explicit ContactQuery(std::shared_ptr<const CollisionWorld> world,
                        const ContactQueryConfig& config = {});
  ~ContactQuery();
  ContactQuery(ContactQuery&&) noexcept;
  ContactQuery& operator=(ContactQuery&&) noexcept;
  ContactQuery(const ContactQuery&) = delete;
  ContactQuery& operator=(const ContactQuery&) = delete;

  /// One new tool pose (tool.p_W, tool.q_WT; velocities and forces are not used) → contact.
  /// Writes in_contact, object_id, entry_point_W, normal_W, axis_W and depth_m of `out`;
  /// leaves pose_sequence and pose_send_time_ns to the caller. When not in contact: object 0,
  /// entry (0,0,0), normal +z, axis = the current drill axis (or +z for an invalid pose),
  /// depth 0. Never throws; does not allocate in steady state (see README for FCL's part).
  ContactStatus Update(const core::ToolState& tool, core::ContactInfo& out) noexcept;

  /// The first crossing of the axis segment at this pose, ignoring and not touching the latch
  /// (for viewers, tests, benchmarks). nullopt when there is none or the pose is invalid.
  std::optional<AxisHit> CastAxis(const core::ToolState& tool) noexcept;

  /// FCL boolean collide of the whole tool mesh against every object at this pose; returns
  /// the id of the first object found in contact, 0 for none or an invalid pose.
  std::uint32_t ToolBodyContact(const core::ToolState& tool) noexcept;

  /// Forgets the latched entry point (e.g. at trial start). Real-time safe.
  void Reset() noexcept;
  bool Latched() const noexcept;
  const QueryDiagnostics& Diagnostics() const noexcept;
  const ContactQueryConfig& Config() const noexcept;
  const std::shared_ptr<const CollisionWorld>& World() const noexcept;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

/// True when tool.p_W is finite with every |coordinate| ≤ config.max_abs_position_m and
/// |‖tool.q_WT‖ − 1| ≤ config.quaternion_norm_tolerance (which excludes NaN/inf). noexcept.
bool IsValidPose(const core::ToolState& tool, const ContactQueryConfig& config) noexcept;

}  // namespace hvt::collision
