#include "scene_run.hpp"

#include <cmath>
#include <string>

#include "hvt/core/error.hpp"

namespace hvt::fuzz {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A sane device state at time t: a Lissajous sweep of ±8 cm (|v| ≤ 0.8 m/s), a small tilt
// and a pushing force of up to 40 N per axis.
core::ToolState SaneState(double t, double phase) {
  core::ToolState s;
  const double w[3] = {2 * kPi * 1.1, 2 * kPi * 0.7, 2 * kPi * 1.3};
  for (int i = 0; i < 3; ++i) {
    const double a = w[i] * t + phase + i;
    s.p_W[i] = 0.08 * std::sin(a);
    s.v_W[i] = 0.08 * w[i] * std::cos(a) / std::sqrt(3.0);
    s.f_meas_W[i] = 40.0 * std::sin(0.5 * a + 1.0);
  }
  s.q_WT =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * std::sin(t + phase), Eigen::Vector3d::UnitX()));
  s.w_W = Eigen::Vector3d(0.1 * std::cos(t + phase), 0.0, 0.0);
  return s;
}

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

void Demand(bool ok, const scenes::Scene& scene, int tick, const char* what) {
  if (!ok) {
    HVT_DEMAND(false, std::string(scene.Name()) + ": tick " + std::to_string(tick) + ": " + what);
  }
}

}  // namespace

void RunSceneAndCheck(scenes::Scene& scene, const scenes::DeviceLimits& device,
                      const SceneRunInputs& inputs) {
  scene.Reset();
  scenes::SceneInput in;
  in.dt_s = device.period_s();
  scenes::SceneOutput out;
  bool latched = false;
  Eigen::Vector3d entry_W = Eigen::Vector3d::Zero();
  const double f_max = device.max_force_N * (1.0 + 1e-9) + 1e-9;
  const double v_max = device.max_velocity_mps * (1.0 + 1e-9) + 1e-9;
  for (int k = 0; k < inputs.ticks; ++k) {
    in.t_s = k * in.dt_s;
    in.self = SaneState(in.t_s, 0.0);
    in.peer = inputs.peer ? *inputs.peer : SaneState(in.t_s, 2.0);
    in.peer_valid = true;
    if (inputs.contact) {
      in.contact = *inputs.contact;
    } else {
      // What vr_server would answer for a surface at z = 0 (entry latched, depth along +z).
      const Eigen::Vector3d tip_W = in.self.p_W;
      if (!latched && tip_W.z() > 0.0) {
        latched = true;
        entry_W = Eigen::Vector3d(tip_W.x(), tip_W.y(), 0.0);
      } else if (latched && tip_W.z() < entry_W.z()) {
        latched = false;
      }
      in.contact.in_contact = latched;
      in.contact.object_id = latched ? 1 : 0;
      in.contact.entry_point_W = latched ? entry_W : Eigen::Vector3d::Zero();
      in.contact.normal_W = -Eigen::Vector3d::UnitZ();
      in.contact.axis_W = Eigen::Vector3d::UnitZ();
      in.contact.depth_m = latched ? tip_W.z() - entry_W.z() : 0.0;
      in.contact.pose_sequence = static_cast<uint64_t>(k) + 1;
    }
    in.contact_valid = true;
    out.events = scenes::kEventNone;
    scene.Update(in, out);
    Demand(Finite(out.f_d_W) && Finite(out.v_d_W), scene, k, "non-finite force or velocity");
    if (!(out.f_d_W.norm() <= f_max)) {
      Demand(false, scene, k,
             ("force " + std::to_string(out.f_d_W.norm()) + " N over the device limit").c_str());
    }
    if (!(out.v_d_W.norm() <= v_max)) {
      Demand(
          false, scene, k,
          ("velocity " + std::to_string(out.v_d_W.norm()) + " m/s over the device limit").c_str());
    }
    Demand(std::isfinite(out.stored_energy_J) && std::isfinite(out.progress_m) &&
               std::isfinite(out.indicator_force_N) && std::isfinite(out.indicator_velocity_mps) &&
               std::isfinite(out.indicator_acceleration_mps2) && Finite(out.deflection_W),
           scene, k, "non-finite published state");
  }
}

}  // namespace hvt::fuzz
