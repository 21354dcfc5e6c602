#include "hvt/identification/regression.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "hvt/identification/record.hpp"

namespace hvt::identification {
namespace {

using core::InputError;

Eigen::VectorXd ToVector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& e : v) s += (s.empty() ? "" : ",") + e;
  return s;
}

}  // namespace

int Regression::Find(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

namespace {

void CheckRegressorNames(const std::string& src, const std::vector<std::string>& regressors) {
  if (regressors.empty()) {
    throw InputError(src + ": no regressors given (accepted: xdd, xd, x, 1 or column names)");
  }
  if (static_cast<int>(regressors.size()) > kMaxRegressors) {
    throw InputError(src + ": " + std::to_string(regressors.size()) + " regressors given (" +
                     Join(regressors) + "), at most " + std::to_string(kMaxRegressors) +
                     " are supported");
  }
  for (std::size_t i = 0; i < regressors.size(); ++i) {
    if (regressors[i].empty()) throw InputError(src + ": empty regressor name");
    for (std::size_t j = 0; j < i; ++j) {
      if (regressors[i] == regressors[j]) {
        throw InputError(src + ": regressor '" + regressors[i] + "' given twice");
      }
    }
  }
}

// What is missing from the file, derived once from x and t (the time and position columns).
class Derivation {
 public:
  Derivation(const Regression& r, const RegressionConfig& config) : r_(r), config_(config) {}

  void NeedTime(const std::string& what) const {
    if (r_.t.size() == 0) {
      throw InputError(r_.source + ": missing column '" + config_.time_column +
                       "' (needed to derive '" + what + "', which is not in the file)");
    }
  }

  const Derivatives& FromX(const std::string& what) {
    if (!have_from_x_) {
      NeedTime(what);
      if (r_.position.size() == 0) {
        throw InputError(r_.source + ": missing column '" + config_.position_column +
                         "' (needed to derive '" + what + "', which is not in the file)");
      }
      from_x_ = DifferentiateLocalQuadratic(r_.t, r_.position, config_.derivative, r_.source);
      have_from_x_ = true;
    }
    return from_x_;
  }

 private:
  const Regression& r_;
  const RegressionConfig& config_;
  Derivatives from_x_;
  bool have_from_x_ = false;
};

// Column c of X: the constant, the file's column, or ẋ / ẍ derived (r->derived[c]).
void FillColumn(const CsvTable& table, const RegressionConfig& config, std::size_t c,
                Derivation* derivation, Regression* r) {
  const std::string& name = r->names[c];
  const auto col = static_cast<Eigen::Index>(c);
  if (name == kConstant) {
    r->X.col(col).setOnes();
  } else if (table.Find(name) >= 0) {
    r->X.col(col) = ToVector(table.Column(name));
  } else if (name == kVelocity) {
    r->X.col(col) = derivation->FromX(name).velocity;
    r->derived[c] = true;
  } else if (name == kAcceleration) {
    if (r->position.size() > 0) {
      r->X.col(col) = derivation->FromX(name).acceleration;
    } else if (table.Find(kVelocity) >= 0) {
      derivation->NeedTime(name);
      r->X.col(col) =
          DifferentiateLocalQuadratic(r->t, r->velocity, config.derivative, table.source).velocity;
    } else {
      throw InputError(table.source + ": missing column '" + config.position_column +
                       "' (needed to derive 'xdd', which is not in the file)");
    }
    r->derived[c] = true;
  } else {
    table.Column(name);  // throws naming the missing column
  }
}

}  // namespace

Regression BuildRegression(const CsvTable& table, const RegressionConfig& config) {
  const std::string& src = table.source;
  CheckRegressorNames(src, config.regressors);
  Regression r;
  r.source = src;
  r.names = config.regressors;
  const auto n = static_cast<Eigen::Index>(table.rows());
  r.y = ToVector(table.Column(config.output_column));
  if (table.Find(config.time_column) >= 0) {
    CheckTimeInSeconds(table.Column(config.time_column), src, config.time_column);
    r.t = ToVector(table.Column(config.time_column));
    CheckStrictlyIncreasing(r.t, src, config.time_column);
  }
  if (table.Find(config.position_column) >= 0) {
    r.position = ToVector(table.Column(config.position_column));
  }
  if (table.Find(kVelocity) >= 0) r.velocity = ToVector(table.Column(kVelocity));

  // Derive what is missing, once.
  Derivation derivation(r, config);
  const bool wants_velocity = std::find(r.names.begin(), r.names.end(), kVelocity) != r.names.end();
  if (r.velocity.size() == 0 && (wants_velocity || r.position.size() > 0) && r.t.size() >= 3 &&
      r.position.size() > 0) {
    r.velocity = derivation.FromX(kVelocity).velocity;
  }
  r.X.resize(n, static_cast<Eigen::Index>(r.names.size()));
  r.derived.assign(r.names.size(), false);
  for (std::size_t c = 0; c < r.names.size(); ++c) FillColumn(table, config, c, &derivation, &r);
  return r;
}

void NormalEquations::Add(const double* x, double y, double w) {
  const auto p = xtx.rows();
  for (Eigen::Index i = 0; i < p; ++i) {
    const double wxi = w * x[i];
    for (Eigen::Index j = 0; j < p; ++j) xtx(i, j) += wxi * x[j];
    xty[i] += wxi * y;
  }
  yty += w * y * y;
  weight += w;
}

LsSolution SolveNormalEquations(const NormalEquations& ne, double rcond) noexcept {
  LsSolution s;
  const auto p = ne.xtx.rows();
  s.theta = NormalEquations::Vec::Zero(p);
  if (p == 0) {
    s.ok = true;
    s.sse = ne.yty;
    return s;
  }
  // Jacobi scaling D⁻¹ XᵀX D⁻¹ has a unit diagonal, so pivots compare to 1.
  NormalEquations::Vec dinv(p);
  for (Eigen::Index i = 0; i < p; ++i) {
    const double d = ne.xtx(i, i);
    if (!(d > 0.0) || !std::isfinite(d)) {
      s.weakest = static_cast<int>(i);
      return s;
    }
    dinv[i] = 1.0 / std::sqrt(d);
  }
  const NormalEquations::Mat a = dinv.asDiagonal() * ne.xtx * dinv.asDiagonal();
  const Eigen::LDLT<NormalEquations::Mat> ldlt(a);
  const auto diag = ldlt.vectorD();
  double dmin = diag.cwiseAbs().minCoeff();
  if (!(dmin > rcond) || ldlt.info() != Eigen::Success) {
    // The pivot that collapsed belongs to the column permuted last among the small ones.
    Eigen::Index imin = 0;
    diag.cwiseAbs().minCoeff(&imin);
    // Position i of the pivoted matrix holds original column idx[i].
    int idx[kMaxRegressors] = {0, 1, 2, 3};
    const auto& tr = ldlt.transpositionsP();
    for (Eigen::Index k = 0; k < p; ++k) std::swap(idx[k], idx[tr.indices()[k]]);
    s.weakest = idx[imin];
    return s;
  }
  const NormalEquations::Vec b = dinv.asDiagonal() * ne.xty;
  s.theta = dinv.asDiagonal() * ldlt.solve(b);
  s.sse = std::max(0.0, ne.yty - s.theta.dot(ne.xty));
  s.ok = std::isfinite(s.sse) && s.theta.allFinite();
  return s;
}

Eigen::VectorXd SolveLeastSquares(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                  const std::vector<std::string>& names, const std::string& what) {
  const Eigen::Index p = X.cols();
  if (X.rows() < p) {
    throw SingularDataError(what + ": " + std::to_string(X.rows()) + " samples for " +
                            std::to_string(p) + " regressors");
  }
  Eigen::VectorXd scale(p);
  for (Eigen::Index c = 0; c < p; ++c) {
    const double nrm = X.col(c).norm();
    scale[c] = nrm > 0.0 ? 1.0 / nrm : 0.0;
    if (!(nrm > 0.0)) {
      throw SingularDataError(what + ": regressor '" + names[static_cast<std::size_t>(c)] +
                              "' is zero on all samples");
    }
  }
  const Eigen::MatrixXd xs = X * scale.asDiagonal();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(xs);
  qr.setThreshold(1e-10);
  if (qr.rank() < p) {
    const int weakest = qr.colsPermutation().indices()[p - 1];
    throw SingularDataError(what + ": regressor '" + names[static_cast<std::size_t>(weakest)] +
                            "' is (nearly) collinear with the others; the data cannot identify "
                            "its coefficient");
  }
  return scale.asDiagonal() * qr.solve(y);
}

}  // namespace hvt::identification
