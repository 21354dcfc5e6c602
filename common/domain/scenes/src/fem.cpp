#include "hvt/scenes/fem.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "hvt/core/error.hpp"

namespace hvt::scenes::fem {

Eigen::Matrix3d PlaneStressMatrix(double E, double nu) {
  Eigen::Matrix3d D;
  D << 1.0, nu, 0.0, nu, 1.0, 0.0, 0.0, 0.0, 0.5 * (1.0 - nu);
  return E / (1.0 - nu * nu) * D;  // eq. 2.7
}

Eigen::Vector4d ShapeFunctions(double xi, double eta) {
  return 0.25 * Eigen::Vector4d((1 - xi) * (1 - eta), (1 + xi) * (1 - eta),   // eq. 2.8–2.9
                                (1 + xi) * (1 + eta), (1 - xi) * (1 + eta));  // eq. 2.10–2.11
}

Eigen::Matrix<double, 2, 4> ShapeDerivatives(double xi, double eta) {
  Eigen::Matrix<double, 2, 4> d;
  d << -(1 - eta), (1 - eta), (1 + eta), -(1 + eta),  //
      -(1 - xi), -(1 + xi), (1 + xi), (1 - xi);
  return 0.25 * d;
}

Eigen::Matrix2d Jacobian(const Eigen::Matrix<double, 4, 2>& xy, double xi, double eta) {
  return ShapeDerivatives(xi, eta) * xy;  // eq. 2.12: [∂x/∂ξ ∂y/∂ξ; ∂x/∂η ∂y/∂η]
}

Eigen::Matrix<double, 3, 8> StrainDisplacement(const Eigen::Matrix<double, 4, 2>& xy, double xi,
                                               double eta, double* det_j) {
  const Eigen::Matrix2d J = Jacobian(xy, xi, eta);
  const double det = J.determinant();
  if (!(det > 0.0)) {
    throw core::InputError("FEM mesh: element is degenerate or not counter-clockwise (det J = " +
                           std::to_string(det) + ")");
  }
  const Eigen::Matrix<double, 2, 4> dN_dxy = J.inverse() * ShapeDerivatives(xi, eta);  // eq. 2.16
  Eigen::Matrix<double, 3, 8> B = Eigen::Matrix<double, 3, 8>::Zero();
  for (int i = 0; i < 4; ++i) {  // eq. 2.17
    B(0, 2 * i) = dN_dxy(0, i);
    B(1, 2 * i + 1) = dN_dxy(1, i);
    B(2, 2 * i) = dN_dxy(1, i);
    B(2, 2 * i + 1) = dN_dxy(0, i);
  }
  if (det_j != nullptr) *det_j = det;
  return B;
}

Eigen::Matrix<double, 8, 8> ElementStiffness(const Eigen::Matrix<double, 4, 2>& xy,
                                             const PlaneStressMaterial& m) {
  const Eigen::Matrix3d E = PlaneStressMatrix(m.E_Pa, m.nu);
  const double g = 1.0 / std::sqrt(3.0);
  const double pts[4][2] = {{-g, -g}, {g, -g}, {g, g}, {-g, g}};  // Table 2.1, w_p = 1
  Eigen::Matrix<double, 8, 8> K = Eigen::Matrix<double, 8, 8>::Zero();
  for (const auto& p : pts) {
    double det = 0.0;
    const Eigen::Matrix<double, 3, 8> B = StrainDisplacement(xy, p[0], p[1], &det);
    K += det * B.transpose() * E * B;  // eq. 2.19
  }
  return m.thickness_m * K;
}

QuadMesh MakeRectangleMesh(double length_m, double width_m, int nx, int ny) {
  if (!(length_m > 0.0) || !(width_m > 0.0) || nx < 1 || ny < 1) {
    throw core::InputError("FEM mesh: length, width must be > 0 and element counts >= 1");
  }
  QuadMesh mesh;
  for (int ix = 0; ix <= nx; ++ix) {
    for (int iy = 0; iy <= ny; ++iy) {
      mesh.nodes.emplace_back(length_m * ix / nx, -0.5 * width_m + width_m * iy / ny);
    }
  }
  for (int ix = 0; ix < nx; ++ix) {
    for (int iy = 0; iy < ny; ++iy) {
      mesh.elements.push_back({RectangleNode(ix, iy, ny), RectangleNode(ix + 1, iy, ny),
                               RectangleNode(ix + 1, iy + 1, ny), RectangleNode(ix, iy + 1, ny)});
    }
  }
  return mesh;
}

Eigen::SparseMatrix<double> AssembleGlobalStiffness(const QuadMesh& mesh,
                                                    const PlaneStressMaterial& m) {
  const int n = static_cast<int>(2 * mesh.nodes.size());
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(mesh.elements.size() * 64);
  for (const auto& el : mesh.elements) {
    Eigen::Matrix<double, 4, 2> xy;
    for (int i = 0; i < 4; ++i) {
      if (el[i] < 0 || el[i] >= static_cast<int>(mesh.nodes.size())) {
        throw core::InputError("FEM mesh: element refers to a node that does not exist");
      }
      xy.row(i) = mesh.nodes[static_cast<size_t>(el[i])].transpose();
    }
    const Eigen::Matrix<double, 8, 8> Ke = ElementStiffness(xy, m);
    for (int a = 0; a < 8; ++a) {
      for (int b = 0; b < 8; ++b) {
        trip.emplace_back(2 * el[a / 2] + a % 2, 2 * el[b / 2] + b % 2, Ke(a, b));
      }
    }
  }
  Eigen::SparseMatrix<double> K(n, n);
  K.setFromTriplets(trip.begin(), trip.end());  // sums duplicates: the assembly
  return K;
}

void BandedCholesky::Factor(const Eigen::SparseMatrix<double>& A) {
  if (A.rows() != A.cols()) throw core::InputError("banded Cholesky: matrix is not square");
  n_ = static_cast<int>(A.rows());
  bw_ = 0;
  for (int k = 0; k < A.outerSize(); ++k) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it) {
      if (it.value() != 0.0) bw_ = std::max(bw_, static_cast<int>(std::abs(it.row() - it.col())));
    }
  }
  band_.assign(static_cast<size_t>(n_) * (bw_ + 1), 0.0);
  for (int k = 0; k < A.outerSize(); ++k) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it) {
      const int i = static_cast<int>(it.row()), j = static_cast<int>(it.col());
      if (j <= i) L(i, j) = it.value();  // lower triangle of A, then factored in place
    }
  }
  for (int i = 0; i < n_; ++i) {  // Cholesky–Banachiewicz within the band
    for (int j = std::max(0, i - bw_); j <= i; ++j) {
      double s = L(i, j);
      for (int k = std::max(0, i - bw_); k < j; ++k) s -= L(i, k) * L(j, k);
      if (i == j) {
        if (!(s > 0.0)) {
          throw core::InputError("FEM: stiffness matrix is not positive definite at DOF " +
                                 std::to_string(i) +
                                 " (missing or insufficient boundary conditions)");
        }
        L(i, i) = std::sqrt(s);
      } else {
        L(i, j) = s / L(j, j);
      }
    }
  }
}

