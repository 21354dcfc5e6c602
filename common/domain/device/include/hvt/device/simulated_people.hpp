#pragma once
/// Simulated people for training (common/domain/device/README.md "Simulated people",
/// docs/realtime-loop.md): a drilling student who reacts within a trial (eq. 4.8) and learns across
/// trials by the two-rate model of Smith, Ghazizadeh & Shadmehr (2006), and a skilled trainer. Both
/// are operators of a simulated display (SimulatedOperator kinds `student` and `trainer`), so the
/// haptic loop drives them exactly as it would drive a person. See common/domain/device/README.md.
///
/// What a simulated person perceives (and nothing else): the force it applies itself, the
/// device's motion, the force the device renders onto the hand (DeviceCommand::f_render_W) and
/// the Presentation (screen, speaker, spoken cues, trial state). Every perceptual channel has
/// its own noise, a property of the channel (kChannels), never of the training strategy; the
/// learning constants are the same for every strategy.
///
/// Lifecycle: construct (allocates the dead-time buffer, may throw core::InputError), then
/// Step() per integration substep, real-time safe (no allocation, lock, I/O or throw).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "hvt/device/device.hpp"

namespace hvt::device {

/// What the person at the device senses during one integration substep.
struct Sensation {
  double t_s = 0.0;                                ///< time [s]
  double dt_s = 1e-4;                              ///< substep length [s]
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();   ///< hand (= end-effector) position [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();   ///< hand velocity [m/s]
  Eigen::Vector3d p0_W = Eigen::Vector3d::Zero();  ///< device start position [m]
  /// Force the device renders onto the hand (DeviceCommand::f_render_W) [N]. Along the task
  /// axis, positive = the device pushes the hand forward (in the thrust direction).
  Eigen::Vector3d f_render_W = Eigen::Vector3d::Zero();
  const Presentation* shown = nullptr;  ///< screen/speaker; null = nothing shown
};

// ---------------------------------------------------------------------------------------------
// Across trials: two-rate motor adaptation.

/// Two-rate state-space model (Smith, Ghazizadeh & Shadmehr 2006, PLoS Biol 4(6):e179, eq. 1):
///   x_f(n+1) = A_f x_f(n) + B_f e(n),  x_s(n+1) = A_s x_s(n) + B_s e(n),  x = x_f + x_s,
/// with A_f < A_s (fast forgets quickly) and B_f > B_s (fast learns quickly). e and x are in N
/// (the force error the student perceived in trial n, and the learned change of his plan).
struct TwoRateConstants {
  /// Retention factors as commonly quoted from Smith et al. 2006 (force-field adaptation).
  double a_fast = 0.92;
  double a_slow = 0.996;
  /// Learning rates: the published B_f = 0.03, B_s = 0.004 times one gain scale g = 6,
  /// calibrated once (README, "Calibration") so that the median student of MakePopulation
  /// (bias −8 N) brings his plan into the 37–44 N band after 5 trials with a noise-free error
  /// (thesis §5.2.1, Fig. 5.7(b): "high success levels very quickly, i.e. in around 5
  /// trials"), then frozen for every group.
  double b_fast = 0.03 * 6.0;
  double b_slow = 0.004 * 6.0;
};

/// Published constants of Smith et al. 2006 (unscaled).
TwoRateConstants SmithPublishedConstants() noexcept;

class TwoRateLearner {
 public:
  explicit TwoRateLearner(const TwoRateConstants& c = {}) : c_(c) {}
  /// One trial with perceived error e [N]. Real-time safe.
  void Update(double e_N) noexcept {
    x_fast_ = c_.a_fast * x_fast_ + c_.b_fast * e_N;
    x_slow_ = c_.a_slow * x_slow_ + c_.b_slow * e_N;
  }
  double x() const noexcept { return x_fast_ + x_slow_; }
  double x_fast() const noexcept { return x_fast_; }
  double x_slow() const noexcept { return x_slow_; }
  const TwoRateConstants& constants() const noexcept { return c_; }

