#pragma once
/// Plane-stress finite elements with 4-node quadrilaterals (thesis §2.2.3 eq. 2.7–2.19,
/// App. B.1). Construction-time code (element matrices, assembly, factorisation) may allocate
/// and throw; FemModel::Solve is real-time safe (back-substitution on a prefactored banded
/// Cholesky, no allocation).

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <array>
#include <vector>

namespace hvt::scenes::fem {

struct PlaneStressMaterial {
  double E_Pa = 200e9;       ///< Young's modulus E_ym (steel, project default)
  double nu = 0.3;           ///< Poisson's ratio ν
  double thickness_m = 1.0;  ///< plate thickness t (the thesis' example uses unit thickness)
};

/// Material matrix E (eq. 2.7), relating [σxx σyy σxy] to [exx eyy 2exy].
Eigen::Matrix3d PlaneStressMatrix(double E_Pa, double nu);
/// N1..N4 (eq. 2.8–2.11) at natural coordinates (ξ, η) ∈ [−1, 1]².
Eigen::Vector4d ShapeFunctions(double xi, double eta);
/// Row 0: ∂N_i/∂ξ, row 1: ∂N_i/∂η.
Eigen::Matrix<double, 2, 4> ShapeDerivatives(double xi, double eta);
/// Jacobian (eq. 2.12) of an element with corner coordinates `xy` (row i = node i, counter-
/// clockwise as N1..N4).
Eigen::Matrix2d Jacobian(const Eigen::Matrix<double, 4, 2>& xy, double xi, double eta);
/// Strain–displacement matrix B(ξ, η) (eq. 2.16–2.17); det J returned in `det_j`.
/// Throws core::InputError when the element is degenerate or clockwise (det J ≤ 0).
Eigen::Matrix<double, 3, 8> StrainDisplacement(const Eigen::Matrix<double, 4, 2>& xy, double xi,
                                               double eta, double* det_j);
/// Element stiffness by 2×2 Gauss quadrature at ±1/√3, weights 1 (eq. 2.19, Table 2.1),
/// times the thickness. DOF order [u_x1 u_y1 … u_x4 u_y4].
Eigen::Matrix<double, 8, 8> ElementStiffness(const Eigen::Matrix<double, 4, 2>& xy,
                                             const PlaneStressMaterial& m);

struct QuadMesh {
  std::vector<Eigen::Vector2d> nodes;        ///< [m]
  std::vector<std::array<int, 4>> elements;  ///< node indices, counter-clockwise
};

/// A length × width rectangle from x = 0 to `length`, y = −width/2 … +width/2, nx × ny
/// elements. Node (ix, iy) has index ix·(ny+1) + iy (numbered across the width first, so the
/// stiffness matrix has a half-bandwidth of 2·ny + 5 DOFs). Throws core::InputError.
QuadMesh MakeRectangleMesh(double length_m, double width_m, int nx, int ny);
inline int RectangleNode(int ix, int iy, int ny) { return ix * (ny + 1) + iy; }

/// Global stiffness K_g (2·nodes × 2·nodes), sum of the element matrices.
Eigen::SparseMatrix<double> AssembleGlobalStiffness(const QuadMesh& mesh,
                                                    const PlaneStressMaterial& m);

/// Cholesky factorisation L·Lᵀ of a symmetric positive definite banded matrix, in band
/// storage. Factor() allocates and throws; SolveInPlace() is real-time safe.
class BandedCholesky {
 public:
  /// Throws core::InputError if A is not square or not positive definite (e.g. missing
  /// boundary conditions leave rigid-body modes).
  void Factor(const Eigen::SparseMatrix<double>& A);
  /// x ← A⁻¹ x (forward + backward substitution). `x` has size(); no allocation.
  void SolveInPlace(double* x) const noexcept;
  int size() const noexcept { return n_; }
  int bandwidth() const noexcept { return bw_; }

 private:
  double& L(int i, int j) { return band_[static_cast<size_t>(i) * (bw_ + 1) + (j - i + bw_)]; }
  double L(int i, int j) const { return band_[static_cast<size_t>(i) * (bw_ + 1) + (j - i + bw_)]; }
  int n_ = 0, bw_ = 0;
  std::vector<double> band_;
};

/// Mesh + material + Dirichlet boundary conditions (u = 0 on `fixed_dofs`) with the reduced
/// stiffness factorised once. Immutable after construction; share it between users.
class FemModel {
 public:
  /// Throws core::InputError (bad mesh, too few boundary conditions).
  FemModel(QuadMesh mesh, const PlaneStressMaterial& material, std::vector<int> fixed_dofs);

  /// u = K_g⁻¹ f on the free DOFs, u = 0 on the fixed ones. `f` and `u` have num_dofs()
  /// entries (f on fixed DOFs is ignored: the support takes it), `scratch` has
  /// num_free_dofs(). Real-time safe: no allocation.
  void Solve(const Eigen::VectorXd& f, Eigen::VectorXd& u, Eigen::VectorXd& scratch) const noexcept;

  int num_dofs() const noexcept { return static_cast<int>(2 * mesh_.nodes.size()); }
  int num_free_dofs() const noexcept { return chol_.size(); }
  const QuadMesh& mesh() const noexcept { return mesh_; }
  const Eigen::SparseMatrix<double>& stiffness() const noexcept { return K_; }
  const BandedCholesky& factor() const noexcept { return chol_; }

 private:
  QuadMesh mesh_;
  Eigen::SparseMatrix<double> K_;  ///< full K_g
  std::vector<int> free_to_full_;  ///< reduced index → full DOF
  BandedCholesky chol_;
};

}  // namespace hvt::scenes::fem