void BandedCholesky::SolveInPlace(double* x) const noexcept {
  const int w = bw_ + 1;
  for (int i = 0; i < n_; ++i) {  // L y = b
    const double* row = &band_[static_cast<size_t>(i) * w];
    double s = x[i];
    for (int k = std::max(0, i - bw_); k < i; ++k) s -= row[k - i + bw_] * x[k];
    x[i] = s / row[bw_];
  }
  for (int i = n_ - 1; i >= 0; --i) {  // Lᵀ x = y
    double s = x[i];
    const int kmax = std::min(n_ - 1, i + bw_);
    for (int k = i + 1; k <= kmax; ++k)
      s -= band_[static_cast<size_t>(k) * w + (i - k + bw_)] * x[k];
    x[i] = s / band_[static_cast<size_t>(i) * w + bw_];
  }
}

FemModel::FemModel(QuadMesh mesh, const PlaneStressMaterial& material, std::vector<int> fixed)
    : mesh_(std::move(mesh)) {
  K_ = AssembleGlobalStiffness(mesh_, material);
  const int n = num_dofs();
  std::vector<int> full_to_free(static_cast<size_t>(n), 0);
  for (int d : fixed) {
    if (d < 0 || d >= n)
      throw core::InputError("FEM: fixed DOF " + std::to_string(d) + " out of range");
    full_to_free[static_cast<size_t>(d)] = -1;
  }
  for (int d = 0; d < n; ++d) {
    if (full_to_free[static_cast<size_t>(d)] == 0) {
      full_to_free[static_cast<size_t>(d)] = static_cast<int>(free_to_full_.size());
      free_to_full_.push_back(d);
    } else {
      full_to_free[static_cast<size_t>(d)] = -1;
    }
  }
  // Reduced stiffness: rows/columns of the free DOFs (u = 0 on the fixed ones).
  std::vector<Eigen::Triplet<double>> trip;
  for (int k = 0; k < K_.outerSize(); ++k) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(K_, k); it; ++it) {
      const int r = full_to_free[static_cast<size_t>(it.row())];
      const int c = full_to_free[static_cast<size_t>(it.col())];
      if (r >= 0 && c >= 0) trip.emplace_back(r, c, it.value());
    }
  }
  const int nf = static_cast<int>(free_to_full_.size());
  Eigen::SparseMatrix<double> Kr(nf, nf);
  Kr.setFromTriplets(trip.begin(), trip.end());
  chol_.Factor(Kr);
}

void FemModel::Solve(const Eigen::VectorXd& f, Eigen::VectorXd& u,
                     Eigen::VectorXd& scratch) const noexcept {
  const int nf = num_free_dofs();
  for (int r = 0; r < nf; ++r) scratch[r] = f[free_to_full_[static_cast<size_t>(r)]];
  chol_.SolveInPlace(scratch.data());
  u.setZero();
  for (int r = 0; r < nf; ++r) u[free_to_full_[static_cast<size_t>(r)]] = scratch[r];
}

}  // namespace hvt::scenes::fem