 private:
  TwoRateConstants c_;
  double x_fast_ = 0.0, x_slow_ = 0.0;
};

/// Trial-by-trial adaptation from a greedy minimisation of error and effort (Emken, Benitez,
/// Sideris, Bobrow & Reinkensmeyer 2007, J Neurophysiol 97:3997):
///   x(n+1) = f·x(n) + g·e(n),  f < 1.
/// One gradient step of size g on J = ê² + λ·x² (ê = e − (x(n+1) − x(n)), the error expected
/// next trial; λ weighs the effort of keeping the learned change x) gives f = 1 − g·λ. With
/// e ≈ 0 — a guidance that removes the error — x decays by f each trial: the model predicts
/// slacking under guidance, and a residual error g·e/(1 − f + g) of a constant disturbance.
struct EmkenConstants {
  /// Project constants, chosen once like TwoRateConstants' scale (the median student of
  /// MakePopulation, bias −8 N, has his plan inside the 37–44 N band within 5 noise-free
  /// trials: after the 4th, x = 5.1 N; x → 6.7 N, a residual 1.3 N) and frozen for every
  /// group: g = 0.25, λ = 0.2.
  double f = 0.95;
  double g = 0.25;
};

class EmkenLearner {
 public:
  explicit EmkenLearner(const EmkenConstants& c = {}) : c_(c) {}
  /// One trial with perceived error e [N]. Real-time safe.
  void Update(double e_N) noexcept { x_ = c_.f * x_ + c_.g * e_N; }
  double x() const noexcept { return x_; }
  const EmkenConstants& constants() const noexcept { return c_; }

