#pragma once
/// The haptic display seen by the 1 kHz loop. A real device driver, the simulated display and
/// a replay device all sit behind this interface; the loop never knows which one it drives.
///
/// Lifecycle: construct (may allocate/throw), then per tick Read() and Write(), both
/// real-time safe (no allocation, no lock, no I/O, never throw).

#include <Eigen/Core>
#include <memory>
#include <string>

#include "hvt/core/types.hpp"

namespace hvt::device {

/// Desired motion from VR-independent control (SPEC §3): the device's inner loop always
/// tracks a desired position, whatever the scene's causality.
struct DeviceCommand {
  Eigen::Vector3d x_d_W = Eigen::Vector3d::Zero();  ///< desired position [m]
  Eigen::Vector3d v_d_W = Eigen::Vector3d::Zero();  ///< desired velocity [m/s] (feed-forward)
  Eigen::Vector3d f_render_W = Eigen::Vector3d::Zero();  ///< force the scene renders [N] (info)
  bool lock_rotation = false;                       ///< velocity fixing (eq. 2.32)
};

/// Figures of the physical device, used for validation and stability checks.
struct DeviceLimits {
  double max_force_N = 170.0;        ///< ViSHaRD10 peak force (SPEC §4.1)
  double max_velocity_mps = 1.5;     ///< ViSHaRD10: > 1 m/s
  double workspace_half_m = 0.6;     ///< |x|,|y|,|z| ≤ this around the origin
};

class Device {
 public:
  virtual ~Device() = default;
  virtual const char* Name() const noexcept = 0;
  virtual const DeviceLimits& limits() const noexcept = 0;
  /// Latest measured state (pose, velocity, force sensor). Real-time safe.
  virtual void Read(core::ToolState& out) noexcept = 0;
  /// Commands the inner loop for the next period. Real-time safe.
  virtual void Write(const DeviceCommand& cmd) noexcept = 0;
};

}  // namespace hvt::device
