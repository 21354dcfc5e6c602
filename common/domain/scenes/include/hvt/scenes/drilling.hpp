#pragma once
/// Bone drilling (BD-MTS, thesis §2.4.3).
///
/// Free space: impedance, zero force. On collision (ContactInfo.in_contact): admittance with
/// velocity fixing (eq. 2.32): the only motion is along the drill axis latched at the entry,
/// v = Λ·f²·sgn(f) (eq. 2.23) with f = f_meas·axis the thrust; every other direction and all
/// rotations are blocked (v_d only along the axis, lock_rotation = true). Positive thrust pushes
/// into the bone; a pulling force gives a negative v (retraction). Retracting more than
/// exit_depth_m out of the entry point returns to free space.
///
/// Depth past the entry is integrated locally from the device position (depth at collision from
/// ContactInfo.depth_m plus the device's motion along the axis since then), so a late Contact
/// sample never changes the rendered law.

#include <nlohmann/json.hpp>
#include <string>

#include "hvt/scenes/device_limits.hpp"
#include "hvt/scenes/scene.hpp"

namespace hvt::scenes {

/// SceneOutput::state values of the drilling scene.
enum DrillingState : uint32_t {
  kDrillFree = 0,       ///< free space (impedance)
  kDrillContact = 1,    ///< collided, not yet drilling (depth < drill_start_depth_m)
  kDrillDrilling = 2,   ///< removing material
  kDrillEndPoint = 3,   ///< inside the end point window
  kDrillOvershoot = 4,  ///< past the end point window: failed trial (L = 0)
};

struct DrillingConfig {
  double lambda = 5.67e-6;              ///< Λ [m/(s·N²)], eq. 2.23: 42 N ⇒ 1.0 cm/s
  double f_min_N = 37.0;                ///< correct thrust band, lower bound [N]
  double f_max_N = 44.0;                ///< correct thrust band, upper bound [N]
  double end_depth_m = 0.05;            ///< end point past the entry (project default 5.0 cm)
  double end_window_m = 0.002;          ///< ± window around the end point (project default 2 mm)
  double time_limit_s = 60.0;           ///< trial limit (project default 60 s)
  double drill_start_depth_m = 0.0005;  ///< depth that counts as "drilling started" (T_drillstart)
  double exit_depth_m = 0.002;          ///< retract this far out of the entry → free space
  bool stop_at_end_point = false;       ///< true: no feed beyond the end point window's start
  // Enhancements (thesis §4.1), each switchable.
  bool visual_force_indicator = true;     ///< SceneOutput::force_indicator
  bool motion_indicators = true;          ///< velocity and acceleration bars
  bool end_position_warning = true;       ///< SceneOutput::end_position_warning
  double end_warning_distance_m = 0.005;  ///< warn this far before the end point
  bool acoustic_cue = true;               ///< SceneOutput::cue
  bool haptic_enhancement = false;        ///< eq. 4.1: v_ref = v(f) inside the band, else 0
  double indicator_filter_Hz = 20.0;      ///< low-pass for the velocity/acceleration bars
};

/// Parses a drilling config. Unknown keys and out-of-range values throw core::InputError
/// naming `source` (a file name, may be empty) and the field. Cross-checks: f_min < f_max,
/// end_window < end_depth.
DrillingConfig ParseDrillingConfig(const nlohmann::json& j, const std::string& source = "");
nlohmann::json ToJson(const DrillingConfig& c);

class DrillingScene final : public Scene {
 public:
  /// Throws core::InputError (invalid device limits). Allocates nothing after construction.
  DrillingScene(const DrillingConfig& config, const DeviceLimits& device);

  const char* Name() const noexcept override { return "drilling"; }
  void Reset() noexcept override;
  /// Real-time safe.
  void Update(const SceneInput& in, SceneOutput& out) noexcept override;

  /// Feed velocity of eq. 2.23 for a thrust f [N] (without enhancement or clamping).
  double FeedVelocity(double thrust_N) const noexcept;
  const DrillingConfig& config() const noexcept { return config_; }

 private:
  DrillingConfig config_;
  DeviceLimits device_;
  uint32_t state_ = kDrillFree;
  bool armed_ = true;  ///< a new collision may start (false until contact is lost)
  bool drill_started_ = false;
  bool end_reached_ = false;
  bool overshoot_ = false;
  bool time_up_ = false;
  Eigen::Vector3d axis_W_ = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d p0_W_ = Eigen::Vector3d::Zero();  ///< device position at collision
  double depth0_m_ = 0.0;                           ///< ContactInfo depth at collision
  double v_filt_ = 0.0;
  double a_filt_ = 0.0;
  bool filt_init_ = false;
};

}  // namespace hvt::scenes