 private:
  EmkenConstants c_;
  double x_ = 0.0;
};

/// Which learning model a simulated student follows across trials.
enum class LearnerKind : uint8_t { kTwoRate = 0, kEmken };
/// "two-rate" | "emken"; throws core::InputError listing them for another name.
LearnerKind ParseLearner(const std::string& name);
const char* LearnerName(LearnerKind k) noexcept;

// ---------------------------------------------------------------------------------------------
// Perceptual channels.

/// Where an error signal reaches the student. The strategy decides which of these carry
/// something (it fills the Presentation and the rendered force); the channel decides how well
/// the student perceives it.
enum class Channel : uint8_t {
  kVisual = 0,  ///< force indicator too small / correct / too large (thesis §2.4.2)
  kAcoustic,    ///< the three sounds: too small / drilling / excessive (thesis §2.4.2)
  kVerbal,      ///< spoken cue (HVO, training::CueCode 1..5)
  kHaptic,      ///< a force on the hand that is not his own (FD, FVL) [N]
  kPicture,     ///< between-trial feedback (Fig. 5.4): mean thrust of the last trial vs band
  kCount
};
constexpr int kChannelCount = static_cast<int>(Channel::kCount);
const char* ChannelName(Channel c) noexcept;

/// Perceptual constants of one channel: a property of the channel, identical for every
/// strategy and every student (project defaults, README "Channels").
struct ChannelConstants {
  /// σ of the perceived error signal [N] (sign channels: noise around ±sign_N; haptic: the
  /// absolute floor added to the Weber term; picture: reading the plot).
  double sigma_N;
  /// Haptic: Weber fraction σ = weber·|total force on the hand| + sigma_N (force JND ≈ 7 %,
  /// Pang, Tan & Durlach 1991). 0 for the other channels.
  double weber;
};
/// Indexed by Channel.
extern const std::array<ChannelConstants, kChannelCount> kChannels;

/// A sign cue ("too small", "apply larger force") stands for this force error [N]: half the
/// width of the 37–44 N band (the cue says "you are out of the band"). "Much" doubles it.
inline constexpr double kSignCueN = 3.5;
/// A spoken cue is acted on for this long after it was heard, unless a new cue comes [s].
inline constexpr double kVerbalHoldS = 2.0;
/// Perceptual noise is redrawn at this interval (the person's sampling of a display) [s].
inline constexpr double kGlanceS = 0.2;
/// A force on the hand that is not his own is noticed only above this many σ of its
/// perception (two-sided false alarms ≈ 6e-5 of glances: about one per 1 h of pushing; each
/// one would integrate into his correction, so the criterion is strict).
inline constexpr double kHapticDetectSigma = 4.0;
/// An arm is a low-pass system: the force a simulated person's hand applies changes by at most
/// this rate, whatever his intent or the display does (≈ 1.5 N per 1 ms tick; a switch of the
/// training strategy must never hand him a step) [N/s].
inline constexpr double kMaxHandForceRateNps = 1500.0;
/// Holding the hand still against a force (FD: the student watching; HVO/FD v2/FVL: the
/// trainer observing), the person matches the force he feels: his push along the task axis
/// integrates the position error with this time constant on top of the arm's stiffness [s].
inline constexpr double kHoldIntegralTimeS = 0.3;
/// Longest dead time a student may have (size of the preallocated delay line) [s].
inline constexpr double kMaxDeadTimeS = 1.0;
/// The reaction model (eq. 4.8) runs at this rate, whatever the display's substeps [s].
inline constexpr double kReactionTickS = 1e-3;

/// Combines per-channel error estimates of one trial by their reliability (inverse variance,
/// maximum-likelihood cue combination, Ernst & Banks 2002). `valid[c]` says whether channel c
/// delivered anything in the trial. Returns 0 when none did. `sigma_out` (optional) receives
/// the σ of the combined estimate (infinity when none delivered). Real-time safe.
double CombineTrialErrors(const std::array<double, kChannelCount>& e_N,
                          const std::array<double, kChannelCount>& sigma_N,
                          const std::array<bool, kChannelCount>& valid,
                          double* sigma_out = nullptr) noexcept;

/// The error the student adopts from a noisy estimate: the posterior mean under his prior that
/// his plan error is N(0, prior_sd²) (Bayesian integration, Körding & Wolpert 2004, Nature
/// 427:244): e·prior²/(prior² + σ²). A noisier channel therefore teaches less per trial.
/// Real-time safe.
double ShrinkError(double e_N, double sigma_N, double prior_sd_N) noexcept;

// ---------------------------------------------------------------------------------------------
// Arm and approach, shared by student and trainer.

struct ArmConfig {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< task axis (thrust direction)
  double speed_mps = 0.02;                          ///< approach speed towards the work piece [m/s]
  double reach_m = 0.30;             ///< farthest the hand moves from its trial start [m]
  double stiffness_N_per_m = 800.0;  ///< arm stiffness around the intended position [N/m]
  double damping_Ns_per_m = 60.0;    ///< arm damping [Ns/m]
  double max_force_N = 120.0;        ///< strongest push [N]
  /// Contact is perceived when the arm pushes at least this along the axis while the tool
  /// moves slower than a third of the approach speed [N].
  double contact_force_N = 8.0;
  double ramp_s = 0.5;  ///< from contact to the planned force [s]
};

/// Between trials a person withdraws the tool to `home` (where the session started, out of the
/// hole): the arm's spring, critically damped for the 5 kg the hand feels in free space,
/// bounded by a third of max_force. While the tool is more than 5 mm ahead of home along
/// `arm.axis` (unit length) it is pulled back along the axis only (out of the hole along the
/// hole), then to home. Real-time safe.
Eigen::Vector3d WithdrawForce(const Eigen::Vector3d& home, const Eigen::Vector3d& p,
                              const Eigen::Vector3d& v, const ArmConfig& arm) noexcept;

// ---------------------------------------------------------------------------------------------
// Student.

struct StudentConfig {
  ArmConfig arm;
  double kp_per_s = 1.4;  ///< reaction gain K_p of eq. 4.8 [1/s] (rate of force change per N)
  double ts_s = 0.15;     ///< lag time constant T_s of eq. 4.8 [s]
  double tau_s = 0.20;    ///< dead time τ of eq. 4.8 [s], 0 ≤ τ ≤ kMaxDeadTimeS
  double tremor_N = 0.5;  ///< tremor amplitude [N]
  double tremor_frequency_hz = 10.0;
  double bias_N = 0.0;       ///< initial error of his idea of the correct force [N]
  double target_N = 40.5;    ///< the correct force he was told (band centre, thesis §2.4) [N]
  double plan_N = 40.5;      ///< force he thinks is right; ParseOperator: target + bias [N]
  double band_min_N = 37.0;  ///< the band, when the screen does not draw one [N]
  double band_max_N = 44.0;
  double max_correction_N = 60.0;  ///< |within-trial correction| ≤ this [N]
  /// σ of his prior belief about his own plan error [N] (ShrinkError); the spread of the
  /// population's biases. A property of the student, the same for every strategy.
  double prior_sd_N = 10.0;
  TwoRateConstants learning;                    ///< the same for every strategy (README)
  LearnerKind learner = LearnerKind::kTwoRate;  ///< the across-trial model (`learner=` key)
  EmkenConstants emken;                         ///< its constants when learner = emken
  uint64_t seed = 1;
};

/// Within-trial state a test can inspect.
struct StudentTrace {
  double reaction_N_per_s = 0.0;  ///< S_r, output of eq. 4.8
  double correction_N = 0.0;      ///< ∫ S_r dt
  double input_N = 0.0;           ///< combined perceived error entering eq. 4.8
  double thrust_N = 0.0;          ///< the force he applies along the axis
  bool pushing = false;           ///< contact perceived, drilling
  bool passive = false;           ///< FD: watching the trainer's avatar, holding still
};

/// A drilling student (see README "Student"). Real-time safe after construction.
class SimulatedStudent {
 public:
  /// Throws core::InputError for values out of range (tau > kMaxDeadTimeS, negative times).
  explicit SimulatedStudent(const StudentConfig& c);
  /// Force the hand applies during this substep [N]; changes by at most
  /// kMaxHandForceRateNps·dt per call. Real-time safe.
  Eigen::Vector3d Step(const Sensation& s) noexcept;

