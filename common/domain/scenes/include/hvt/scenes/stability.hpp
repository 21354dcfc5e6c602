#pragma once
/// Stability tools (thesis §2.2.4, §2.4.3): Colgate's condition, passivity monitoring and the
/// virtual coupling between device and scene.

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "hvt/scenes/device_limits.hpp"
#include "hvt/scenes/scene.hpp"

namespace hvt::scenes {

/// Colgate's condition, eq. 2.20: b_md > K_max·T/2 + |B_dg|.
struct ColgateResult {
  double required_Nspm = 0.0;   ///< K_max·T/2 + |B_dg| [Ns/m]
  double available_Nspm = 0.0;  ///< b_md [Ns/m]
  bool stable = false;          ///< available > required
};

/// Evaluates eq. 2.20 for a maximum rendered stiffness k_max [N/m] and digital damping
/// b_dg [Ns/m] on `device`. Never throws.
ColgateResult EvaluateColgate(double k_max_Npm, double b_dg_Nspm,
                              const DeviceLimits& device) noexcept;

/// Runs EvaluateColgate and throws core::InputError when the condition is violated. The
/// message names `context` (file / scene), the stiffness and damping fields with their
/// values, b_md and the haptic rate, and says what to change. Construction time only.
void CheckColgate(double k_max_Npm, const std::string& stiffness_field, double b_dg_Nspm,
                  const std::string& damping_field, const DeviceLimits& device,
                  const std::string& context);

/// Storage function of a spring whose force is saturated at f_max (the device limit):
/// V(x) = ∫₀ˣ min(f0 + k·s, f_max) ds for x ≥ 0, with f0 ≥ 0 a preload. Scenes report it as
/// stored energy so that clamping the force keeps the passivity bookkeeping consistent.
/// Real-time safe.
double SaturatedSpringEnergy(double k_Npm, double x_m, double f_max_N, double f0_N = 0.0) noexcept;

/// Discrete passivity monitor for one user's port to the scene (eq. 2.24–2.27):
///   margin(n) = Σ_{k≤n} v(k)·f(k)·dt + V(0) − V(n) ≥ 0,
/// with f the force the human applies to the scene and v the port velocity, V the scene's
/// stored energy (SceneOutput::stored_energy_J). Real-time safe (no allocation, no throw).
class PassivityMonitor {
 public:
  /// `tolerance_J`: a margin above −tolerance still counts as passive (discretisation).
  explicit PassivityMonitor(double tolerance_J = 1e-6) noexcept : tolerance_J_(tolerance_J) {}

  /// Starts a new record with V(0) = initial_stored_energy_J. Real-time safe.
  void Reset(double initial_stored_energy_J = 0.0) noexcept;

  /// Adds one tick with explicit port variables. Real-time safe.
  void Step(const Eigen::Vector3d& v_mps, const Eigen::Vector3d& f_N, double dt_s,
            double stored_energy_J) noexcept;

  /// Adds one tick from the scene's own port: admittance → (f = self.f_meas_W, v = v_d_W);
  /// impedance → (v = self.v_W, f = −f_d_W, the force the human exerts on the scene).
  /// Real-time safe.
  void Step(const SceneInput& in, const SceneOutput& out) noexcept;

  double energy_in_J() const noexcept { return energy_in_J_; }    ///< Σ v·f·dt [J]
  double margin_J() const noexcept { return margin_J_; }          ///< current margin [J]
  double min_margin_J() const noexcept { return min_margin_J_; }  ///< worst margin so far [J]
  bool passive() const noexcept { return min_margin_J_ >= -tolerance_J_; }
  uint64_t violations() const noexcept { return violations_; }  ///< ticks with margin < −tol
  uint64_t ticks() const noexcept { return ticks_; }

 private:
  double tolerance_J_;
  double v0_J_ = 0.0;
  double energy_in_J_ = 0.0;
  double margin_J_ = 0.0;
  double min_margin_J_ = 0.0;
  uint64_t violations_ = 0;
  uint64_t ticks_ = 0;
};

/// Virtual coupling (Colgate; thesis Fig. 2.8): a spring–damper between the device
/// end-effector and the scene's proxy. Stateless apart from its parameters; real-time safe.
struct VirtualCouplingConfig {
  double k_Npm = 2000.0;  ///< coupling stiffness [N/m]
  double b_Nspm = 20.0;   ///< coupling damping [Ns/m]
};

class VirtualCoupling {
 public:
  /// Throws core::InputError naming the field if k or b is negative or not finite.
  explicit VirtualCoupling(const VirtualCouplingConfig& config);

