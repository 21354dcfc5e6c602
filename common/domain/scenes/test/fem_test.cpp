#include "hvt/scenes/fem.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "hvt/core/error.hpp"

namespace hvt::scenes::fem {
namespace {

TEST(Fem, ShapeFunctionsArePartitionOfUnityAndInterpolate) {
  EXPECT_NEAR(ShapeFunctions(0.3, -0.7).sum(), 1.0, 1e-15);
  EXPECT_NEAR(ShapeFunctions(-1, -1)[0], 1.0, 1e-15);
  EXPECT_NEAR(ShapeFunctions(1, 1)[2], 1.0, 1e-15);
  EXPECT_NEAR(ShapeDerivatives(0.2, 0.4).row(0).sum(), 0.0, 1e-15);
}

TEST(Fem, SquareElementJacobianIsHalfTheEdge) {  // eq. 2.13–2.15
  const double a = 0.02;
  Eigen::Matrix<double, 4, 2> xy;
  xy << 0, 0, a, 0, a, a, 0, a;
  const Eigen::Matrix2d J = Jacobian(xy, 0.1, -0.3);
  EXPECT_TRUE(J.isApprox(0.5 * a * Eigen::Matrix2d::Identity()));
  double det = 0;
  StrainDisplacement(xy, 0, 0, &det);
  EXPECT_NEAR(det, 0.25 * a * a, 1e-18);  // eq. 2.14
}

TEST(Fem, SquareElementStiffnessMatchesTheClosedForm) {
  // Classic closed form for a square bilinear plane-stress element (any edge length):
  // K(0,0) = Et/(1−ν²)·(1/2 − ν/6), K(0,1) = Et/(1−ν²)·(1/8 + ν/8), K(0,2) = Et/(1−ν²)(−1/4 −
  // ν/12).
  const double E = 200e9, nu = 0.3, t = 0.001;
  Eigen::Matrix<double, 4, 2> xy;
  xy << 0, 0, 0.5, 0, 0.5, 0.5, 0, 0.5;
  const auto K = ElementStiffness(xy, {E, nu, t});
  const double c = E * t / (1 - nu * nu);
  EXPECT_NEAR(K(0, 0), c * (0.5 - nu / 6), 1e-6 * c);
  EXPECT_NEAR(K(0, 1), c * (0.125 + nu / 8), 1e-6 * c);
  EXPECT_NEAR(K(0, 2), c * (-0.25 - nu / 12), 1e-6 * c);
  EXPECT_TRUE(K.isApprox(K.transpose()));
}

TEST(Fem, RejectsClockwiseElements) {
  Eigen::Matrix<double, 4, 2> xy;
  xy << 0, 0, 0, 1, 1, 1, 1, 0;
  EXPECT_THROW(ElementStiffness(xy, {}), core::InputError);
}

// The thesis' example (Fig. 2.7): a square of four square elements, nine nodes.
TEST(Fem, FourElementExampleHasThreeRigidBodyModes) {
  const QuadMesh mesh = MakeRectangleMesh(0.02, 0.02, 2, 2);
  ASSERT_EQ(mesh.nodes.size(), 9u);
  ASSERT_EQ(mesh.elements.size(), 4u);
  const Eigen::MatrixXd K = Eigen::MatrixXd(AssembleGlobalStiffness(mesh, {200e9, 0.3, 1.0}));
  ASSERT_EQ(K.rows(), 18);
  ASSERT_EQ(K.cols(), 18);
  EXPECT_LT((K - K.transpose()).cwiseAbs().maxCoeff(), 1e-9 * K.cwiseAbs().maxCoeff());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(K);
  const Eigen::VectorXd ev = es.eigenvalues();
  const double tol = 1e-10 * ev.cwiseAbs().maxCoeff();
  int zeros = 0;
  for (int i = 0; i < ev.size(); ++i) {
    EXPECT_GT(ev[i], -tol);  // positive semi-definite
    zeros += std::abs(ev[i]) < tol ? 1 : 0;
  }
  EXPECT_EQ(zeros, 3);  // two translations and one rotation; 2×2 Gauss has no spurious modes
}

// Uniaxial tension of the same 9-node example: the bilinear element reproduces a constant
// stress state exactly (patch test), so the tip displacement is the hand value P·L/(E·t·W).
TEST(Fem, FourElementExampleTipDeflectionInTension) {
  const double E = 200e9, nu = 0.3, t = 1e-3, a = 0.01, P = 1000.0;
  QuadMesh mesh = MakeRectangleMesh(2 * a, 2 * a, 2, 2);  // L = W = 2a
  std::vector<int> fixed;
  for (int iy = 0; iy <= 2; ++iy) fixed.push_back(2 * RectangleNode(0, iy, 2));  // u_x = 0
  fixed.push_back(2 * RectangleNode(0, 1, 2) + 1);  // u_y = 0 at mid-left: no rigid motion
  FemModel model(mesh, {E, nu, t}, fixed);
  ASSERT_EQ(model.num_dofs(), 18);
  ASSERT_EQ(model.num_free_dofs(), 14);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(18), u(18), s(14);
  f[2 * RectangleNode(2, 0, 2)] = P / 4;  // consistent nodal loads of a uniform traction
  f[2 * RectangleNode(2, 1, 2)] = P / 2;
  f[2 * RectangleNode(2, 2, 2)] = P / 4;
  model.Solve(f, u, s);
  const double sigma = P / (t * 2 * a);
  const double ux_tip = sigma / E * 2 * a;  // = P/(E t) = 5e-6 m
  const double uy_top = -nu * sigma / E * a;
  for (int iy = 0; iy <= 2; ++iy)
    EXPECT_NEAR(u[2 * RectangleNode(2, iy, 2)], ux_tip, 1e-9 * ux_tip);
  EXPECT_NEAR(u[2 * RectangleNode(2, 2, 2) + 1], uy_top, 1e-9 * std::abs(uy_top));
  EXPECT_NEAR(u[2 * RectangleNode(1, 0, 2) + 1], -uy_top, 1e-9 * std::abs(uy_top));
}

// Bending of the default saw blade (40 × 5 elements, 100 × 20 × 1 mm steel) under an edge
// load at the free end against Timoshenko's cantilever δ = PL³/(3EI) + PL/(κGA). Bilinear
// elements are slightly too stiff in bending (parasitic shear) and the fully clamped root
// adds a little stiffness: the FE result lies a few percent below the beam value.
TEST(Fem, CantileverTipDeflectionCloseToBeamTheory) {
  const double L = 0.1, W = 0.02, t = 1e-3, E = 200e9, nu = 0.3, P = 100.0;
  const int nx = 40, ny = 5;
  std::vector<int> fixed;
  for (int iy = 0; iy <= ny; ++iy) {
    fixed.push_back(2 * RectangleNode(0, iy, ny));
    fixed.push_back(2 * RectangleNode(0, iy, ny) + 1);
  }
  FemModel model(MakeRectangleMesh(L, W, nx, ny), {E, nu, t}, fixed);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(model.num_dofs()), u(model.num_dofs()),
                  s(model.num_free_dofs());
  for (int iy = 0; iy <= ny; ++iy) {
    f[2 * RectangleNode(nx, iy, ny) + 1] = (iy == 0 || iy == ny) ? P / (2 * ny) : P / ny;
  }
  model.Solve(f, u, s);
  const double I = t * W * W * W / 12, G = E / (2 * (1 + nu)), A = t * W;
  const double beam = P * L * L * L / (3 * E * I) + P * L / (5.0 / 6.0 * G * A);
  const double fe = u[2 * RectangleNode(nx, ny / 2, ny) + 1];
  EXPECT_GT(fe, 0.95 * beam) << "fe " << fe << " beam " << beam;
  EXPECT_LT(fe, 1.00 * beam) << "fe " << fe << " beam " << beam;
}

TEST(Fem, BandedCholeskyMatchesDenseLdlt) {
  const int nx = 12, ny = 3;
  std::vector<int> fixed;
  for (int iy = 0; iy <= ny; ++iy) {
    fixed.push_back(2 * RectangleNode(0, iy, ny));
    fixed.push_back(2 * RectangleNode(0, iy, ny) + 1);
  }
  FemModel model(MakeRectangleMesh(0.1, 0.02, nx, ny), {200e9, 0.3, 1e-3}, fixed);
  EXPECT_EQ(model.factor().bandwidth(), 2 * ny + 5);  // node index spread ny + 2
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  Eigen::VectorXd f(model.num_dofs()), u(model.num_dofs()), s(model.num_free_dofs());
  for (int i = 0; i < f.size(); ++i) f[i] = g(rng);
  model.Solve(f, u, s);
  // Reference: dense LDLᵀ of the reduced matrix.
  const Eigen::MatrixXd K(model.stiffness());
  std::vector<int> free;
  for (int d = 0; d < model.num_dofs(); ++d) {
    if (std::find(fixed.begin(), fixed.end(), d) == fixed.end()) free.push_back(d);
  }
  const int nf = static_cast<int>(free.size());
  Eigen::MatrixXd Kr(nf, nf);
  Eigen::VectorXd fr(nf);
  for (int i = 0; i < nf; ++i) {
    fr[i] = f[free[i]];
    for (int j = 0; j < nf; ++j) Kr(i, j) = K(free[i], free[j]);
  }
  const Eigen::VectorXd ur = Kr.ldlt().solve(fr);
  for (int i = 0; i < nf; ++i) EXPECT_NEAR(u[free[i]], ur[i], 1e-9 * ur.cwiseAbs().maxCoeff());
  for (int d : fixed) EXPECT_EQ(u[d], 0.0);
}

TEST(Fem, RefusesAModelWithoutBoundaryConditions) {
  EXPECT_THROW(FemModel(MakeRectangleMesh(0.02, 0.02, 2, 2), {}, {}), core::InputError);
}

}  // namespace
}  // namespace hvt::scenes::fem
