#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "fuzz_entries.hpp"
#include "hvt/collision/collision_world.hpp"
#include "hvt/collision/contact_query.hpp"
#include "hvt/collision/generated_meshes.hpp"
#include "hvt/core/error.hpp"
#include "hvt/core/messages.hpp"
#include "hvt/haptics/haptic_loop.hpp"
#include "hvt/haptics/peer_validation.hpp"
#include "hvt/scenes/factory.hpp"
#include "hvt/vr/pose_contact.hpp"
#include "scene_run.hpp"

namespace hvt::fuzz {
namespace {

// Reads fields from the fuzz bytes; past the end every read gives zeros.
class ByteReader {
 public:
  ByteReader(const uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  void Bytes(void* dst, std::size_t n) {
    auto* out = static_cast<uint8_t*>(dst);
    for (std::size_t i = 0; i < n; ++i) out[i] = pos_ < size_ ? data_[pos_++] : 0;
  }
  uint8_t U8() {
    uint8_t v;
    Bytes(&v, 1);
    return v;
  }
  template <typename T>
  T Raw() {
    T v;
    Bytes(&v, sizeof v);
    return v;
  }
  // Mostly plausible values, so that samples pass validation often enough to reach the
  // scenes, mixed with every kind of IEEE trouble.
  double Double() {
    static const double kSpecial[] = {std::numeric_limits<double>::quiet_NaN(),
                                      -std::numeric_limits<double>::quiet_NaN(),
                                      std::numeric_limits<double>::infinity(),
                                      -std::numeric_limits<double>::infinity(),
                                      std::numeric_limits<double>::max(),
                                      -std::numeric_limits<double>::max(),
                                      std::numeric_limits<double>::denorm_min(),
                                      -std::numeric_limits<double>::denorm_min(),
                                      std::numeric_limits<double>::min(),
                                      -0.0,
                                      1e300,
                                      -1e300,
                                      1e-300,
                                      0.6,
                                      -0.6,
                                      170.0,
                                      3.0,
                                      1.0};
    const uint8_t mode = U8();
    switch (mode % 8) {
      case 0:
        return kSpecial[U8() % (sizeof kSpecial / sizeof kSpecial[0])];
      case 1:
        return Raw<double>();
      case 2:
        return Raw<int16_t>() / 32768.0 * 0.01;
      case 3:
        return Raw<int16_t>() / 32768.0 * 0.5;
      case 4:
        return Raw<int16_t>() / 32768.0 * 200.0;
      case 5:
        return Raw<int16_t>() / 32768.0 * 1e6;
      case 6:
        return 0.0;
      default:
        return 1.0;
    }
  }
  void Vec(core::Vec3& v) {
    for (double& d : v) d = Double();
  }
  void Quat(core::Quat& q) {
    for (double& d : q) d = Double();
    // Half of the time a normalised one, as a sane sender publishes.
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if ((U8() & 1) && std::isfinite(n) && n > 1e-150) {
      for (double& d : q) d /= n;
    }
  }
  // CDR booleans are one octet; a DDS stack maps them to false / true.
  bool Bool() { return (U8() & 1) != 0; }

 private:
  const uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

core::HapticStateMsg ReadHapticState(ByteReader& r) {
  core::HapticStateMsg m;
  m.user_id = r.Raw<uint32_t>();
  r.Bytes(m.user_name.data(), m.user_name.size());  // not necessarily NUL-terminated
  m.role = static_cast<core::WireRole>(r.Raw<uint32_t>());
  m.device_mode = static_cast<core::WireDeviceMode>(r.Raw<uint32_t>());
  m.sequence_number = r.Raw<uint64_t>();
  m.send_time_ns = r.Raw<int64_t>();
  r.Vec(m.position);
  r.Quat(m.orientation);
  r.Vec(m.linear_velocity);
  r.Vec(m.angular_velocity);
  r.Vec(m.measured_force);
  r.Vec(m.measured_torque);
  r.Vec(m.commanded_force);
  m.passivity_energy = r.Double();
  m.scene_state = r.Raw<uint32_t>();
  m.peer_sequence = r.Raw<uint64_t>();
  m.padding_bytes = r.Raw<uint16_t>();
  m.progress = r.Double();
  m.indicator_force = r.Double();
  m.indicator_velocity = r.Double();
  m.indicator_acceleration = r.Double();
  m.force_indicator = r.U8();
  m.acoustic_cue = r.U8();
  m.end_position_warning = r.Bool();
  m.scene_events = r.Raw<uint32_t>();
  r.Vec(m.deflection);
  m.incarnation = r.Raw<uint64_t>();
  m.coupling_energy_in = r.Double();
  m.coupling_energy_out = r.Double();
  m.vendor = r.Raw<uint8_t>();
  m.strategy = r.Raw<uint8_t>();
  return m;
}

core::ContactMsg ReadContact(ByteReader& r) {
  core::ContactMsg c;
  c.user_id = r.Raw<uint32_t>();
  c.in_contact = r.Bool();
  c.object_id = r.Raw<uint32_t>();
  r.Vec(c.entry_point);
  r.Vec(c.normal);
  r.Vec(c.axis);
  c.depth = r.Double();
  c.pose_sequence = r.Raw<uint64_t>();
  c.pose_send_time_ns = r.Raw<int64_t>();
  c.send_time_ns = r.Raw<int64_t>();
  return c;
}

Eigen::Vector3d Get(const core::Vec3& a) { return {a[0], a[1], a[2]}; }

// The conversion HapticLoop::Tick applies to a received Contact.
core::ContactInfo ToContactInfo(const core::ContactMsg& c) {
  core::ContactInfo info;
  info.in_contact = c.in_contact;
  info.object_id = c.object_id;
  info.entry_point_W = Get(c.entry_point);
  info.normal_W = Get(c.normal);
  info.axis_W = Get(c.axis);
  info.depth_m = c.depth;
  info.pose_sequence = c.pose_sequence;
  info.pose_send_time_ns = c.pose_send_time_ns;
  return info;
}

bool Finite(const core::Vec3& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}
double Norm(const core::Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// Built once per process: every scene with its default config (two-user scenes as user 1 and
// as user 2), and a vr_server world (generated skull in front of the origin).
struct Fixtures {
  scenes::DeviceLimits scene_device;
  device::DeviceLimits device;
  std::vector<std::unique_ptr<scenes::Scene>> scenes;
  std::unique_ptr<collision::ContactQuery> query;

  Fixtures() {
    for (const auto& name : scenes::SceneNames()) {
      for (int user = 1; user <= (scenes::IsTwoUserScene(name) ? 2 : 1); ++user) {
        nlohmann::json config = scenes::DefaultSceneConfig(name);
        if (scenes::IsTwoUserScene(name)) config["user"] = user;
        scenes.push_back(scenes::MakeScene(name, config, scene_device, name));
      }
    }
    collision::SceneObject skull;
    skull.id = 1;
    skull.name = "skull";
    // vr_server's generated skull, coarser (about 2 k instead of 49 k triangles) so that the
    // fixture builds in well under a second with the sanitizers; the pose path is the same.
    collision::SkullMeshConfig coarse;
    coarse.segments = 40;
    coarse.bands = 24;
    coarse.strip_borders = 8;
    skull.mesh = collision::MakeSkullMesh(coarse);
    // As vr_server places it by default: the surface a few cm in front of the tip along +z.
    skull.X_WO.translation() = Eigen::Vector3d(0.0, 0.0, 0.02 - skull.mesh.Bounds().min().z());
    collision::ToolModel tool;
    tool.mesh = collision::MakeDrillMesh();
    std::vector<collision::SceneObject> objects;
    objects.push_back(std::move(skull));
    query = std::make_unique<collision::ContactQuery>(
        collision::CollisionWorld::Create(std::move(objects), std::move(tool)));
  }
};

Fixtures& Shared() {
  static Fixtures f;
  return f;
}

void CheckAccepted(const core::HapticStateMsg& m, const device::DeviceLimits& lim,
                   uint64_t last_sequence) {
  HVT_DEMAND(Finite(m.position) && Finite(m.linear_velocity) && Finite(m.angular_velocity) &&
                 Finite(m.measured_force) && Finite(m.measured_torque) && Finite(m.commanded_force),
             "non-finite HapticState accepted");
  HVT_DEMAND(
      Norm(m.measured_force) <= lim.max_force_N && Norm(m.commanded_force) <= lim.max_force_N,
      "force over the limit accepted");
  HVT_DEMAND(Norm(m.linear_velocity) <= 2.0 * lim.max_velocity_mps, "velocity accepted");
  for (double p : m.position) HVT_DEMAND(std::abs(p) <= lim.workspace_half_m, "workspace");
  const auto& q = m.orientation;
  HVT_DEMAND(
      std::abs(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) - 1.0) <= 1e-3,
      "non-unit quaternion accepted");
  HVT_DEMAND(last_sequence == 0 || m.sequence_number > last_sequence, "old sequence accepted");
}

void CheckPosePath(collision::ContactQuery& query, const core::HapticStateMsg& m) {
  core::ToolState tool;
  haptics::ToToolState(m, tool);
  const bool valid = collision::IsValidPose(tool, query.Config());
  core::ContactMsg out;
  std::memset(static_cast<void*>(&out), 0xA5, sizeof out);
  core::ContactMsg untouched;
  std::memcpy(static_cast<void*>(&untouched), &out, sizeof out);
  // Twice: the second update of a latched contact takes the drilling path.
  for (int i = 0; i < 2; ++i) {
    const collision::ContactStatus st = vr::AnswerPose(query, m, out);
    if (!valid) {
      HVT_DEMAND(st == collision::ContactStatus::kInvalidPose, "invalid pose answered");
      HVT_DEMAND(std::memcmp(&out, &untouched, sizeof out) == 0,
                 "the answer to an invalid pose was written");
      continue;
    }
    HVT_DEMAND(st != collision::ContactStatus::kInvalidPose, "valid pose refused");
    HVT_DEMAND(out.user_id == m.user_id && out.pose_sequence == m.sequence_number &&
                   out.pose_send_time_ns == m.send_time_ns,
               "answer does not name the pose");
    HVT_DEMAND(Finite(out.entry_point) && Finite(out.normal) && Finite(out.axis) &&
                   std::isfinite(out.depth) && out.depth >= 0.0,
               "non-finite or negative contact answered");
    HVT_DEMAND(std::abs(Norm(out.axis) - 1.0) < 1e-6 && std::abs(Norm(out.normal) - 1.0) < 1e-6,
               "contact axis or normal not unit");
    HVT_DEMAND(out.in_contact == (out.object_id != 0), "contact flag and object disagree");
  }
}

}  // namespace

int FuzzDdsSample(const uint8_t* data, std::size_t size) {
  Fixtures& fx = Shared();
  ByteReader r(data, size);
  const core::HapticStateMsg m = ReadHapticState(r);
  const core::ContactMsg c = ReadContact(r);
  const uint64_t last_sequence = r.U8() & 1 ? r.Raw<uint64_t>() : 0;

  fx.query->Reset();
  CheckPosePath(*fx.query, m);

  const haptics::Rejection rej = haptics::ValidateHapticState(m, fx.device, last_sequence);
  HVT_DEMAND(rej < haptics::Rejection::kCount, "rejection out of range");
  HVT_DEMAND(haptics::RejectionName(rej)[0] != '?', "rejection without a name");
  // The haptic loop drops a Contact that fails IsValidContact; the scene keeps the last one.
  const bool contact_ok = haptics::IsValidContact(c);
  if (contact_ok) {
    HVT_DEMAND(Finite(c.entry_point) && Finite(c.normal) && Finite(c.axis) &&
                   std::isfinite(c.depth) && c.depth >= 0.0,
               "non-finite or negative Contact accepted");
  }
  const core::ContactInfo contact = ToContactInfo(c);
  core::ToolState peer;
  const bool accepted = rej == haptics::Rejection::kAccepted;
  if (accepted) {
    CheckAccepted(m, fx.device, last_sequence);
    haptics::ToToolState(m, peer);
  }
  for (auto& scene : fx.scenes) {
    SceneRunInputs in;
    // The FEM scenes (saw, box) do not read the peer and cost most per tick under the
    // sanitizers: two ticks each still take the contact and keep the target fast.
    const std::string name = scene->Name();
    in.ticks = name == "saw" || name == "box" ? 2 : 20;
    in.peer = accepted ? &peer : nullptr;
    in.contact = contact_ok ? &contact : nullptr;
    RunSceneAndCheck(*scene, fx.scene_device, in);
  }
  return accepted ? 0 : 1;
}

}  // namespace hvt::fuzz