  /// Learned shift of the plan x [N]: x_f + x_s (two-rate) or Emken's x.
  double learned_N() const noexcept {
    return c_.learner == LearnerKind::kEmken ? emken_.x() : learner_.x();
  }
  /// The force he plans to apply in the next/current trial: plan + x [N].
  double planned_N() const noexcept { return c_.plan_N + learned_N(); }
  const TwoRateLearner& learner() const noexcept { return learner_; }
  const EmkenLearner& emken() const noexcept { return emken_; }
  /// e(n) of the last completed trial [N], and how many trials he has learned from.
  double last_trial_error_N() const noexcept { return last_error_N_; }
  uint32_t trials_learned() const noexcept { return trials_learned_; }
  const StudentTrace& trace() const noexcept { return trace_; }
  const StudentConfig& config() const noexcept { return c_; }

  /// One across-trial update with a given perceived error (what EndTrial computes). Public so
  /// tests can drive the learning rule directly. Real-time safe.
  void Learn(double e_N) noexcept;

 private:
  void BeginTrial(const Sensation& s) noexcept;
  void EndTrial() noexcept;
  void ReactionTick(const Sensation& s, double u_N) noexcept;
  Eigen::Vector3d Intent(const Sensation& s) noexcept;
  double Noise(Channel c) noexcept;

  StudentConfig c_;
  TwoRateLearner learner_;
  EmkenLearner emken_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  // Dead time: delay line of the combined perceived error, preallocated.
  std::vector<double> delay_;
  std::size_t delay_head_ = 0, delay_n_ = 0;
  double a_lag_ = 0.0;  // exp(−h/T_s)
  double tremor_phase_ = 0.0;
  // Trial state.
  bool started_ = false, in_trial_ = false, ever_running_ = false, trial_was_running_ = false;
  uint32_t trial_ = 0;
  double band_centre_N_ = 40.5;
  Eigen::Vector3d p_start_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d home_W_ = Eigen::Vector3d::Zero();  ///< where the session started
  double t_start_ = 0.0, t_contact_ = 0.0, f_contact_ = 0.0;
  double end_seen_s_ = -1.0;  ///< when his screen first said "end point reached" (< 0: not yet)
  double next_tick_s_ = 0.0;
  uint64_t verbal_seq_ = 0;
  double verbal_value_N_ = 0.0, verbal_until_s_ = -1.0;
  std::array<double, kChannelCount> glance_noise_{};
  double next_glance_s_ = 0.0;
  double u_last_N_ = 0.0;
  // The hand's force as applied (rate-limited, kMaxHandForceRateNps) [N].
  Eigen::Vector3d f_out_W_ = Eigen::Vector3d::Zero();
  // FD hold: where he holds still, and the push along the axis that matches the felt force.
  bool was_passive_ = false;
  Eigen::Vector3d p_hold_W_ = Eigen::Vector3d::Zero();
  double hold_bias_N_ = 0.0;
  // Approach origin (trial start, or where he resumed after a hold) and the deepest point of
  // this push (his arm resists being pushed back behind it).
  double approach_s0_ = 0.0, approach_t0_ = 0.0, push_deepest_ = 0.0;
  // Per-trial sums for e(n).
  std::array<double, kChannelCount> sum_{};
  std::array<double, kChannelCount> sum_sigma_{};
  std::array<uint64_t, kChannelCount> count_{};
  double sum_thrust_ = 0.0, sum_correction_ = 0.0;
  uint64_t push_ticks_ = 0;
  double last_error_N_ = 0.0;
  uint32_t trials_learned_ = 0;
  StudentTrace trace_;
};

// ---------------------------------------------------------------------------------------------
// Trainer.

struct TrainerConfig {
  ArmConfig arm;
  double force_N = 40.5;  ///< the force he aims at (band centre) [N]
  double tremor_N = 0.3;  ///< tremor amplitude [N]
  double tremor_frequency_hz = 10.0;
  double drift_N = 0.7;       ///< σ of a slow drift (Ornstein–Uhlenbeck) [N]
  double drift_time_s = 5.0;  ///< its correlation time [s]
  double trial_sd_N = 0.8;    ///< trial-to-trial variation of his aim [N]
  Eigen::Vector3d observe_axis = Eigen::Vector3d::UnitY();  ///< Δy direction (⊥ task axis)
  double observe_gain_m_per_N = 0.002;  ///< Δy = k·(force_N − student thrust) [m/N]
  double observe_max_m = 0.05;          ///< |Δy| ≤ this [m]
  double observe_lag_s = 0.25;          ///< his lag on Δy [s]
  bool hold = false;                    ///< hold still (HVO) instead of performing
  /// He also holds still whenever the device renders more than this along the task axis onto
  /// his hand (HVO: the student's force is rendered on the trainer's display) [N].
  double hold_force_N = 5.0;
  uint64_t seed = 1;
};

/// A skilled trainer (see README "Trainer"). Real-time safe after construction.
class SimulatedTrainer {
 public:
  explicit SimulatedTrainer(const TrainerConfig& c);
  /// Force his hand applies [N]; changes by at most kMaxHandForceRateNps·dt per call.
  Eigen::Vector3d Step(const Sensation& s) noexcept;
  double aim_N() const noexcept { return aim_N_; }
  double dy_m() const noexcept { return dy_m_; }
  bool holding() const noexcept { return holding_; }
  bool pushing() const noexcept { return pushing_; }

