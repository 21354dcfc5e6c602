#pragma once
/// Per-trial features and skill level of the objective evaluation (thesis Ch. 5):
/// Table 5.1 (F̄, v̄ and T over the whole trial, the correct-force samples and the drilling
/// period; T_simstart, T_drillstart, T_simstop), the skill level L (5.3) and the evaluation
/// vector p of (5.13). Computed by eval_logger from what it stored — never by the nodes.
///
/// Not real-time code: allocates, may throw core::InputError for a bad configuration.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hvt::evaluation {

/// One recorded haptic sample of the evaluated user, already projected on the drill axis.
struct Sample {
  double t_s = 0.0;                ///< [s] since the trial start (EV_TRIAL_START)
  double thrust_N = 0.0;           ///< measured force · drill axis [N]
  double feed_velocity_mps = 0.0;  ///< linear velocity · drill axis [m/s]
  double depth_m = 0.0;            ///< progress past the entry point [m]
  uint32_t scene_state = 0;        ///< drilling: 0 free, 1 contact, 2 drilling, 3 end, 4 past
  /// Samples were lost between the previous received sample and this one (a sequence gap
  /// the recorder saw): that interval is time that passed, not a pause of the recording.
  bool lost_before = false;
};

/// The trial's events (TrialEvent) as times since the trial start; absent = not seen.
struct TrialMarks {
  std::optional<double> sim_start_s;    ///< EV_SIM_START (collision), T_simstart
  std::optional<double> drill_start_s;  ///< EV_DRILL_START, T_drillstart
  std::optional<double> sim_stop_s;     ///< EV_SIM_STOP (task done), T_simstop
  bool overshoot = false;               ///< EV_OVERSHOOT: drilled past the end point
  /// When the trial was closed without EV_SIM_STOP (EV_TRIAL_STOP, EV_TIME_LIMIT or the
  /// logger's own time limit) [s]; ignored when sim_stop_s is set.
  std::optional<double> closed_s;
};

/// What the p vector's "w" entries mean (see README "Metrics").
enum class WholeMeaning {
  kWhole,  ///< thesis Table 5.1: F̄_w, v̄_w, T_w over the whole evaluated duration (default)
  kWrong,  ///< alternative reading: over the samples whose force is outside the band
};

struct EvaluationConfig {
  double f_min_N = 37.0;         ///< correct thrust band, lower bound [N] (thesis §2.4)
  double f_max_N = 44.0;         ///< correct thrust band, upper bound [N]
  double time_limit_s = 60.0;    ///< trial limit since the trial start [s] (thesis §2.4)
  double skillful_percent = 90;  ///< L ≥ this ⇒ skillful (5.3, thesis Ch. 5)
  /// Scene states that count as the drilling period (drilling, end-point window, past it).
  std::vector<uint32_t> drilling_states = {2, 3, 4};
  /// A sample stands for the time until the next one, at most this long [s] (a gap in the
  /// recording is not counted as time with the last force; see Sample::lost_before).
  double max_sample_period_s = 0.01;
  WholeMeaning whole_meaning = WholeMeaning::kWhole;
};

/// Throws core::InputError naming the field for a non-finite or inconsistent value.
void Validate(const EvaluationConfig& config);

/// Table 5.1 features of one trial plus the "wrong force" variants. Means are NaN when their
/// set is empty; times in s. The evaluated duration runs from T_simstart to T_simstop (or to
/// the close of the trial); samples outside it are ignored.
struct Features {
  double F_w = 0, F_cor = 0, F_dr = 0;  ///< mean thrust [N]: whole, correct, drilling
  double v_w = 0, v_cor = 0, v_dr = 0;  ///< mean feed velocity [m/s]: whole, correct, drilling
  double T_w = 0, T_cor = 0, T_dr = 0;  ///< durations [s]: whole, correct force, drilling
  double T_simstart = 0, T_drillstart = 0, T_simstop = 0;  ///< event times [s]
  double F_wrong = 0, v_wrong = 0, T_wrong = 0;            ///< over samples outside the band
  /// Time inside the evaluated duration whose samples were lost (Sample::lost_before) [s]:
  /// counted in T_w, and in T_dr where the samples on both sides are drilling; in neither
  /// T_cor nor T_wrong (the force is unknown) and left out of L's available time.
  double T_lost = 0;
  int samples = 0;     ///< samples inside the evaluated duration
  int non_finite = 0;  ///< samples skipped because a value was NaN/inf
};

/// Result of one trial.
struct TrialMetrics {
  Features features;
  double skill_level_percent = 0.0;   ///< L, eq. 5.3
  bool skillful = false;              ///< L ≥ skillful_percent
  bool overshoot = false;             ///< L forced to 0
  bool finished = false;              ///< T_simstop seen
  bool closed_by_time_limit = false;  ///< no T_simstop: closed by the limit or a stop
  bool no_contact = false;            ///< no T_simstart and no contact sample: L = 0
};

/// Features and L of one trial. `samples` in any order (sorted here by time).
///
/// Evaluated duration: from T_simstart (EV_SIM_START, else the first sample with
/// scene_state ≠ 0) to T_simstop (EV_SIM_STOP, else `closed_s`, else the last sample, never
/// past the time limit). L (5.3) = percentage of the available time [T_simstart, time limit]
/// spent with correct force, where a trial finished early (T_simstop before the limit) counts
/// its remaining time as correct; overshooting the end point ⇒ L = 0. Samples with a
/// non-finite value are skipped and counted, never used. Known losses (Sample::lost_before):
/// the means integrate the received samples only; the lost time counts in T_w, in T_dr when
/// the samples on both sides are drilling, and L is the share of the observed available time
/// (available − T_lost).
TrialMetrics EvaluateTrial(std::vector<Sample> samples, const TrialMarks& marks,
                           const EvaluationConfig& config);

/// Evaluation vector p of (5.13): [F̄_w F̄_dr v̄_w v̄_dr T_w T_cor T_dr] (the w entries as
/// `meaning` says).
using FeatureVector = std::array<double, 7>;
inline constexpr std::array<const char*, 7> kFeatureNames = {"F_w", "F_dr",  "v_w", "v_dr",
                                                             "T_w", "T_cor", "T_dr"};
FeatureVector ToVector(const Features& f, WholeMeaning meaning = WholeMeaning::kWhole);

/// Table 5.1 in order, as (name, value) pairs (for tables and exports).
std::vector<std::pair<std::string, double>> Table51(const Features& f);

}  // namespace hvt::evaluation
