#pragma once
/// Training strategies of thesis Ch. 4, run inside the 1 kHz haptic loop after the scene and
/// before the VR-independent control (docs/realtime-loop.md).
///
/// A strategy reads this node's state, the peer's latest state, the cue this node last heard
/// and its parameters, and changes what the scene asked for (SceneOutput: force f_d or velocity
/// reference v_d, indicators, cue), and reports effects the loop turns into messages or hands
/// to the device (a cue to send, pause the trainer model, show the peer's avatar).
///
/// Both nodes of a pair run the same strategy; each acts according to its role (trainer =
/// user 2, thesis Ch. 4). The trainer node runs the same code whether a person or the identified
/// model drives its device (the model is a Device, see trainer_model_device.hpp).
///
/// Every strategy is one row of one table (kStrategies in strategies.cpp, StrategyInfo below):
/// its name, wire code, factory, needs-a-peer, trainer's avatar, parameters and description.
/// The name list, Name(), every --strategy help, the study's groups and the README's table all
/// come from it (README "How to add a strategy").
///
/// Real-time rules: Reset() and Apply() are noexcept, allocate nothing, take no lock.
/// Construction (MakeStrategy) may allocate.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "hvt/scenes/scene.hpp"

namespace hvt::training {

enum class Role : uint8_t { kStudent = 0, kTrainer = 1 };

/// Verbal / acoustic correction codes (Cue.code on the wire, CueKind kVerbal).
enum CueCode : uint32_t {
  kCueNone = 0,
  kCueApplyLarger = 1,      ///< "apply larger force"
  kCueApplyLess = 2,        ///< "apply less force"
  kCueApplyMuchLarger = 3,  ///< "apply much larger force" (adaptive trainer)
  kCueApplyMuchLess = 4,    ///< "apply much less force" (adaptive trainer)
  kCueCorrect = 5,          ///< "correct, keep it"
};
/// One row of the cue table: its code, the trainer console's word ("much_larger"), the phrase.
struct CueInfo {
  uint32_t code;
  const char* word;
  const char* text;
};
/// Every verbal cue (not kCueNone), in code order.
const std::vector<CueInfo>& Cues();
/// The phrase of a cue code ("apply larger force"); "" for kCueNone or an unknown code.
/// Real-time safe.
const char* CueText(uint32_t code) noexcept;

/// Every parameter any strategy reads. Names and ranges: ParameterNames(), SetParameter().
struct StrategyParams {
  // Enhancements (§4.1). Off switches the scene's indicator / acoustic cue off.
  bool visual = true;        ///< visual force/motion indicators shown
  bool acoustic = true;      ///< acoustic cues played
  bool haptic = false;       ///< eq. 4.1: the tool moves only while the force is inside the band
  double v_prime_mps = 0.0;  ///< haptic enhancement inside the band: 0 = v = f(f), else v′
  // Multi-user (§4.2).
  double f0_N = 40.5;              ///< FD v2 reference force along the task axis [N]
  double beta_N_per_m = 500.0;     ///< FD v2: f_s,ref = f0 + β·Δy [N/m]
  double gamma_per_s = 0.2;        ///< FVL admittance: v_c = γ·Δy [1/s]
  double gamma_f_N_per_m = 500.0;  ///< FVL impedance: f_c = γ_f·Δy [N/m]
  /// FD v2 / FVL: the trainer node renders the student's force f_e = f_s along the task axis
  /// (thesis §4.2.3–4.2.4: the trainer observes haptically and moves perpendicular to it).
  /// On by default: the trainer does not drill himself, and his device stays free across the
  /// task axis for Δy (a drilling scene would fix it to the drill axis, eq. 2.32). Off: the
  /// trainer node's scene is unchanged.
  bool trainer_feels_student = true;
  /// HVO: the trainer warns verbally beyond ±cue_threshold_N of the band centre (§4.3.5).
  /// 0 = he observes silently (the study's ablation hvo-nocue).
  bool hvo_cues = true;
  /// HVO: a warning that still holds is said again after this long (0 = once); the student
  /// acts on a spoken cue for about 2 s (device::kVerbalHoldS) [ms].
  double cue_repeat_ms = 2000.0;
  /// FD v1 / FD-model: share of the trainer's force rendered onto the student's hand (0 = he
  /// sees the trainer's tool only: the study's ablation fd-noforce) [-].
  double fd_force_gain = 1.0;
  // Trainer model (§4.3).
  double cue_threshold_N = 3.0;  ///< HVO(-model): |error| beyond this ⇒ a cue [N]
  /// HVO-model: a new cue at most this often (project default 500 ms) [ms].
  double cue_min_interval_ms = 500.0;
  /// HVO-model sign convention. false (default, thesis Fig. 4.16): the cue tells the student
  /// what to do, e = f_t − f_s > +threshold (student too weak) ⇒ "apply larger force",
  /// e < −threshold ⇒ "apply less force". true: the literal reading "cue by f_t − f_s"
  /// (e > +threshold ⇒ "apply less force"). See README "Sign conventions".
  bool cue_spec_sign = false;
  double f_tol_N = 3.0;  ///< FVL-model: |f_t − f_s| ≥ f_tol ⇒ pause [N]
  /// FVL-model: a pause ends (play) once |f_t − f_s| < f_tol − this [N]. Without it the
  /// decision flips every tick while the error rides on f_tol (found in the Chain test:
  /// hundreds of pause/play events a second).
  double play_hysteresis_N = 0.5;
  /// FVL-model: a pause or play decision holds for at least this long while the model is in
  /// the task with a valid peer (the error's tick-to-tick noise of ±0.7 N while drilling beat
  /// the hysteresis alone) [ms].
  double pause_dwell_ms = 100.0;
  /// FVL-model: forces are compared only while the trainer is in the task, |f_t| ≥ this [N]
  /// (before the model's collision its free-space force says nothing; pausing it there would
  /// hold it out of the task for good while a faster student already drills).
  double f_engage_N = 5.0;
  /// FVL-model: one pause lasts at most this long, then the model plays for resume_s (0 = no
  /// limit, the thesis's rule) [s].
  double max_pause_s = 2.0;
  double resume_s = 0.5;             ///< [s]
  double gamma1 = 0.5;               ///< FVL-model impedance: T_c = γ1·(f_t − f_s) [-]
  double gamma2_mps_per_N = 2.0e-4;  ///< FVL-model admittance: T_c = γ2·(f_t − f_s) [m/(s·N)]
  // Adaptive trainer (§4.3.5).
  double kp_ref = 1.0;          ///< reference reaction gain K_p,ref of eq. 4.5–4.7 [-]
  double much_factor = 2.0;     ///< HVO escalates ("much") beyond much_factor·threshold
  double recovery_ref_s = 1.0;  ///< recovery time of the reference student (K_p = K_p,ref) [s]
  double adapt_max = 5.0;       ///< FVL-adaptive: γ̄/γ bounded to [1/adapt_max, adapt_max]
  // Switching.
  double blend_ms = 200.0;  ///< bumpless switch: old → new output over this time [ms]
};

/// Sets parameter `name` to `value` if the name is known and the value in range. Returns false
/// otherwise and leaves `p` unchanged. Booleans take 0 or 1. Real-time safe.
[[nodiscard]] bool SetParameter(StrategyParams& p, std::string_view name, double value) noexcept;
/// "name [lo, hi] unit" for every parameter, for --help and error messages.
const std::vector<std::string>& ParameterNames();
/// The default of parameter `name` as a number (booleans 0 / 1), as in StrategyParams{}.
/// Throws core::InputError for an unknown name.
[[nodiscard]] double ParameterDefault(const std::string& name);
/// Throws core::InputError naming the parameter and its accepted range.
void ValidateParameter(const std::string& name, double value);

/// What the strategy reads in one tick.
struct StrategyInput {
  Role role = Role::kStudent;
  /// This (trainer) node's device is the model. Information only: every strategy behaves the
  /// same for a person and a model (the model's f_t arrives as its device's f_meas).
  bool model_trainer = false;
  const scenes::SceneInput* scene = nullptr;  ///< self, peer, peer_gain, t, dt
  /// Unit vector along which the task force counts positive (drilling: the drill axis; thrust
  /// = f_meas · axis). Δy is measured on the axes perpendicular to it.
  Eigen::Vector3d task_axis_W = Eigen::Vector3d::UnitZ();
  /// Direction of the trainer's observation displacement Δy (perpendicular to task_axis_W).
  Eigen::Vector3d observe_axis_W = Eigen::Vector3d::UnitY();
  double band_min_N = 37.0;  ///< correct force band of the scene [N]
  double band_max_N = 44.0;
  Eigen::Vector3d self_origin_W = Eigen::Vector3d::Zero();  ///< own position at trial start
  Eigen::Vector3d peer_origin_W = Eigen::Vector3d::Zero();  ///< peer position at trial start
  uint32_t cue_heard = kCueNone;                            ///< latest cue received by this node
  uint64_t cue_heard_seq = 0;                               ///< increments with every received cue
};

/// What the strategy reports besides the changed SceneOutput.
struct StrategyEffects {
  /// A cue to send to the peer this tick (kCueNone = nothing). HVO-model / HVO-adaptive emit
  /// it on the trainer node, so the student hears a model as it hears a person at the console.
  uint32_t cue_out = kCueNone;
  /// Trainer model: v_t = 0 (FVL-model pause, eq. 4.2), set on both nodes; the trainer node
  /// passes it to its device as DeviceCommand::shown.pause.
  bool pause_model = false;
  bool show_avatar = false;  ///< the screen shows the peer's tool (FD)
  bool visual = true;        ///< indicators shown on this node's screen
  bool acoustic = true;      ///< acoustic cue played on this node's speaker
  /// T_c (FVL-model) or v_c / f_c (FVL) as added to the output, times peer_gain (record):
  /// a velocity [m/s] for admittance output, a force [N] for impedance output.
  Eigen::Vector3d correction_W = Eigen::Vector3d::Zero();
  double force_error_N = 0.0;  ///< f_t − f_s as seen by the strategy (record; 0 if none)
  double kp_estimate = 0.0;    ///< adaptive trainer: K_p estimate (0 = none)
  double paused_s = 0.0;       ///< FVL-model: time paused in this trial so far [s]
  double gain_scale = 1.0;     ///< FVL-adaptive: γ̄/γ = K_p,ref/K_p as applied (bounded)
};

class Strategy;

/// One row of the strategy table: everything the product knows about a strategy by name.
struct StrategyInfo {
  /// --strategy, TrainingCommand.strategy, Strategy::Name() ("fvl_model").
  const char* name;
  /// HapticStateMsg::strategy on the wire and in records; equals the row's index in
  /// Strategies(). Never renumber: recorded files and running peers carry it.
  uint8_t wire_code;
  /// Builds the strategy (construction time: allocates).
  std::unique_ptr<Strategy> (*make)(const StrategyInfo& row);
  bool needs_peer;            ///< multi-user and model strategies
  bool shows_trainer_avatar;  ///< the student's screen shows the trainer's tool (FD)
  bool model_trainer;         ///< the study runs it with the identified trainer model
  /// The study's group of this strategy (`session study --groups`; the canonical and only
  /// accepted spelling there: "fvl-model" for the strategy "fvl_model", "fd" for "fd1").
  const char* study_group;
  const char* thesis;  ///< where the thesis defines it ("§4.2.3 v1")
  /// The StrategyParams fields it reads, space-separated (README table, tests).
  const char* params;
  const char* description;  ///< one line, for --help and the README table
};

/// Every strategy, in wire-code order: control, enhanced, hvo, fd1, fd2, fvl, hvo_model,
/// fd_model, fvl_model, hvo_adaptive, fvl_adaptive.
const std::vector<StrategyInfo>& Strategies();
/// The row of `name`; nullptr if unknown. Real-time safe.
[[nodiscard]] const StrategyInfo* FindStrategy(std::string_view name) noexcept;
/// The row of a wire code (HapticStateMsg::strategy); nullptr if unknown. Real-time safe.
[[nodiscard]] const StrategyInfo* StrategyByWireCode(int code) noexcept;

class Strategy {
 public:
  explicit Strategy(const StrategyInfo& row) noexcept : row_(&row) {}
  virtual ~Strategy() = default;
  /// The strategy's row of the table.
  const StrategyInfo& info() const noexcept { return *row_; }
  /// Name as used by --strategy and TrainingCommand.strategy ("fvl_model").
  const char* Name() const noexcept { return row_->name; }
  /// Needs a peer (multi-user and model strategies).
  bool NeedsPeer() const noexcept { return row_->needs_peer; }
  /// Back to the start-of-trial state. Real-time safe.
  virtual void Reset() noexcept = 0;
  /// One tick. Changes `out` in place, fills `fx` (pre-set by the caller to defaults).
  /// Real-time safe: no allocation, lock, I/O or throw.
  virtual void Apply(const StrategyParams& p, const StrategyInput& in, scenes::SceneOutput& out,
                     StrategyEffects& fx) noexcept = 0;
  /// Time the trainer model spent paused since Reset() [s] (FVL-model strategies; else 0).
  virtual double paused_s() const noexcept { return 0.0; }