 private:
  Eigen::Vector3d Intent(const Sensation& s) noexcept;

  TrainerConfig c_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  bool started_ = false, in_trial_ = false, ever_running_ = false, pushing_ = false;
  bool holding_ = false;
  bool held_in_trial_ = false;  ///< he held still in this trial: he stays the observer
  bool done_ = false;           ///< this trial's end point reached: he stops drilling
  uint32_t trial_ = 0;
  Eigen::Vector3d p_start_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d home_W_ = Eigen::Vector3d::Zero();  ///< where the session started
  double t_start_ = 0.0, t_contact_ = 0.0, f_contact_ = 0.0;
  double trial_offset_N_ = 0.0, drift_N_ = 0.0, aim_N_ = 0.0;
  double dy_m_ = 0.0;
  double tremor_phase_ = 0.0;
  Eigen::Vector3d f_out_W_ = Eigen::Vector3d::Zero();   ///< hand force as applied [N]
  Eigen::Vector3d p_hold_W_ = Eigen::Vector3d::Zero();  ///< where he holds still
  double hold_bias_N_ = 0.0;  ///< his push along the axis that matches the felt force [N]
  bool was_holding_ = false;
};

/// The arm's low-pass: moves `f_out` towards `f_intent` by at most kMaxHandForceRateNps·dt.
/// Returns the new f_out. Real-time safe.
Eigen::Vector3d LimitHandForceRate(Eigen::Vector3d& f_out, const Eigen::Vector3d& f_intent,
                                   double dt_s) noexcept;

// ---------------------------------------------------------------------------------------------
// Population.

/// Draws student `index` of population `seed` (independent of how many are drawn):
///   K_p ~ logN(ln 1.4, 0.5²) clamped to [0.3, 6] 1/s   (thesis Fig. 4.16–4.17, README)
///   T_s ~ N(0.15, 0.04²) clamped to [0.05, 0.4] s
///   τ   ~ N(0.20, 0.03²) clamped to [0.12, 0.35] s
///   tremor ~ N(0.6, 0.2²) clamped to [0.1, 1.5] N, frequency ~ U(8, 12) Hz
///   bias ~ N(−8, 10²) clamped to [−30, 40] N; plan = 40.5 + bias
/// Learning constants are never drawn: every student has the same TwoRateConstants.
StudentConfig DrawStudent(uint64_t seed, uint32_t index);
/// Students 0..n−1 of population `seed`.
std::vector<StudentConfig> MakePopulation(uint64_t seed, uint32_t n);
/// The `student:...` spec string that reproduces `c` (for --operator).
std::string StudentSpec(const StudentConfig& c);

}  // namespace hvt::device
