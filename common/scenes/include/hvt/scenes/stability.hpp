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

}  // namespace hvt::scenes