  /// Force on the device [N] = k·(x_proxy − x_device) + b·(v_proxy − v_device); the proxy
  /// feels the opposite force. Real-time safe.
  Eigen::Vector3d ForceOnDevice(const Eigen::Vector3d& x_device, const Eigen::Vector3d& v_device,
                                const Eigen::Vector3d& x_proxy,
                                const Eigen::Vector3d& v_proxy) const noexcept;

  /// Energy stored in the coupling spring ½k|x_proxy − x_device|² [J]. Real-time safe.
  double StoredEnergy(const Eigen::Vector3d& x_device,
                      const Eigen::Vector3d& x_proxy) const noexcept;

  const VirtualCouplingConfig& config() const noexcept { return config_; }

 private:
  VirtualCouplingConfig config_;
};

/// The virtual coupling wired between the display and an impedance scene (thesis §2.2.4,
/// Fig. 2.8; Colgate et al. 1995). The scene touches a proxy — a virtual tool of mass m_p —
/// instead of the display; the proxy hangs on the display through the coupling spring–damper
/// (k_c, b_c), and the display gets the coupling's force. Against a scene stiffness k_w the
/// display feels the series stiffness k_c·k_w/(k_c + k_w) ≤ k_c, whatever k_w: Colgate's bound
/// (eq. 2.20) then only has to hold for k_c. Each tick (semi-implicit Euler, the coupling's
/// spring and damper implicit, so any k_c, b_c ≥ 0 is stable):
///   v_p ← (m_p v_p + dt (f_scene + k_c (x − x_p) + b_c v)) / (m_p + dt b_c + dt² k_c),
///   x_p ← x_p + dt v_p,   f_device = k_c (x_p − x) + b_c (v_p − v).
/// The scene's own force is explicit in the proxy: its damping must satisfy b_s·dt < 2·m_p
/// (the default 1 kg: b_s < 2000 Ns/m at 1 kHz; the push-buttons' 5000 Ns/m needs m_p ≥ 2.5 kg).
/// In admittance rows (drilling in contact) the proxy follows the display (Follow), so a
/// switch of causality is bumpless. Real-time safe after construction.
struct CoupledProxyConfig {
  VirtualCouplingConfig coupling{2000.0, 60.0};  ///< k_c [N/m], b_c [Ns/m] (ζ ≈ 0.67 at 1 kg)
  double proxy_mass_kg = 1.0;                    ///< m_p [kg]
};

/// The display a scene sees through the coupling: the proxy, a mass m_p integrated
/// semi-implicitly under the scene's force. For a scene law k_s, b_s that integration is stable
/// (Jury) iff b_s + k_s·T/2 < 2·m_p/T — Colgate's eq. 2.20 with b_md = 2·m_p/T — so the scene's
/// constructor checks its stiffness against the returned limits (the other fields are the
/// display's). With the defaults (1 kg, 1 kHz): b_md = 2 000 Ns/m, walls up to 4e6 N/m.
core::DeviceLimits ProxyAsDisplay(const core::DeviceLimits& display,
                                  const CoupledProxyConfig& config) noexcept;

/// Colgate's condition for the coupling itself on the display (k_c, b_c against the display's
/// b_md); throws core::InputError naming k and b, as the scenes do for their own laws.
void CheckCouplingOnDisplay(const CoupledProxyConfig& config, const core::DeviceLimits& display);

class CoupledProxy {
 public:
  /// Throws core::InputError naming the field (k_c, b_c ≥ 0; m_p in [0.01, 100] kg).
  explicit CoupledProxy(const CoupledProxyConfig& config);

  /// The proxy at the display's state (trial start, admittance rows). Real-time safe.
  void Follow(const core::ToolState& device) noexcept;
  /// The state the scene sees: the display's, with position and velocity the proxy's.
  const core::ToolState& SceneState(const core::ToolState& device) noexcept;
  /// Moves the proxy one tick under the scene's force and the coupling; returns the force on
  /// the display [N]. Real-time safe.
  Eigen::Vector3d Step(const core::ToolState& device, const Eigen::Vector3d& f_scene_N,
                       double dt_s) noexcept;
  /// Energy in the coupling spring and the proxy's motion [J] (for the passivity monitor).
  double StoredEnergy(const Eigen::Vector3d& x_device) const noexcept;

  const Eigen::Vector3d& x_p() const noexcept { return x_p_; }
  const Eigen::Vector3d& v_p() const noexcept { return v_p_; }
  const CoupledProxyConfig& config() const noexcept { return config_; }

 private:
  CoupledProxyConfig config_;
  VirtualCoupling coupling_;
  Eigen::Vector3d x_p_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_p_ = Eigen::Vector3d::Zero();
  core::ToolState scene_state_;
};

}  // namespace hvt::scenes
