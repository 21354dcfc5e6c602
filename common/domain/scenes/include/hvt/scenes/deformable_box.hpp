#pragma once
/// Deformable box (thesis §2.2.3 eq. 2.5–2.6, App. B.2): the box's top surface is a
/// mass–spring network of n×n nodes. Each node i obeys
///   m_i r̈_i + d_i ṙ_i = Σ_j f_ij + f_i^e + f_i^u                              (eq. 2.6)
/// with f_ij structural (and optionally shear) springs to its neighbours, f_i^u = −k^u (r_i − r_i0)
/// the spring to its rest position and f_i^e = k_vc·x_i the virtual-coupling force of the sphere
/// avatar (x_i the node's penetration into the sphere, App. B.2). Integration: one-step explicit
/// Euler in its semi-implicit (symplectic) form, v += dt/m·F(r, v); r += dt·v — forward Euler
/// gains energy on every undamped spring mode, the symplectic form is stable for ω·dt < 2.
/// The user feels −Σ f_i^e (impedance). Geometry, springs and rest state are an immutable model
/// shared read-only; node positions/velocities are per-instance (per user).
/// SceneOutput::state: number of nodes touched; progress_m: deepest node displacement.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hvt/scenes/device_limits.hpp"
#include "hvt/scenes/scene.hpp"

namespace hvt::scenes {

struct DeformableBoxConfig {
  double size_m = 0.10;                                ///< edge of the (square) top surface
  int nodes_per_side = 11;                             ///< n (n×n nodes; 1 cm spacing by default)
  Eigen::Vector3d origin_W = Eigen::Vector3d::Zero();  ///< centre of the top surface at rest
  double node_mass_kg = 0.01;                          ///< m_i
  double node_damping_Nspm = 0.5;                      ///< d_i
  double anchor_k_Npm = 50.0;                          ///< k^u (to the rest position)
  double spring_k_Npm = 100.0;                         ///< neighbour springs
  bool shear_springs = true;                           ///< diagonal neighbours too
  double avatar_radius_m = 0.015;                      ///< sphere avatar
  double k_vc_Npm = 500.0;                             ///< virtual coupling per node, f^e = k_vc·x
  int substeps = 1;                                    ///< Euler steps per haptic tick
};

/// Throws core::InputError naming `source` and the field. Also rejects parameter sets whose
/// symplectic Euler step is unstable (ω_max·dt ≥ 2, named fields node_mass_kg/substeps).
DeformableBoxConfig ParseDeformableBoxConfig(const nlohmann::json& j,
                                             const std::string& source = "");
nlohmann::json ToJson(const DeformableBoxConfig& c);

class DeformableBoxScene final : public Scene {
 public:
  /// Builds the network (allocates), checks integrator stability for the device's haptic
  /// period and Colgate's condition for K_max = k_vc × (most nodes inside the sphere);
  /// throws core::InputError.
  DeformableBoxScene(const DeformableBoxConfig& config, const DeviceLimits& device,
                     const std::string& source = "");
  const char* Name() const noexcept override { return "box"; }
  void Reset() noexcept override;
  /// Real-time safe: fixed-size Eigen math on preallocated vectors.
  void Update(const SceneInput& in, SceneOutput& out) noexcept override;

  /// Current node positions (world) — for viewers; read from the haptic thread or a copy.
  const std::vector<Eigen::Vector3d>& node_positions() const noexcept { return r_; }
  /// Largest |r_i − r_i0| [m].
  double MaxDisplacement() const noexcept;
  /// Energy stored in springs, node motion and coupling [J].
  double last_energy_J() const noexcept { return energy_J_; }

  struct Model {
    std::vector<Eigen::Vector3d> rest_W;
    struct Spring {
      int i, j;
      double rest_m;
    };
    std::vector<Spring> springs;
    double k_max_Npm = 0.0;  ///< for the Colgate check
  };

 private:
  DeformableBoxConfig config_;
  DeviceLimits device_;
  std::shared_ptr<const Model> model_;
  std::vector<Eigen::Vector3d> r_, v_, f_;
  double energy_J_ = 0.0;
};

}  // namespace hvt::scenes
