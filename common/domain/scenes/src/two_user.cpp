#include "hvt/scenes/two_user.hpp"

#include <algorithm>
#include <cmath>

#include "config_fields_internal.hpp"
#include "hvt/scenes/stability.hpp"

namespace hvt::scenes {

template <class V>
void VisitFields(V& v, PullSpringConfig& c) {
  v.Int("user", c.user, 1, 2);
  v.Num("k_Npm", c.k_Npm, 0.0, 1e5, "N/m");
  v.Num("d_Nspm", c.d_Nspm, 0.0, 1e4, "Ns/m");
  v.Vec3("axis_W", c.axis_W, -1.0, 1.0, true);
}

PullSpringConfig ParsePullSpringConfig(const nlohmann::json& j, const std::string& source) {
  return internal::ReadConfig<PullSpringConfig>(j, internal::SceneContext("spring", source));
}
nlohmann::json ToJson(const PullSpringConfig& c) { return internal::WriteConfig(c); }

PullSpringScene::PullSpringScene(const PullSpringConfig& config, const DeviceLimits& device,
                                 const std::string& source)
    : config_(config), device_(device) {
  ValidateDeviceLimits(device);
  CheckColgate(config.k_Npm, "k_Npm", config.d_Nspm, "d_Nspm", device,
               internal::SceneContext("spring", source));
  Reset();
}

void PullSpringScene::Reset() noexcept {
  self_origin_set_ = peer_origin_set_ = false;
  self_origin_W_.setZero();
  peer_origin_W_.setZero();
}

void PullSpringScene::Update(const SceneInput& in, SceneOutput& out) noexcept {
  out = SceneOutput{};
  if (!self_origin_set_) {
    self_origin_W_ = in.self.p_W;
    self_origin_set_ = true;
  }
  if (in.peer_valid && (!peer_origin_set_ || in.peer_incarnation != peer_incarnation_)) {
    peer_origin_W_ = in.peer.p_W;  // a restarted peer starts from where it is now
    peer_origin_set_ = true;
    peer_incarnation_ = in.peer_incarnation;
  }
  const Eigen::Vector3d& a = config_.axis_W;
  const double dx_self = (in.self.p_W - self_origin_W_).dot(a);
  const double v_self = in.self.v_W.dot(a);
  const double dx_peer = in.peer_valid ? (in.peer.p_W - peer_origin_W_).dot(a) : 0.0;
  const double v_peer = in.peer_valid ? in.peer.v_W.dot(a) : 0.0;
  const bool one = config_.user == 1;
  const double dx1 = one ? dx_self : dx_peer, dx2 = one ? dx_peer : dx_self;
  const double v1 = one ? v_self : v_peer, v2 = one ? v_peer : v_self;
  double f = config_.k_Npm * (dx1 - dx2) + config_.d_Nspm * (v1 - v2);  // App. B.4.1
  f = std::clamp(f, -device_.max_force_N, device_.max_force_N);
  // The whole spring force depends on the peer's end: it fades with the peer (safety).
  const double gain = in.peer_valid ? std::clamp(in.peer_gain, 0.0, 1.0) : 0.0;
  f *= gain;
  out.causality = Causality::kImpedance;
  out.f_d_W = (one ? -f : f) * a;
  out.f_peer_W = out.f_d_W;
  out.stored_energy_J =
      SaturatedSpringEnergy(config_.k_Npm, std::abs(dx1 - dx2), device_.max_force_N);
  out.progress_m = dx2 - dx1;  // elongation
  out.indicator_force_N = std::abs(f);
  // No discrete state: 0 always (a session's start gate reads state 0 as "out of contact";
  // the coupling to the peer is not a contact, and peer validity has its own flags).
  out.state = 0u;
}

// ---------------------------------------------------------------------------------------------
template <class V>
void VisitFields(V& v, LoadTransportConfig& c) {
  v.Int("user", c.user, 1, 2);
  v.Num("mu_mpsN", c.mu_mpsN, 0.0, 1.0, "m/(s N)");
  v.Num("mass_kg", c.mass_kg, 0.0, 50.0, "kg");
  v.Num("gravity_mps2", c.gravity_mps2, 0.0, 20.0, "m/s^2");
  v.Num("grip_distance_m", c.grip_distance_m, 0.01, 5.0, "m");
  v.Bool("rotation", c.rotation);
  v.Num("rotation_gain", c.rotation_gain, 0.0, 10.0);
  v.Vec3("workspace_min_m", c.workspace_min_m, -5.0, 0.0, false);
  v.Vec3("workspace_max_m", c.workspace_max_m, 0.0, 5.0, false);
}

LoadTransportConfig ParseLoadTransportConfig(const nlohmann::json& j, const std::string& source) {
  return internal::ReadConfig<LoadTransportConfig>(j, internal::SceneContext("load", source));
}
nlohmann::json ToJson(const LoadTransportConfig& c) { return internal::WriteConfig(c); }

LoadTransportScene::LoadTransportScene(const LoadTransportConfig& config,
                                       const DeviceLimits& device, const std::string& source)
    : config_(config), device_(device) {
  ValidateDeviceLimits(device);
  // Pure admittance v = μF: no stiffness, no digital damping to render.
  CheckColgate(0.0, "mu_mpsN", 0.0, "mu_mpsN", device, internal::SceneContext("load", source));
  weight_N_ = config.mass_kg * config.gravity_mps2;
  const double L = config.grip_distance_m;
  mu_rot_ = config.rotation ? config.rotation_gain * 4.0 * config.mu_mpsN / (L * L) : 0.0;
  Reset();
}

void LoadTransportScene::Reset() noexcept {
  self_origin_set_ = peer_origin_set_ = false;
  self_origin_W_.setZero();
  peer_origin_W_.setZero();
  alpha_ = psi_ = 0.0;
}

void LoadTransportScene::Reactions(double alpha, double psi, Eigen::Vector3d& r1,
                                   Eigen::Vector3d& r2) const noexcept {
  const double G = weight_N_;
  const double s = std::sin(alpha);
  const double fx = -0.25 * G * std::sin(2.0 * alpha);  // F_x1 = F_x2 (thesis App. B)
  const Eigen::Vector3d heading(std::cos(psi), std::sin(psi), 0.0);
  r1 = fx * heading - 0.5 * G * (1.0 - s * s) * Eigen::Vector3d::UnitZ();
  r2 = fx * heading - 0.5 * G * (1.0 + s * s) * Eigen::Vector3d::UnitZ();
}

void LoadTransportScene::Update(const SceneInput& in, SceneOutput& out) noexcept {
  out = SceneOutput{};
  if (!self_origin_set_) {
    self_origin_W_ = in.self.p_W;
    self_origin_set_ = true;
  }
  if (in.peer_valid && (!peer_origin_set_ || in.peer_incarnation != peer_incarnation_)) {
    peer_origin_W_ = in.peer.p_W;  // a restarted peer starts from where it is now
    peer_origin_set_ = true;
    peer_incarnation_ = in.peer_incarnation;
  }
  // Peer-dependent terms (the peer's grip, its force and the load it shares) fade with the
  // peer: with gain 0 this user moves freely (v = μ·f_self), the load is put down.
  const double gain = in.peer_valid ? std::clamp(in.peer_gain, 0.0, 1.0) : 0.0;
  const bool one = config_.user == 1;
  const Eigen::Vector3d d_self = in.self.p_W - self_origin_W_;
  const Eigen::Vector3d d_peer = in.peer_valid
                                     ? Eigen::Vector3d(gain * (in.peer.p_W - peer_origin_W_))
                                     : Eigen::Vector3d::Zero();
  const Eigen::Vector3d f_self = in.self.f_meas_W;
  const Eigen::Vector3d f_peer =
      in.peer_valid ? Eigen::Vector3d(gain * in.peer.f_meas_W) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d& d1 = one ? d_self : d_peer;
  const Eigen::Vector3d& d2 = one ? d_peer : d_self;
  const Eigen::Vector3d& fu1 = one ? f_self : f_peer;
  const Eigen::Vector3d& fu2 = one ? f_peer : f_self;

  const double half = 0.5 * config_.grip_distance_m;
  const Eigen::Vector3d g1 = Eigen::Vector3d(-half, 0.0, 0.0) + d1;
  const Eigen::Vector3d g2 = Eigen::Vector3d(half, 0.0, 0.0) + d2;
  const Eigen::Vector3d r = g2 - g1;
  alpha_ = std::atan2(-r.z(), std::hypot(r.x(), r.y()));
  psi_ = std::atan2(r.y(), r.x());
  Eigen::Vector3d r1, r2;
  Reactions(alpha_, psi_, r1, r2);
  r1 *= gain;
  r2 *= gain;
  const Eigen::Vector3d F1 = fu1 + r1;
  const Eigen::Vector3d F2 = fu2 + r2;
  const Eigen::Vector3d v = config_.mu_mpsN * (F1 + F2);  // v = μ·F (App. B.4.2)

  const Eigen::Vector3d c = 0.5 * (g1 + g2);
  const Eigen::Vector3d a1 = g1 - c, a2 = g2 - c;
  const Eigen::Vector3d tau = a1.cross(F1) + a2.cross(F2);
  const Eigen::Vector3d omega(0.0, mu_rot_ * tau.y(), mu_rot_ * tau.z());  // about y, z only
  Eigen::Vector3d v_self = v + omega.cross(one ? a1 : a2);

  bool at_wall = false;
  for (int k = 0; k < 3; ++k) {
    if ((d_self[k] >= config_.workspace_max_m[k] && v_self[k] > 0.0) ||
        (d_self[k] <= config_.workspace_min_m[k] && v_self[k] < 0.0)) {
      v_self[k] = 0.0;  // invisible wall: no velocity into it
      at_wall = true;
    }
  }
  const double speed = v_self.norm();
  if (speed > device_.max_velocity_mps) v_self *= device_.max_velocity_mps / speed;

  out.causality = Causality::kAdmittance;
  out.v_d_W = v_self;
  out.f_peer_W = f_peer + r1 + r2;  // everything but this user's own hand
  out.state = at_wall ? 1u : 0u;
  const double dz_c = 0.5 * (d1.z() + d2.z());
  out.progress_m = dz_c;
  out.stored_energy_J = weight_N_ * (dz_c - config_.workspace_min_m.z());
  out.indicator_force_N = (fu1 + fu2).z();
}

}  // namespace hvt::scenes
