#include "hvt/scenes/stability.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "hvt/core/error.hpp"

namespace hvt::scenes {

void ValidateDeviceLimits(const DeviceLimits& d) {
  auto check = [](double value, const char* field, const char* unit) {
    if (!std::isfinite(value) || value <= 0.0) {
      std::ostringstream os;
      os << "device limits: field '" << field << "' = " << value
         << " must be a positive finite number [" << unit << "]";
      throw core::InputError(os.str());
    }
  };
  check(d.b_md_Nspm, "b_md_Nspm", "Ns/m");
  check(d.haptic_rate_Hz, "haptic_rate_Hz", "Hz");
  check(d.max_force_N, "max_force_N", "N");
  check(d.max_velocity_mps, "max_velocity_mps", "m/s");
  check(d.moving_mass_kg, "moving_mass_kg", "kg");
}

ColgateResult EvaluateColgate(double k_max_Npm, double b_dg_Nspm,
                              const DeviceLimits& device) noexcept {
  ColgateResult r;
  r.required_Nspm = k_max_Npm * device.period_s() / 2.0 + std::abs(b_dg_Nspm);  // eq. 2.20
  r.available_Nspm = device.b_md_Nspm;
  r.stable = r.available_Nspm > r.required_Nspm;
  return r;
}

void CheckColgate(double k_max_Npm, const std::string& stiffness_field, double b_dg_Nspm,
                  const std::string& damping_field, const DeviceLimits& device,
                  const std::string& context) {
  const ColgateResult r = EvaluateColgate(k_max_Npm, b_dg_Nspm, device);
  if (r.stable) return;
  std::ostringstream os;
  os << context << ": unstable on this device (Colgate, eq. 2.20: b_md > K_max*T/2 + |B_dg|): "
     << "stiffness field '" << stiffness_field << "' gives K_max = " << k_max_Npm
     << " N/m, damping field '" << damping_field << "' gives B_dg = " << b_dg_Nspm
     << " Ns/m, so K_max*T/2 + |B_dg| = " << r.required_Nspm
     << " Ns/m, but the device has b_md = " << device.b_md_Nspm << " Ns/m at "
     << device.haptic_rate_Hz
     << " Hz; lower the stiffness or the damping, or raise the haptic rate";
  throw core::InputError(os.str());
}

double SaturatedSpringEnergy(double k, double x, double f_max, double f0) noexcept {
  if (x <= 0.0) return 0.0;
  if (f0 >= f_max) return f_max * x;
  const double x_sat = k > 0.0 ? (f_max - f0) / k : x;  // where the force reaches f_max
  if (x_sat >= x) return f0 * x + 0.5 * k * x * x;
  return f0 * x_sat + 0.5 * k * x_sat * x_sat + f_max * (x - x_sat);
}

void PassivityMonitor::Reset(double initial_stored_energy_J) noexcept {
  v0_J_ = initial_stored_energy_J;
  energy_in_J_ = 0.0;
  margin_J_ = 0.0;
  min_margin_J_ = 0.0;
  violations_ = 0;
  ticks_ = 0;
}

void PassivityMonitor::Step(const Eigen::Vector3d& v_mps, const Eigen::Vector3d& f_N, double dt_s,
                            double stored_energy_J) noexcept {
  energy_in_J_ += v_mps.dot(f_N) * dt_s;               // eq. 2.27
  margin_J_ = energy_in_J_ + v0_J_ - stored_energy_J;  // eq. 2.24, discrete
  min_margin_J_ = std::min(min_margin_J_, margin_J_);
  if (margin_J_ < -tolerance_J_) ++violations_;
  ++ticks_;
}

void PassivityMonitor::Step(const SceneInput& in, const SceneOutput& out) noexcept {
  if (out.causality == Causality::kAdmittance) {
    Step(out.v_d_W, in.self.f_meas_W, in.dt_s, out.stored_energy_J);
  } else {
    Step(in.self.v_W, -out.f_d_W, in.dt_s, out.stored_energy_J);
  }
}

VirtualCoupling::VirtualCoupling(const VirtualCouplingConfig& config) : config_(config) {
  if (!std::isfinite(config.k_Npm) || config.k_Npm < 0.0) {
    throw core::InputError("virtual coupling: field 'k_Npm' must be >= 0 N/m");
  }
  if (!std::isfinite(config.b_Nspm) || config.b_Nspm < 0.0) {
    throw core::InputError("virtual coupling: field 'b_Nspm' must be >= 0 Ns/m");
  }
}

Eigen::Vector3d VirtualCoupling::ForceOnDevice(const Eigen::Vector3d& x_device,
                                               const Eigen::Vector3d& v_device,
                                               const Eigen::Vector3d& x_proxy,
                                               const Eigen::Vector3d& v_proxy) const noexcept {
  return config_.k_Npm * (x_proxy - x_device) + config_.b_Nspm * (v_proxy - v_device);
}

double VirtualCoupling::StoredEnergy(const Eigen::Vector3d& x_device,
                                     const Eigen::Vector3d& x_proxy) const noexcept {
  return 0.5 * config_.k_Npm * (x_proxy - x_device).squaredNorm();
}

CoupledProxy::CoupledProxy(const CoupledProxyConfig& config)
    : config_(config), coupling_(config.coupling) {
  if (!(config.proxy_mass_kg >= 0.01 && config.proxy_mass_kg <= 100.0)) {
    throw core::InputError("virtual coupling: field 'proxy_mass_kg' must be in [0.01, 100] kg");
  }
}

void CoupledProxy::Follow(const core::ToolState& device) noexcept {
  x_p_ = device.p_W;
  v_p_ = device.v_W;
}

const core::ToolState& CoupledProxy::SceneState(const core::ToolState& device) noexcept {
  scene_state_ = device;
  scene_state_.p_W = x_p_;
  scene_state_.v_W = v_p_;
  return scene_state_;
}

Eigen::Vector3d CoupledProxy::Step(const core::ToolState& device, const Eigen::Vector3d& f_scene_N,
                                   double dt_s) noexcept {
  const double m = config_.proxy_mass_kg, k = config_.coupling.k_Npm, b = config_.coupling.b_Nspm;
  v_p_ = (m * v_p_ + dt_s * (f_scene_N + k * (device.p_W - x_p_) + b * device.v_W)) /
         (m + dt_s * b + dt_s * dt_s * k);
  x_p_ += dt_s * v_p_;
  return coupling_.ForceOnDevice(device.p_W, device.v_W, x_p_, v_p_);
}

core::DeviceLimits ProxyAsDisplay(const core::DeviceLimits& display,
                                  const CoupledProxyConfig& config) noexcept {
  core::DeviceLimits d = display;
  d.b_md_Nspm = 2.0 * config.proxy_mass_kg / display.period_s();
  return d;
}

void CheckCouplingOnDisplay(const CoupledProxyConfig& config, const core::DeviceLimits& display) {
  CheckColgate(config.coupling.k_Npm, "k", config.coupling.b_Nspm, "b", display,
               "virtual coupling");
}

double CoupledProxy::StoredEnergy(const Eigen::Vector3d& x_device) const noexcept {
  return coupling_.StoredEnergy(x_device, x_p_) + 0.5 * config_.proxy_mass_kg * v_p_.squaredNorm();
}

}  // namespace hvt::scenes
