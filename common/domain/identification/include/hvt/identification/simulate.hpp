#pragma once
/// Running a trainer model forward (thesis §4.3): along a reference velocity profile
/// the model integrates the position, switches state when a position threshold is crossed and
/// outputs the trainer force f_t of the active impedance.

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <limits>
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

/// True if the motion from `before` to `after` of the condition's variable (position or
/// velocity) crosses its threshold in its direction: rising before < threshold ≤ after,
/// falling before > threshold ≥ after (the hysteresis arms the condition: StateTracker). Being on
/// one side of the threshold is not enough (a contact state is left when the tool comes back out
/// through the wall, not whenever it is above some level). "time" and "none" conditions never
/// cross. Real-time safe.
[[nodiscard]] bool Crosses(const SwitchCondition& c, double before, double after) noexcept;

/// ŷ of `state` with each regressor clamped into the state's validity region: outside the
/// region where it was identified a state's impedance is not extrapolated (a 88 kN/m pressing
/// state run 1 mm past where it was seen commands 88 N more). Real-time safe.
[[nodiscard]] double PredictInRegion(const Model& model, int state, const double* row) noexcept;

/// The state a forward run is in, sample by sample (Simulate() and TrainerModelRunner share
/// it). A condition of the current state fires when its variable crosses the threshold (see
/// Crosses()) after the run was on the condition's own side beyond the hysteresis since it
/// entered the state (from the side seen in the data), a "time" condition when the time in the
/// state reaches the threshold — and only into a state seen near the sample's x (its row of the
/// model's PhaseGrid and the neighbouring rows, at any ẋ: a faster trial enters the same
/// layer). A run in an (x, ẋ) cell its state was never seen near, after it had been where the
/// state was seen since entering it, with no condition fired, goes to the state seen most
/// often there (and at that very x). Outside the recorded range of x and ẋ, or without a
/// grid: the bare conditions.
/// Real-time safe.
class StateTracker {
 public:
  /// Starts in `state`; the first Update() only takes its sample (no switch).
  void Reset(int state) noexcept;
  /// Starts in `state` at position x and velocity xd as if a sample had been taken there: the
  /// first Update() may switch on the motion from it.
  void Reset(int state, double x, double xd) noexcept;
  /// The sample after `dt` [s] with position x and velocity xd. Returns its state.
  int Update(const Model& model, double x, double xd, double dt) noexcept;
  int state() const noexcept { return state_; }
  double time_in_state() const noexcept { return time_in_state_; }

 private:
  void Enter(int state, double x, double xd) noexcept;
  int state_ = 0;
  bool first_ = true, confirmed_ = false;
  double time_in_state_ = 0.0, x_prev_ = 0.0, xd_prev_ = 0.0;
  double lo_[2] = {0.0, 0.0}, hi_[2] = {0.0, 0.0};  // x and xd since the state was entered
};

/// The state after a step from x_before to x_after starting in `state`: follows the first
/// crossed position condition of each state, up to num_states() hops (a chain may pass several
/// thresholds in one step). No regions, no arming: the bare thresholds. Real-time safe.
[[nodiscard]] int FollowCrossings(const Model& model, int state, double x_before,
                                  double x_after) noexcept;

