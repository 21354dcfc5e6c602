#pragma once
/// Layered virtual push-buttons (thesis §2.5, Table 2.5).
///
/// A massless button pushed along `push_dir_W` (default world −z: the button is pressed
/// downwards; travel x = (p − origin)·push_dir). Layers are spring–dampers that are not
/// coupled — a blocking mechanism holds layer 1 once it is through, so layer 2 only moves
/// after layer 1 has travelled its full interval and layer 1 then adds its constant full-travel
/// force (its damper is blocked too). Impedance causality; f_d opposes the push.
///
/// Button 1 (Table 2.5), x in metres, ẋ = dx/dt along the push direction:
///   0 ≤ x ≤ 0.04        f = 0                                      (i = 0, free space)
///   0.04 < x ≤ 0.07     f = 500 (x − 0.04) + 50 ẋ                  (i = 1; 15 N at 7 cm)
///   0.07 < x ≤ 0.10     f = 15 + 1000 (x − 0.07) + 100 ẋ           (i = 2; 45 N at 10 cm)
///   x > 0.10            f = 45 + 50 000 (x − 0.10) + 5 000 ẋ       (i = 3, wall)
/// Button 2: the same coefficients in reverse order over the same intervals:
///   0.04 < x ≤ 0.07     f = 1000 (x − 0.04) + 100 ẋ                (i = 1; 30 N at 7 cm)
///   0.07 < x ≤ 0.10     f = 30 + 500 (x − 0.07) + 50 ẋ             (i = 2; 45 N at 10 cm)
///   x > 0.10            f = 45 + 50 000 (x − 0.10) + 5 000 ẋ       (i = 3, wall)
/// so both buttons need the same 45 N at the wall but with a soft→hard resp. hard→soft profile.
/// Button 3: one layer, f = 750 (x − 0.04) + 75 ẋ over 4–10 cm (45 N at 10 cm), then the wall.
/// A massless button can only push: f is clamped at ≥ 0 (when the finger retracts faster than
/// the damped button can return, contact is simply lost).
///
/// SceneOutput::state = the layer index i of Table 2.5 (button 3: 0, 1, 3).

#include <nlohmann/json.hpp>
#include <string>

#include "hvt/scenes/device_limits.hpp"
#include "hvt/scenes/scene.hpp"

namespace hvt::scenes {

struct PushButtonConfig {
  int button = 1;                                                ///< 1, 2 or 3 (Fig. 2.18)
  Eigen::Vector3d push_dir_W = Eigen::Vector3d(0.0, 0.0, -1.0);  ///< push direction (unit)
  Eigen::Vector3d origin_W = Eigen::Vector3d::Zero();            ///< where travel x = 0
  double free_travel_m = 0.04;                                   ///< end of layer 0 (free space)
  double layer1_end_m = 0.07;  ///< end of the first layer (buttons 1, 2)
  double wall_m = 0.10;        ///< start of the wall (i = 3)
  double k_soft_Npm = 500.0;   ///< soft layer stiffness (Table 2.5, i = 1)
  double d_soft_Nspm = 50.0;
  double k_hard_Npm = 1000.0;  ///< hard layer stiffness (Table 2.5, i = 2)
  double d_hard_Nspm = 100.0;
  double k_single_Npm = 750.0;  ///< button 3 (project default)
  double d_single_Nspm = 75.0;
  double k_wall_Npm = 50000.0;  ///< wall (Table 2.5, i = 3)
  double d_wall_Nspm = 5000.0;
};

/// Throws core::InputError naming `source` and the field; cross-check:
/// free_travel_m < layer1_end_m < wall_m.
PushButtonConfig ParsePushButtonConfig(const nlohmann::json& j, const std::string& source = "");
nlohmann::json ToJson(const PushButtonConfig& c);

class PushButtonScene final : public Scene {
 public:
  /// Runs the Colgate check (eq. 2.20) on the stiffest layer (the wall): throws
  /// core::InputError naming k_wall_Npm / d_wall_Nspm when the device cannot render it.
  PushButtonScene(const PushButtonConfig& config, const DeviceLimits& device,
                  const std::string& source = "");

  const char* Name() const noexcept override { return "buttons"; }
  void Reset() noexcept override;
  /// Real-time safe.
  void Update(const SceneInput& in, SceneOutput& out) noexcept override;

  /// Force magnitude [N] against the push at travel x [m] and travel rate xdot [m/s] (not
  /// clamped to the device), and the layer index; if `energy_J` is given, the stored energy
  /// [J] of the springs with their force saturated at the device's max_force_N (the force
  /// Update() renders). Real-time safe.
  double Force(double x_m, double xdot_mps, uint32_t* layer, double* energy_J) const noexcept;

 private:
  struct Layer {
    double start_m, end_m, k, d;
    uint32_t index;
  };
  PushButtonConfig config_;
  DeviceLimits device_;
  Layer layers_[3];   ///< the spring layers in travel order, then the wall
  int n_layers_ = 0;  ///< including the wall
  uint32_t last_layer_ = 0;
};

}  // namespace hvt::scenes
