#include "hvt/haptics/peer_validation.hpp"

#include <cmath>

namespace hvt::haptics {
namespace {

template <std::size_t N>
bool Finite(const std::array<double, N>& a) noexcept {
  for (double d : a) {
    if (!std::isfinite(d)) return false;
  }
  return true;
}
double Norm(const core::Vec3& v) noexcept {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

}  // namespace

const char* RejectionName(Rejection r) noexcept {
  switch (r) {
    case Rejection::kAccepted:
      return "accepted";
    case Rejection::kNonFinite:
      return "non_finite";
    case Rejection::kForceLimit:
      return "force_limit";
    case Rejection::kVelocityLimit:
      return "velocity_limit";
    case Rejection::kWorkspace:
      return "workspace";
    case Rejection::kBadQuaternion:
      return "bad_quaternion";
    case Rejection::kSequenceBackwards:
      return "sequence_backwards";
    case Rejection::kDuplicateUser:
      return "duplicate_user";
    case Rejection::kCount:
      break;
  }
  return "?";
}

Rejection ValidateHapticState(const core::HapticStateMsg& m, const device::DeviceLimits& lim,
                              uint64_t last_sequence) noexcept {
  if (!Finite(m.position) || !Finite(m.orientation) || !Finite(m.linear_velocity) ||
      !Finite(m.angular_velocity) || !Finite(m.measured_force) || !Finite(m.measured_torque) ||
      !Finite(m.commanded_force) || !std::isfinite(m.passivity_energy) ||
      !std::isfinite(m.progress) || !std::isfinite(m.indicator_force) ||
      !std::isfinite(m.indicator_velocity) || !std::isfinite(m.indicator_acceleration) ||
      !Finite(m.deflection)) {
    return Rejection::kNonFinite;
  }
  if (Norm(m.measured_force) > lim.max_force_N || Norm(m.commanded_force) > lim.max_force_N) {
    return Rejection::kForceLimit;
  }
  if (Norm(m.linear_velocity) > 2.0 * lim.max_velocity_mps) return Rejection::kVelocityLimit;
  for (double p : m.position) {
    if (std::abs(p) > lim.workspace_half_m) return Rejection::kWorkspace;
  }
  const auto& q = m.orientation;
  const double qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::abs(qn - 1.0) > 1e-3) return Rejection::kBadQuaternion;
  if (last_sequence != 0 && m.sequence_number <= last_sequence) {
    return Rejection::kSequenceBackwards;
  }
  return Rejection::kAccepted;
}

bool IsValidContact(const core::ContactMsg& c) noexcept {
  if (!Finite(c.entry_point) || !Finite(c.normal) || !Finite(c.axis) || !std::isfinite(c.depth)) {
    return false;
  }
  if (std::abs(Norm(c.normal) - 1.0) > 1e-3 || std::abs(Norm(c.axis) - 1.0) > 1e-3) return false;
  if (!(c.depth >= 0.0 && c.depth <= 1.0)) return false;
  for (double p : c.entry_point) {
    if (std::abs(p) > 100.0) return false;
  }
  return c.in_contact == (c.object_id != 0);
}

}  // namespace hvt::haptics
