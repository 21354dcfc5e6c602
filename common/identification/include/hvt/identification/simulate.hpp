#pragma once
/// Running a trainer model forward (SPEC §6, thesis §4.3): along a reference velocity profile
/// the model integrates the position, switches state when a position threshold is crossed and
/// outputs the trainer force f_t of the active impedance.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "hvt/identification/csv.hpp"
#include "hvt/identification/model.hpp"

namespace hvt::identification {

/// The reference trajectory. `position` and `acceleration` may be empty: the position is then
/// integrated from model.initial_position (trapezoid rule), the acceleration derived from the
/// velocity with the model's differentiator. `extra` holds any other regressor by name.
struct SimulationInput {
  Eigen::VectorXd t;             ///< [s], strictly increasing
  Eigen::VectorXd velocity;      ///< [m/s]
  Eigen::VectorXd position;      ///< [m] or empty
  Eigen::VectorXd acceleration;  ///< [m/s²] or empty
  std::map<std::string, Eigen::VectorXd> extra;
};

struct SimulationResult {
  Eigen::VectorXd position, velocity, acceleration, force;  ///< force f_t [N]
  std::vector<int> state;
};

/// A trainer model stepped one sample at a time, e.g. inside the 1 kHz haptic loop (SPEC §6,
/// thesis §4.3: the model runs along v_t,ref and yields f_t). Lifecycle: Configure() may
/// allocate and throw; Reset() and Step() are real-time safe (no allocation, no locks, never
/// throw).
class TrainerModelRunner {
 public:
  /// Copies the model. Throws core::InputError if it has no states, more than kMaxRegressors
  /// regressors, or a regressor other than xdd, xd, x, 1 (those need a caller-provided signal).
  void Configure(const Model& model);
  /// Back to the initial state at position x0 [m]. Real-time safe.
  void Reset(double x0) noexcept;
  /// Advances by dt [s] with velocity v [m/s] and acceleration a [m/s²] (trapezoidal position
  /// integration, from the previous step's velocity), follows a crossed position threshold and
  /// returns the force f_t [N] of the active state. Real-time safe.
  double Step(double dt, double v, double a) noexcept;
  /// Evaluates the force at a measured position x instead of the integrated one. Real-time safe.
  double StepAt(double x, double v, double a) noexcept;
  int state() const noexcept { return state_; }
  double position() const noexcept { return x_; }

 private:
  void Switch() noexcept;
  double Force(double v, double a) const noexcept;
  Model model_;
  int kind_[kMaxRegressors] = {0, 0, 0, 0};  // 0 const, 1 x, 2 xd, 3 xdd
  int state_ = 0;
  double x_ = 0.0, v_prev_ = 0.0;
  bool first_ = true;
};

/// Runs the model. Starts in model.initial_state; a state with a position condition is left for
/// its target when x crosses the threshold in the condition's direction. Throws core::InputError
/// for mismatched lengths, non-increasing time, or a regressor the input does not provide.
SimulationResult Simulate(const Model& model, const SimulationInput& input);

/// Reads a SimulationInput from a table: time `time_column`, velocity `velocity_column`, and the
/// optional columns `position_column`, "xdd" and any non-standard regressor of the model.
/// Throws core::InputError naming the file and column.
SimulationInput SimulationInputFromCsv(const CsvTable& table, const Model& model,
                                       const std::string& time_column = "t",
                                       const std::string& velocity_column = "xd",
                                       const std::string& position_column = "x");

/// The same impedances in another order (thesis §3.5.2: the button-1 trainer reused for buttons
/// whose layers come in another order). `order[m]` is the old state that becomes state m; the
/// model must be a left-to-right chain of position conditions 0→1→…; new state m is entered at
/// the old chain's m-th threshold, and its offset f0 is recomputed so that the spring force
/// k·x + f0 is continuous there. Throws core::InputError if `order` is not a permutation, the
/// model has no constant "1" and position "x" regressors, or it is not such a chain.
Model ReorderStates(const Model& model, const std::vector<int>& order);

}  // namespace hvt::identification
