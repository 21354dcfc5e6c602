#include "hvt/scenes/vr_independent_control.hpp"

#include "config_fields_internal.hpp"
#include "hvt/scenes/stability.hpp"

namespace hvt::scenes {

template <class V>
void VisitFields(V& v, VrControlConfig& c) {
  v.Num("m_Y_kg", c.m_Y_kg, 0.1, 100.0, "kg");
  v.Num("b_Y_Nspm", c.b_Y_Nspm, 0.0, 1e4, "Ns/m");
}

VrControlConfig ParseVrControlConfig(const nlohmann::json& j, const std::string& source) {
  const std::string ctx =
      source.empty() ? std::string("vr control config") : source + ": vr control";
  return internal::ReadConfig<VrControlConfig>(j, ctx);
}
nlohmann::json ToJson(const VrControlConfig& c) { return internal::WriteConfig(c); }

VrIndependentControl::VrIndependentControl(const VrControlConfig& config,
                                           const DeviceLimits& device)
    : config_(config), device_(device) {
  ValidateDeviceLimits(device);
  ParseVrControlConfig(ToJson(config));  // range check of programmatic configs
}

void VrIndependentControl::Reset(const core::ToolState& tool) noexcept {
  x_d_ = tool.p_W;
  v_ = tool.v_W;
  q_hold_ = tool.q_WT;
  rotation_locked_ = false;
  initialised_ = true;
}

void VrIndependentControl::Step(const core::ToolState& tool, const SceneOutput& out, double dt,
                                Eigen::Vector3d& x_d, Eigen::Vector3d& v_d) noexcept {
  if (!initialised_) Reset(tool);
  if (!(dt > 0.0)) dt = device_.period_s();
  if (out.causality == Causality::kAdmittance) {
    v_ = out.v_d_W;  // x_d = ∫ v_d dt
  } else {
    const double m = config_.m_Y_kg;
    v_ = (m * v_ + dt * (tool.f_meas_W + out.f_d_W)) / (m + config_.b_Y_Nspm * dt);  // x_d = Y f
  }
  const double speed = v_.norm();
  if (speed > device_.max_velocity_mps) v_ *= device_.max_velocity_mps / speed;
  x_d_ += dt * v_;
  last_ = out.causality;
  x_d = x_d_;
  v_d = v_;
}

void VrIndependentControl::Step(const core::ToolState& tool, const SceneOutput& out, double dt,
                                Eigen::Vector3d& x_d, Eigen::Vector3d& v_d,
                                Eigen::Quaterniond& q_d) noexcept {
  Step(tool, out, dt, x_d, v_d);
  if (out.lock_rotation) {
    if (!rotation_locked_) q_hold_ = tool.q_WT;
    rotation_locked_ = true;
    q_d = q_hold_;
  } else {
    rotation_locked_ = false;
    q_d = tool.q_WT;
  }
}

}  // namespace hvt::scenes
