#pragma once
/// The regression problem of thesis §3.3.2: y = X θ with X = [ẍ ẋ x 1] (or any
/// subset / other recorded columns), y = measured force, and numerically sound least squares
/// (3.21) without an explicit inverse.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "hvt/core/error.hpp"
#include "hvt/identification/csv.hpp"
#include "hvt/identification/signals.hpp"

namespace hvt::identification {

/// Regressor names with a meaning. Any other name is read from a CSV column as it is.
inline constexpr const char* kAcceleration = "xdd";
inline constexpr const char* kVelocity = "xd";
inline constexpr const char* kPosition = "x";
inline constexpr const char* kConstant = "1";
/// Regressors per model: the fixed-size maximum used by the fast paths (m, d, k, f0).
inline constexpr int kMaxRegressors = 4;

/// A least-squares problem that is singular (rank deficient). Derives from InputError because it
/// is always caused by the data (e.g. a regressor constant over a local dataset).
class SingularDataError : public core::InputError {
 public:
  using core::InputError::InputError;
};

/// Progress report: stage name, items done, items total. May be empty.
using ProgressFn = std::function<void(const std::string& stage, int done, int total)>;

/// How a trial becomes a regression problem.
struct RegressionConfig {
  std::string output_column = "f";  ///< y, measured force [N]
  std::vector<std::string> regressors = {"xdd", "xd", "x", "1"};
  std::string time_column = "t";      ///< [s], needed to derive xd / xdd
  std::string position_column = "x";  ///< [m], source of xd / xdd if missing
  DerivativeConfig derivative;        ///< low-pass differentiator
};

/// X, y and the signals switching conditions are read from. Rows are samples in time order.
struct Regression {
  std::string source;              ///< file name for messages
  std::vector<std::string> names;  ///< regressor names, one per column of X
  Eigen::MatrixXd X;               ///< n × p regression matrix
  Eigen::VectorXd y;               ///< n measured outputs
  Eigen::VectorXd t;               ///< n times [s] (empty if the table has none)
  Eigen::VectorXd position;        ///< n positions (empty if none)
  Eigen::VectorXd velocity;        ///< n velocities, recorded or derived (empty if none)
  std::vector<bool> derived;       ///< per regressor: true if derived, not read

  Eigen::Index rows() const { return X.rows(); }
  Eigen::Index cols() const { return X.cols(); }
  /// Column index of `name` or -1.
  int Find(const std::string& name) const;
  /// Index of the constant regressor "1" or -1.
  int ConstantIndex() const { return Find(kConstant); }
};

/// Builds X and y from a table. `xd` / `xdd` missing from the table are derived from the position
/// column (or `xdd` from a recorded `xd`) with `t`; "1" is the constant. Throws core::InputError
/// naming the file and column for: no or duplicate regressors, more than kMaxRegressors, a missing
/// output/regressor/time/position column, non-increasing time (naming the row).
[[nodiscard]] Regression BuildRegression(const CsvTable& table, const RegressionConfig& config);

/// Sufficient statistics of a (weighted) dataset: XᵀX, Xᵀy, yᵀy and the sample count/weight.
/// Fixed maximum size: never allocates.
struct NormalEquations {
  using Mat =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRegressors, kMaxRegressors>;
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRegressors, 1>;
  Mat xtx;
  Vec xty;
  double yty = 0.0;
  double weight = 0.0;  ///< Σ w (the sample count when unweighted)

  explicit NormalEquations(int p = 0) : xtx(Mat::Zero(p, p)), xty(Vec::Zero(p)) {}
  void Add(const double* x, double y, double w = 1.0);
};

/// Result of a least-squares solve.
struct LsSolution {
  NormalEquations::Vec theta;
  double sse = 0.0;  ///< residual sum of squares eᵀe
  bool ok = false;   ///< false: rank deficient, `weakest` names the column
  int weakest = -1;  ///< column most nearly collinear with the others
};

/// Solves the normal equations by a pivoted LDLᵀ of the Jacobi-scaled XᵀX (3.21 without an
/// inverse). Rank deficient when the smallest scaled pivot is below `rcond`; then ok = false.
/// eᵀe = yᵀy − θᵀXᵀy (clamped at 0). Real-time safe (no allocation).
[[nodiscard]] LsSolution SolveNormalEquations(const NormalEquations& ne,
                                              double rcond = 1e-10) noexcept;

/// θ = argmin ‖y − Xθ‖ by column-pivoted Householder QR on the column-scaled X. Throws
/// SingularDataError naming the column (from `names`) and `what` if X is rank deficient.
[[nodiscard]] Eigen::VectorXd SolveLeastSquares(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                                const std::vector<std::string>& names,
                                                const std::string& what);

}  // namespace hvt::identification