 private:
  const StrategyInfo* row_;
};

/// Accepted strategy names (Strategies()' names), in wire-code order.
const std::vector<std::string>& StrategyNames();
/// The student sees the trainer's avatar under this strategy: FD v1 and FD-model (thesis
/// §4.2, §4.3: the student follows what the trainer does). A name, or a wire code (false when
/// unknown).
[[nodiscard]] bool ShowsTrainerAvatar(std::string_view strategy) noexcept;
[[nodiscard]] bool ShowsTrainerAvatar(int index) noexcept;
/// The row of `name`. Throws core::InputError for an unknown name, listing the accepted ones.
[[nodiscard]] const StrategyInfo& StrategyRow(const std::string& name);
/// Builds strategy `name`. Throws core::InputError for an unknown name, listing the accepted
/// ones.
[[nodiscard]] std::unique_ptr<Strategy> MakeStrategy(const std::string& name);
/// "  name  description" lines of every strategy, for --help.
std::string StrategyHelp();
/// The README's strategy table (markdown, generated from Strategies(); a test compares it).
std::string StrategyTableMarkdown();

/// Holds one instance of every strategy (built at start-up) and runs the active one. A switch
/// is bumpless: for blend_ms both the old and the new strategy run and their f_d / v_d are
/// cross-faded (smoothstep), so the force at the switching tick changes by no more than one
/// tick's share. The new strategy's causality and effects apply from the first tick; if the
/// causalities differ, the old output is first expressed in the new causality from the
/// measured state (admittance → impedance: f_d,old = −f_meas, the reaction that held the hand;
/// impedance → admittance: v_d,old = v). A switch during a blend starts from the last output.
/// A strategy entering mid-trial starts from the current state: its origins (self_origin_W,
/// peer_origin_W, from which FD v2 and FVL measure the trainer's Δy) are the positions at the
/// switch, so Δy = 0 there; a strategy selected before the trial starts, or running since the
/// trial start, measures from the trial start.
class StrategyRunner {
 public:
  /// Builds every strategy; `initial` must be a StrategyNames() entry (throws otherwise).
  explicit StrategyRunner(const std::string& initial = "control",
                          const StrategyParams& params = {});
  /// Index (= wire code) of a name, −1 if unknown. Real-time safe.
  [[nodiscard]] int IndexOf(std::string_view name) const noexcept;
  /// Switches to strategy `index` with `params` (bumpless). Real-time safe. False if index
  /// is out of range.
  [[nodiscard]] bool Select(int index, const StrategyParams& params) noexcept;
  /// Changes the parameters of the active strategy. Real-time safe.
  void SetParams(const StrategyParams& params) noexcept { params_ = params; }
  /// Trial start: resets every strategy. Real-time safe.
  void Reset() noexcept;
  /// One tick. Real-time safe.
  void Apply(const StrategyInput& in, scenes::SceneOutput& out, StrategyEffects& fx) noexcept;
  int active() const noexcept { return active_; }
  const char* active_name() const noexcept;
  const StrategyParams& params() const noexcept { return params_; }
  bool blending() const noexcept { return blend_left_s_ > 0.0; }
  /// The strategy `index` (nullptr if out of range), e.g. to read paused_s().
  const Strategy* strategy(int index) const noexcept;
  /// The active strategy entered mid-trial and measures Δy from the positions at the switch.
  bool origin_from_switch() const noexcept { return origin_from_switch_; }
  const Eigen::Vector3d& switch_peer_origin_W() const noexcept { return origin_peer_; }

 private:
  std::vector<std::unique_ptr<Strategy>> all_;
  int active_ = 0, previous_ = -1;
  StrategyParams params_, previous_params_;
  double blend_left_s_ = 0.0, blend_total_s_ = 0.0;
  scenes::SceneOutput scratch_;
  StrategyEffects scratch_fx_;
  // Output of the last tick and the carry of a switch made during a blend (bumpless).
  Eigen::Vector3d last_f_ = Eigen::Vector3d::Zero(), last_v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d carry_f_ = Eigen::Vector3d::Zero(), carry_v_ = Eigen::Vector3d::Zero();
  bool have_last_ = false, carry_pending_ = false;
  // Origins of the active / previous strategy when it entered mid-trial (bumpless Δy).
  bool origin_pending_ = false, origin_from_switch_ = false, prev_origin_from_switch_ = false;
  Eigen::Vector3d origin_self_ = Eigen::Vector3d::Zero(), origin_peer_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d prev_origin_self_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d prev_origin_peer_ = Eigen::Vector3d::Zero();
  StrategyInput in_active_, in_previous_;
};

}  // namespace hvt::training
