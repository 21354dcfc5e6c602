#pragma once
/// Rigid wall / virtual stairs (thesis App. B.3): a sphere proxy of radius r against a stair
/// profile, f = k_s·x_s + b_s·v_s (eq. B.1), with b_s = 0 while the avatar leaves the surface
/// (otherwise it sticks). Impedance.
///
/// Geometry: `up_W` is the surface normal of the treads, `run_W` the direction the stairs
/// climb. Step i occupies run coordinate s ∈ [i·w, (i+1)·w) (w = step_depth_m; the first step
/// extends to s → −∞, the last to +∞) and is solid below height step_heights_m[i]; the
/// profile is extruded infinitely along up × run. One height = a flat rigid wall. Penetration
/// x_s is the sphere's overlap with the nearest tread or riser, so edges are felt sharp; when
/// the centre is already inside a step the last contact normal is kept (god-object style) so
/// the avatar cannot pop through.
/// SceneOutput::state: 0 free, 1 + i in contact with step i; progress_m = x_s.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hvt/scenes/device_limits.hpp"
#include "hvt/scenes/scene.hpp"

namespace hvt::scenes {

struct WallConfig {
  double k_s_Npm = 20000.0;  ///< stiffness k_s [N/m]
  double b_s_Nspm = 100.0;   ///< damping b_s [Ns/m], only while entering
  double avatar_radius_m = 0.01;
  Eigen::Vector3d origin_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d up_W = Eigen::Vector3d::UnitZ();         ///< tread normal (unit)
  Eigen::Vector3d run_W = Eigen::Vector3d::UnitX();        ///< climbing direction (unit, ⟂ up)
  std::vector<double> step_heights_m = {0.0, 0.03, 0.06};  ///< stairs; one value = flat wall
  double step_depth_m = 0.05;                              ///< tread depth w along run_W
};

/// Throws core::InputError naming `source` and the field (run_W must be ⟂ up_W; at most 32
/// steps).
WallConfig ParseWallConfig(const nlohmann::json& j, const std::string& source = "");
nlohmann::json ToJson(const WallConfig& c);

class WallScene final : public Scene {
 public:
  static constexpr int kMaxSteps = 32;
  /// Colgate check on k_s_Npm / b_s_Nspm; throws core::InputError.
  WallScene(const WallConfig& config, const DeviceLimits& device, const std::string& source = "");
  const char* Name() const noexcept override { return "wall"; }
  void Reset() noexcept override;
  /// Real-time safe.
  void Update(const SceneInput& in, SceneOutput& out) noexcept override;

 private:
  WallConfig config_;
  DeviceLimits device_;
  double heights_[kMaxSteps] = {};
  int n_steps_ = 0;
  bool in_contact_ = false;
  double n_s_ = 0.0, n_h_ = 1.0;  ///< last contact normal in (run, up) coordinates
};

}  // namespace hvt::scenes
