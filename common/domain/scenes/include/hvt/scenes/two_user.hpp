#pragma once
/// Two-user scenes (thesis App. B.4). One scene instance runs in each user's
/// haptic node; `user` (1 or 2) says which end this instance renders, SceneInput::self is that
/// user and SceneInput::peer the other. Set `user` from the node's role before MakeScene
/// (e.g. student = 1, trainer = 2). Displacements are measured from each device's position at
/// the first tick after Reset() (the peer's from its first valid sample), so the two devices
/// need not share a workspace origin.

#include <nlohmann/json.hpp>
#include <string>

#include "hvt/scenes/device_limits.hpp"
#include "hvt/scenes/scene.hpp"

namespace hvt::scenes {

// ---------------------------------------------------------------------------------------------
/// Pull a spring (App. B.4.1): a spring with a hook at each end along `axis_W`; user 1 holds
/// the −axis end, user 2 the +axis end. Δx_i = displacement of user i along the axis.
/// f = k(Δx1 − Δx2) (+ d(Δẋ1 − Δẋ2)); user 1 feels −f·axis, user 2 +f·axis, i.e. a stretched
/// spring pulls both hands towards each other. 1 DoF: no force across the axis. Impedance.
struct PullSpringConfig {
  int user = 1;                                       ///< 1 or 2
  double k_Npm = 200.0;                               ///< spring stiffness k [N/m]
  double d_Nspm = 0.0;                                ///< optional damper across the spring
  Eigen::Vector3d axis_W = Eigen::Vector3d::UnitX();  ///< from hook 1 to hook 2 (unit)
};
PullSpringConfig ParsePullSpringConfig(const nlohmann::json& j, const std::string& source = "");
nlohmann::json ToJson(const PullSpringConfig& c);

class PullSpringScene final : public Scene {
 public:
  /// Colgate check on k_Npm / d_Nspm; throws core::InputError.
  PullSpringScene(const PullSpringConfig& config, const DeviceLimits& device,
                  const std::string& source = "");
  const char* Name() const noexcept override { return "spring"; }
  void Reset() noexcept override;
  /// Real-time safe.
  void Update(const SceneInput& in, SceneOutput& out) noexcept override;

 private:
  PullSpringConfig config_;
  DeviceLimits device_;
  bool self_origin_set_ = false, peer_origin_set_ = false;
  Eigen::Vector3d self_origin_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d peer_origin_W_ = Eigen::Vector3d::Zero();
  uint64_t peer_incarnation_ = 0;
};

// ---------------------------------------------------------------------------------------------
/// Collaborative load transport (App. B.4.2): admittance. A rigid bar-like load of
/// weight G = m·g is held at two grips, user 1 at −L/2 and user 2 at +L/2 along world x.
///
/// Modelled DoF (5 of the thesis' 5): translation x, y, z and rotation about y (tilt α) and
/// z (yaw ψ); rotation about the load's long axis is not modelled (as in the thesis).
///  * Tilt α and yaw ψ are taken each tick from the two grip positions (so both instances agree
///    and a user who holds his device tight really tilts the load): r = g2 − g1,
///    α = atan2(−r_z, |r_xy|) (positive α: grip 2 lower, right-handed about +y), ψ = atan2(r_y,
///    r_x).
///  * Load reactions at the grips (thesis App. B): F_x1 = F_x2 = −¼G sin 2α along the load's
///    heading, F_z1 = ½G(1 − sin²α), F_z2 = ½G(1 + sin²α) pressing down on grip 1 resp. 2.
///  * Translation: v = μ·F, F = f_u1 + f_u2 + reactions (thesis: v_x = μ F_x, same for y, z).
///    Both devices get this same v.
///  * Rotation: ω = μ_rot·τ about y and z, τ = Σ_i a_i × F_i about the load centre,
///    μ_rot = rotation_gain·4μ/L² — with gain 1 a grip whose user applies no net force is the
///    pivot: when one user holds still the load rotates about his grip. Grip velocity
///    v_i = v + ω × a_i. rotation = false → every grip gets exactly v.
///  * Invisible walls: when this user's grip is at a workspace bound (displacement from its
///    start outside [workspace_min, workspace_max]) the velocity component into the wall is 0.
/// SceneOutput: v_d_W for this user's grip; state 0 moving, 1 at a wall; progress_m = height
/// change of the load centre; stored_energy_J = G·(height above the lowest workspace bound).
struct LoadTransportConfig {
  int user = 1;            ///< 1 or 2
  double mu_mpsN = 0.005;  ///< admittance μ [m/(s·N)]: 10 N net ⇒ 5 cm/s
  double mass_kg = 2.0;    ///< load mass; G = m·g
  double gravity_mps2 = 9.81;
  double grip_distance_m = 0.6;  ///< L, distance between the grips
  bool rotation = true;          ///< rotations about y and z
  double rotation_gain = 1.0;    ///< μ_rot = gain·4μ/L²
  Eigen::Vector3d workspace_min_m = Eigen::Vector3d(-0.3, -0.3, -0.3);  ///< grip displacement
  Eigen::Vector3d workspace_max_m = Eigen::Vector3d(0.3, 0.3, 0.3);
};
LoadTransportConfig ParseLoadTransportConfig(const nlohmann::json& j,
                                             const std::string& source = "");
nlohmann::json ToJson(const LoadTransportConfig& c);

class LoadTransportScene final : public Scene {
 public:
  LoadTransportScene(const LoadTransportConfig& config, const DeviceLimits& device,
                     const std::string& source = "");
  const char* Name() const noexcept override { return "load"; }
  void Reset() noexcept override;
  /// Real-time safe.
  void Update(const SceneInput& in, SceneOutput& out) noexcept override;

  double tilt_rad() const noexcept { return alpha_; }  ///< α of the last Update
  double yaw_rad() const noexcept { return psi_; }     ///< ψ of the last Update
  /// Load reactions at grip 1 and 2 for a tilt α, yaw ψ (world frame) [N].
  void Reactions(double alpha, double psi, Eigen::Vector3d& r1, Eigen::Vector3d& r2) const noexcept;

 private:
  LoadTransportConfig config_;
  DeviceLimits device_;
  double weight_N_ = 0.0;
  double mu_rot_ = 0.0;
  bool self_origin_set_ = false, peer_origin_set_ = false;
  Eigen::Vector3d self_origin_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d peer_origin_W_ = Eigen::Vector3d::Zero();
  uint64_t peer_incarnation_ = 0;
  double alpha_ = 0.0, psi_ = 0.0;
};

}  // namespace hvt::scenes
