#include "hvt/device/simulated_display.hpp"

#include <algorithm>
#include <cmath>

namespace hvt::device {

SimulatedDisplay::SimulatedDisplay(const SimulatedDisplayConfig& c)
    : c_(c), human_(c.human), p_(c.initial_position_W), v_(Eigen::Vector3d::Zero()), rng_(c.seed) {}

void SimulatedDisplay::Read(core::ToolState& out) noexcept {
  out.p_W = p_;
  out.q_WT = Eigen::Quaterniond::Identity();
  out.v_W = v_;
  out.w_W.setZero();
  for (int i = 0; i < 3; ++i) out.f_meas_W[i] = f_h_[i] + c_.sensor_noise_N * noise_(rng_);
  out.tau_meas_W.setZero();
}

void SimulatedDisplay::Write(const DeviceCommand& cmd) noexcept {
  const double h = c_.period_s / c_.substeps;
  Eigen::Vector3d f_h_sum = Eigen::Vector3d::Zero();
  // The person senses the hand's motion, the force the device renders onto it and what the
  // screen and speaker present (simulated_people.hpp).
  Sensation sense;
  sense.dt_s = h;
  sense.p0_W = c_.initial_position_W;
  sense.f_render_W = cmd.f_render_W;
  sense.shown = &cmd.shown;
  for (int k = 0; k < c_.substeps; ++k) {
    sense.t_s = t_;
    sense.p_W = p_;
    sense.v_W = v_;
    const Eigen::Vector3d f_h = human_.Step(sense);
    Eigen::Vector3d f_m = c_.kp_N_per_m * (cmd.x_d_W - p_) + c_.kd_Ns_per_m * (cmd.v_d_W - v_);
    const double fm = f_m.norm();
    if (fm > c_.limits.max_force_N) f_m *= c_.limits.max_force_N / fm;
    const Eigen::Vector3d a = (f_m - c_.damping_Ns_per_m * v_ + f_h) / c_.mass_kg;
    v_ += h * a;  // semi-implicit Euler
    const double vn = v_.norm();
    if (vn > c_.limits.max_velocity_mps) v_ *= c_.limits.max_velocity_mps / vn;
    p_ += h * v_;
    // The mechanical end stops of the workspace: a device cannot leave it, whatever the
    // person and the command do (found when a simulated trainer pushed into a free axis).
    const double w = c_.limits.workspace_half_m;
    for (int i = 0; i < 3; ++i) {
      if (p_[i] > w) {
        p_[i] = w;
        v_[i] = std::min(v_[i], 0.0);
      } else if (p_[i] < -w) {
        p_[i] = -w;
        v_[i] = std::max(v_[i], 0.0);
      }
    }
    t_ += h;
    f_h_sum += f_h;
  }
  f_h_ = f_h_sum / c_.substeps;
}

}  // namespace hvt::device
