#pragma once
/// Saw blade (thesis App. B.1, §2.2.3): the TOOL deforms, not the object. The blade is a
/// plane-stress FE model of 4-node quadrilaterals (fem.hpp), clamped at its root in the
/// device's end-effector. Its plane is spanned by `length_axis_T` (root → tip) and
/// `width_axis_T` in the tool frame; out-of-plane the blade is rigid (plane stress carries only
/// in-plane loads).
///
/// One tip node (default: the upper corner of the free end, as in Fig. B.1) meets the object, a
/// half-space (a configured plane, or the latest Contact's entry point and normal when
/// use_contact_info is set). Virtual coupling (App. B.1.2): the object pushes the tip with
/// f = k_c·x + b_c·ẋ (b_c only while entering), x the penetration of the *deformed* tip. With the
/// tip compliance c_nn along the normal (precomputed by two solves at construction) the series
/// spring gives f = (k_c·x₀ + b_c·ẋ)/(1 + k_c·c_nn), x₀ the penetration of the undeformed tip.
/// Every tick the full nodal displacement u = K_g⁻¹·f is solved by back-substitution on the
/// banded Cholesky factor computed once at construction (no explicit inverse, no allocation).
/// The handle feels f (impedance). SceneOutput::deflection_W = tip deflection.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "hvt/scenes/device_limits.hpp"
#include "hvt/scenes/fem.hpp"
#include "hvt/scenes/scene.hpp"

namespace hvt::scenes {

struct SawBladeConfig {
  double length_m = 0.10;      ///< blade length, root (clamped) to tip
  double width_m = 0.02;       ///< blade width
  double thickness_m = 0.001;  ///< plate thickness t
  int elements_length = 40;    ///< elements along the length
  int elements_width = 5;      ///< elements across the width (default 40 × 5 = 200)
  double E_Pa = 200e9;         ///< Young's modulus (steel, project default)
  double nu = 0.3;             ///< Poisson's ratio
  int tip_node_iy = 5;         ///< loaded node at the free end: 0 … elements_width
  Eigen::Vector3d length_axis_T = Eigen::Vector3d::UnitZ();  ///< root → tip, tool frame
  Eigen::Vector3d width_axis_T = Eigen::Vector3d::UnitX();   ///< across the blade, tool frame
  double k_c_Npm = 20000.0;  ///< virtual coupling stiffness to the object [N/m]
  double b_c_Nspm = 50.0;    ///< virtual coupling damping (entering only) [Ns/m]
  Eigen::Vector3d object_point_W = Eigen::Vector3d::Zero();    ///< a point on the object plane
  Eigen::Vector3d object_normal_W = Eigen::Vector3d::UnitZ();  ///< outward normal (unit)
  bool use_contact_info = false;  ///< take the plane from SceneInput::contact when in contact
};

/// Throws core::InputError naming `source` and the field (axes must be perpendicular;
/// tip_node_iy ≤ elements_width).
SawBladeConfig ParseSawBladeConfig(const nlohmann::json& j, const std::string& source = "");
nlohmann::json ToJson(const SawBladeConfig& c);

/// The immutable, shareable part: mesh, factorised stiffness, tip compliance.
struct SawBladeModel {
  std::unique_ptr<fem::FemModel> fem;
  int tip_node = 0;
  Eigen::Matrix2d tip_compliance = Eigen::Matrix2d::Zero();  ///< [m/N], blade (length, width)
};
/// Builds the model (allocates, factorises); throws core::InputError.
std::shared_ptr<const SawBladeModel> BuildSawBladeModel(const SawBladeConfig& c);

class SawBladeScene final : public Scene {
 public:
  /// Builds (or shares) the model; Colgate check on k_c_Npm / b_c_Nspm. Throws
  /// core::InputError.
  SawBladeScene(const SawBladeConfig& config, const DeviceLimits& device,
                const std::string& source = "",
                std::shared_ptr<const SawBladeModel> model = nullptr);
  const char* Name() const noexcept override { return "saw"; }
  void Reset() noexcept override;
  /// Real-time safe (one banded back-substitution).
  void Update(const SceneInput& in, SceneOutput& out) noexcept override;

  /// Nodal displacements of the last Update, [u_x1 u_y1 …] in blade coordinates (x along the
  /// length, y across) [m]; clamped nodes are 0.
  const Eigen::VectorXd& nodal_displacements() const noexcept { return u_; }
  /// Tip node displacement in blade coordinates [m].
  Eigen::Vector2d tip_deflection() const noexcept;
  const std::shared_ptr<const SawBladeModel>& model() const noexcept { return model_; }

 private:
  SawBladeConfig config_;
  DeviceLimits device_;
  std::shared_ptr<const SawBladeModel> model_;
  Eigen::VectorXd f_, u_, scratch_;
  Eigen::Vector3d tip_T_ = Eigen::Vector3d::Zero();  ///< undeformed tip in the tool frame
  bool in_contact_ = false;
};

}  // namespace hvt::scenes
