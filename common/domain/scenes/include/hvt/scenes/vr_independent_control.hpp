#pragma once
/// VR-independent control (thesis §2.4.3, Fig. 2.16): turns a scene's output into the
/// desired position (and velocity) for the device's inner position loop, whatever the
/// scene's causality:
///  * impedance: minimum admittance Y, a virtual mass–damper driven by the human's measured
///    force and the scene's force, m_Y ẍ_d + b_Y ẋ_d = f_meas + f_d, integrated by semi-implicit
///    Euler (the damper implicitly, so any b_Y ≥ 0 is stable):
///      v ← (m_Y v + dt (f_meas + f_d)) / (m_Y + b_Y dt),   x_d ← x_d + dt v;
///  * admittance: x_d ← x_d + dt v_d, v ← v_d.
/// Both modes share the state (x_d, v), so switching causality is bumpless: x_d is continuous
/// and the velocity carries over. |v| is clamped to the device's max_velocity_mps. With
/// lock_rotation the desired orientation is held at the value latched when the lock began.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>

#include "hvt/core/types.hpp"
#include "hvt/scenes/device_limits.hpp"
#include "hvt/scenes/scene.hpp"

namespace hvt::scenes {

/// Minimum admittance Y. Defaults: m_Y = 5 kg, b_Y = 15 Ns/m — light and free compared with
/// ViSHaRD10's 23 kg moving mass, heavy enough that the stiffest default layer (the button wall,
/// 50 000 N/m and 5 000 Ns/m, damping taken from the measured velocity) keeps
/// B·dt/m_Y = 1 < 2 and K·dt²/m_Y = 0.01 ≪ 1 for the explicit part of the step.
struct VrControlConfig {
  double m_Y_kg = 5.0;     ///< virtual mass of the minimum admittance [kg]
  double b_Y_Nspm = 15.0;  ///< virtual damping of the minimum admittance [Ns/m]
};
/// Throws core::InputError naming `source` and the field (m_Y in [0.1, 100] kg,
/// b_Y in [0, 1e4] Ns/m; unknown keys rejected).
VrControlConfig ParseVrControlConfig(const nlohmann::json& j, const std::string& source = "");
nlohmann::json ToJson(const VrControlConfig& c);

class VrIndependentControl {
 public:
  /// Throws core::InputError on invalid parameters or device limits.
  VrIndependentControl(const VrControlConfig& config, const DeviceLimits& device);

  /// Starts from the device's current state (x_d = p_W, v = v_W, q_d = q_WT). Real-time safe.
  void Reset(const core::ToolState& tool) noexcept;

  /// One haptic tick. Outputs the desired position and velocity (world frame). If Reset()
  /// was never called, the first Step resets from `tool`. Real-time safe, never throws.
  void Step(const core::ToolState& tool, const SceneOutput& out, double dt, Eigen::Vector3d& x_d,
            Eigen::Vector3d& v_d) noexcept;
  /// As above, plus the desired orientation: held while out.lock_rotation, else the measured.
  void Step(const core::ToolState& tool, const SceneOutput& out, double dt, Eigen::Vector3d& x_d,
            Eigen::Vector3d& v_d, Eigen::Quaterniond& q_d) noexcept;

  const Eigen::Vector3d& x_d() const noexcept { return x_d_; }
  const Eigen::Vector3d& v_d() const noexcept { return v_; }
  Causality causality() const noexcept { return last_; }
  const VrControlConfig& config() const noexcept { return config_; }

 private:
  VrControlConfig config_;
  DeviceLimits device_;
  bool initialised_ = false;
  Causality last_ = Causality::kImpedance;
  Eigen::Vector3d x_d_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ = Eigen::Vector3d::Zero();
  bool rotation_locked_ = false;
  Eigen::Quaterniond q_hold_ = Eigen::Quaterniond::Identity();
};

}  // namespace hvt::scenes
