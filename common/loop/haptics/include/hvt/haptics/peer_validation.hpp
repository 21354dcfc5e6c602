#pragma once
/// Validation of a received HapticState before anything of it reaches the device.
/// A rejected sample is counted and dropped; it is never rendered.

#include <cstdint>

#include "hvt/core/messages.hpp"
#include "hvt/device/device.hpp"

namespace hvt::haptics {

enum class Rejection : uint8_t {
  kAccepted = 0,
  kNonFinite,          ///< NaN or inf in any number
  kForceLimit,         ///< a force beyond the device's peak force
  kVelocityLimit,      ///< a velocity beyond the device's limit (with 2× margin)
  kWorkspace,          ///< a position outside the workspace
  kBadQuaternion,      ///< orientation not a unit quaternion (|q| off by > 1e-3)
  kSequenceBackwards,  ///< sequence number not above the last accepted one (same incarnation)
  kDuplicateUser,      ///< two live incarnations under the peer's name (PeerTracker)
  kCount
};

[[nodiscard]] const char* RejectionName(Rejection r) noexcept;

/// Checks one sample against the limits of the receiving device. `last_sequence` is the
/// sequence number of the last accepted sample from the same sender (0 = none yet).
/// Real-time safe.
[[nodiscard]] Rejection ValidateHapticState(const core::HapticStateMsg& m,
                                            const device::DeviceLimits& limits,
                                            uint64_t last_sequence) noexcept;

/// Checks a received Contact before the scene sees it: every number finite, normal and axis
/// unit vectors (|‖v‖ − 1| ≤ 1e-3, as vr_server sends them), depth in [0, 1] m, entry point
/// within ±100 m (vr_server's pose limit) and in_contact set exactly when object_id is not 0.
/// A rejected Contact is counted and dropped: the scene keeps the previous one. Real-time safe.
[[nodiscard]] bool IsValidContact(const core::ContactMsg& c) noexcept;

}  // namespace hvt::haptics
