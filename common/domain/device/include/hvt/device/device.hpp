#pragma once
/// The haptic display seen by the 1 kHz loop. A real device driver, the simulated display and
/// a replay device all sit behind this interface; the loop never knows which one it drives.
///
/// Lifecycle: construct (may allocate/throw), then per tick Read() and Write(), both
/// real-time safe (no allocation, no lock, no I/O, never throw).

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>

#include "hvt/core/device_limits.hpp"
#include "hvt/core/types.hpp"

namespace hvt::device {

/// What this user's screen and speaker present in a tick, and what the training system tells
/// the person driving the device (common/domain/device/README.md "Simulated people"). A real device
/// ignores it (the screen and speaker show it); a simulated person perceives only this and the
/// device's own motion and force, never the loop's internals. The trainer model (a Device too)
/// reads `pause` (FVL-model, eq. 4.2–4.3).
struct Presentation {
  uint32_t trial = 0;          ///< current trial number; changes at every trial start
  bool trial_running = false;  ///< between TrainingCommand start and stop of the trial
  /// A session (runner or console) starts the trials: the person waits for the first one.
  /// false: before any trial ran, a simulated person performs on his own (a bare node).
  bool session = false;
  uint8_t force_indicator = 0;  ///< scenes::ForceIndicator as shown (0 off / not shown)
  uint8_t acoustic_cue = 0;     ///< scenes::AcousticCue as played (0 none / muted)
  uint32_t verbal_cue = 0;      ///< training::CueCode of the last cue heard (0 none)
  uint64_t verbal_cue_seq = 0;  ///< +1 per cue heard (a repeated phrase is a new cue)
  double band_min_N = 0.0;      ///< the correct force band as drawn on the screen [N]
  double band_max_N = 0.0;
  Eigen::Vector3d task_axis_W = Eigen::Vector3d::UnitZ();  ///< the task's force direction
  bool avatar = false;                                     ///< the peer's tool is shown (FD)
  Eigen::Vector3d avatar_p_W = Eigen::Vector3d::Zero();    ///< …at this position [m]
  /// The peer's force as the trainer's screen plots it (the trainer watches the student) [N].
  Eigen::Vector3d peer_force_W = Eigen::Vector3d::Zero();
  bool peer_valid = false;  ///< the peer's state is live
  bool pause = false;       ///< trainer model: hold the reference (v_t = 0)
  /// The drilling scene's end-position warning on the screen (close to or past the end point).
  bool end_position_warning = false;
  /// The task's end point was reached in this trial (T_simstop): the screen says "done".
  bool end_point_reached = false;
};

/// Desired motion from VR-independent control (thesis §2.2): the device's inner loop always
/// tracks a desired position, whatever the scene's causality.
struct DeviceCommand {
  Eigen::Vector3d x_d_W = Eigen::Vector3d::Zero();       ///< desired position [m]
  Eigen::Vector3d v_d_W = Eigen::Vector3d::Zero();       ///< desired velocity [m/s] (feed-forward)
  Eigen::Vector3d f_render_W = Eigen::Vector3d::Zero();  ///< force the scene renders [N] (info)
  bool lock_rotation = false;                            ///< velocity fixing (eq. 2.32)
  Presentation shown;  ///< screen, speaker and training state for the person at the device
};

/// Figures of the physical device (the one type shared with scenes and the peer filter).
using DeviceLimits = core::DeviceLimits;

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