/// A trainer model stepped one sample at a time, e.g. inside the 1 kHz haptic loop (thesis
/// §4.3: the model runs along v_t,ref and yields f_t). Lifecycle: Configure() may
/// allocate and throw; Reset(), SetForceLimit() and Step()/StepAt() are real-time safe (no
/// allocation, no locks, never throw).
class TrainerModelRunner {
 public:
  /// Copies the model. Throws core::InputError if it has no states, more than kMaxRegressors
  /// regressors, or a regressor other than xdd, xd, x, 1 (those need a caller-provided signal).
  /// Keeps the force limit.
  void Configure(const Model& model);
  /// Back to the initial state at position x0 [m]; clamped_count() back to 0. Real-time safe.
  void Reset(double x0) noexcept;
  /// Advances by dt [s] with velocity v [m/s] and acceleration a [m/s²] (trapezoidal position
  /// integration, from the previous step's velocity), follows the switching (StateTracker) and
  /// returns the force f_t [N] of the active state in its validity region (PredictInRegion()),
  /// clamped to ±force_limit() and, when the model has one, to its recorded force rate
  /// (Model::limits.force_rate_N_s: a step into a state of another offset is ramped, as the
  /// trainer's hand would). Real-time safe.
  double Step(double dt, double v, double a) noexcept;
  /// Evaluates the force at a measured position x instead of the integrated one; the crossing
  /// is tested from the previous position (the last StepAt/Step, or Reset's x0). dt [s] since
  /// the last step drives the time in state and the rate limit (0: neither). Real-time safe.
  double StepAt(double x, double v, double a, double dt = 0.0) noexcept;
  /// Limits |f_t| to max_abs_N [N] (the device's force limit); ≤ 0 or not finite = no limit
  /// (the default). The model's own limit from its recording (Model::limits.force_N) applies
  /// as well, whichever is lower. A NaN force (a non-finite input) becomes 0 N and is counted,
  /// with or without a limit. Real-time safe.
  void SetForceLimit(double max_abs_N) noexcept;
  double force_limit() const noexcept {
    return std::min(force_limit_N_, model_.limits.force_N > 0.0
                                        ? model_.limits.force_N
                                        : std::numeric_limits<double>::infinity());
  }
  /// Steps since Reset() whose force was clamped to the limit (report it: a clamped trainer
  /// model does not render what was identified). Real-time safe.
  uint64_t clamped_count() const noexcept { return clamped_; }
  int state() const noexcept { return state_; }
  double position() const noexcept { return x_; }
  const Model& model() const noexcept { return model_; }

 private:
  double Advance(double dt, double v, double a) noexcept;
  Model model_;
  StateTracker tracker_;
  int kind_[kMaxRegressors] = {0, 0, 0, 0};  // 0 const, 1 x, 2 xd, 3 xdd
  int state_ = 0;
  double x_ = 0.0, v_prev_ = 0.0, f_prev_ = 0.0;
  bool first_ = true;
  double force_limit_N_ = std::numeric_limits<double>::infinity();
  uint64_t clamped_ = 0;
};

/// Runs the model. Starts in model.initial_state and switches as StateTracker says; the first
/// sample stays in the initial state. The force is PredictInRegion() (no force or rate limit:
/// the batch run shows what the model identified). Throws
/// core::InputError for mismatched lengths, non-increasing time, or a regressor the input does not
/// provide.
[[nodiscard]] SimulationResult Simulate(const Model& model, const SimulationInput& input);

/// Reads a SimulationInput from a table: time `time_column`, velocity `velocity_column`, and the
/// optional columns `position_column`, "xdd" and any non-standard regressor of the model.
/// Throws core::InputError naming the file and column.
[[nodiscard]] SimulationInput SimulationInputFromCsv(const CsvTable& table, const Model& model,
                                                     const std::string& time_column = "t",
                                                     const std::string& velocity_column = "xd",
                                                     const std::string& position_column = "x");

/// The trajectory a Regression was built from, as a SimulationInput (the forward run of
/// `skillid report`): its time, velocity and position, its "xdd" column if it has one, and every
/// non-standard regressor of the model by name. Throws core::InputError naming the source if the
/// regression has no time or velocity, or lacks one of the model's non-standard regressors.
[[nodiscard]] SimulationInput SimulationInputFromRegression(const Regression& reg,
                                                            const Model& model);

/// The same impedances in another order (thesis §3.5.2: the button-1 trainer reused for buttons
/// whose layers come in another order). `order[m]` is the old state that becomes state m; the
/// model must be a left-to-right chain of position conditions 0→1→…; new state m is entered at
/// the old chain's m-th threshold, and its offset f0 is recomputed so that the spring force
/// k·x + f0 is continuous there. Throws core::InputError if `order` is not a permutation, the
/// model has no constant "1" and position "x" regressors, or it is not such a chain.
[[nodiscard]] Model ReorderStates(const Model& model, const std::vector<int>& order);

}  // namespace hvt::identification
