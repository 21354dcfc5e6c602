#pragma once
/// Simulated haptic display: a moving mass with viscous damping under a task-space PD
/// position controller that tracks the desired position (the device's inner loop, thesis §2.2),
/// motor force and velocity limits (thesis §2.4, ViSHaRD10 by default), a force sensor with
/// Gaussian noise, and a simulated operator's force as its input. Every substep the operator
/// gets a Sensation: the device's motion, DeviceCommand::f_render_W and DeviceCommand::shown.
/// Translational 3-DoF; orientation held at identity (rotations are blocked in every scene that
/// needs them).
///
///   m ẍ = sat(Kp (x_d − x) + Kd (v_d − ẋ)) − b ẋ + f_h,  |ẋ| ≤ v_max
///   f_sensor = f_h + N(0, σ²)

#include <random>

#include "hvt/device/device.hpp"
#include "hvt/device/simulated_operator.hpp"

namespace hvt::device {

struct SimulatedDisplayConfig {
  double mass_kg = 23.0;           ///< ViSHaRD10 moving mass
  double damping_Ns_per_m = 20.0;  ///< physical damping b_md
  /// Inner position loop ≈ 30 Hz bandwidth at 23 kg, ζ ≈ 0.7: Kp = m ω², Kd = 2ζ m ω. Kd is
  /// the damping b_md that scenes see in Colgate's condition (eq. 2.20).
  double kp_N_per_m = 8.0e5;
  double kd_Ns_per_m = 6.0e3;
  double sensor_noise_N = 0.2;  ///< σ of the force sensor
  double period_s = 1e-3;       ///< one Write() advances the physics by this
  int substeps = 10;            ///< integration steps per period
  Eigen::Vector3d initial_position_W = Eigen::Vector3d::Zero();
  uint64_t seed = 1;
  DeviceLimits limits;
  OperatorConfig human;
};

class SimulatedDisplay final : public Device {
 public:
  explicit SimulatedDisplay(const SimulatedDisplayConfig& c);
  const char* Name() const noexcept override { return "simulated"; }
  const DeviceLimits& limits() const noexcept override { return c_.limits; }
  void Read(core::ToolState& out) noexcept override;
  void Write(const DeviceCommand& cmd) noexcept override;

  double time_s() const noexcept { return t_; }
  /// Force the simulated person applied during the last period (true value, no noise).
  const Eigen::Vector3d& human_force_W() const noexcept { return f_h_; }
  /// The simulated person (for tests and in-silico studies: its learned state, trace).
  const SimulatedOperator& human() const noexcept { return human_; }

 private:
  SimulatedDisplayConfig c_;
  SimulatedOperator human_;
  Eigen::Vector3d p_, v_, f_h_ = Eigen::Vector3d::Zero();
  double t_ = 0.0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
};

}  // namespace hvt::device
