// The training strategies of thesis Ch. 4 and their table (kStrategies, one row each). Every
// strategy is a small class with its per-user state; Apply() is noexcept and allocates nothing.
//
// Force conventions (README "Sign conventions"): f_meas_W is the force the person applies to
// the device; the task force of a user is f = f_meas·a, a = task_axis_W. f_d_W is the force on
// the tool (on the hand): a force the person must balance by pushing along +a is f_d = −f·a.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <sstream>

#include "hvt/core/error.hpp"
#include "hvt/training/reaction_estimator.hpp"
#include "hvt/training/strategy.hpp"

namespace hvt::training {
namespace {

using scenes::Causality;
using scenes::SceneOutput;

Eigen::Vector3d Unit(const Eigen::Vector3d& v, const Eigen::Vector3d& fallback) noexcept {
  const double n = v.norm();
  return n > 1e-9 && std::isfinite(n) ? Eigen::Vector3d(v / n) : fallback;
}

Eigen::Vector3d TaskAxis(const StrategyInput& in) noexcept {
  return Unit(in.task_axis_W, Eigen::Vector3d::UnitZ());
}

/// Weight of every peer-derived term: the loop's peer_gain, 0 without a valid peer.
double PeerGain(const StrategyInput& in) noexcept {
  if (!in.scene->peer_valid || !std::isfinite(in.scene->peer_gain)) return 0.0;
  return std::clamp(in.scene->peer_gain, 0.0, 1.0);
}

/// Trainer's displacement Δy perpendicular to the task force [m] (FD v2, FVL).
double ObservedDy(const StrategyInput& in) noexcept {
  const Eigen::Vector3d o = Unit(in.observe_axis_W, Eigen::Vector3d::UnitY());
  const double dy = (in.scene->peer.p_W - in.peer_origin_W).dot(o);
  return std::isfinite(dy) ? dy : 0.0;
}

/// f_t, f_s along the task axis: the trainer node's own force is the trainer's (person or
/// model), the peer's is the student's; on the student node the other way round.
struct ForcePair {
  double f_t = 0.0, f_s = 0.0, e = 0.0;  // e = f_t − f_s
  bool valid = false;
};
ForcePair Forces(const StrategyInput& in) noexcept {
  const Eigen::Vector3d a = TaskAxis(in);
  const double own = in.scene->self.f_meas_W.dot(a);
  const double peer = in.scene->peer.f_meas_W.dot(a);
  ForcePair f;
  f.f_t = in.role == Role::kTrainer ? own : peer;
  f.f_s = in.role == Role::kTrainer ? peer : own;
  f.e = f.f_t - f.f_s;
  f.valid = in.scene->peer_valid && std::isfinite(f.e);
  if (!f.valid) f.e = 0.0;
  return f;
}

/// Replaces the scene's output by a force the person must balance: f_d = −f·a (impedance).
void RenderBalanceForce(double f_N, const Eigen::Vector3d& a, SceneOutput& out) noexcept {
  if (!std::isfinite(f_N)) f_N = 0.0;  // a corrupt peer sample never reaches the hand
  out.causality = Causality::kImpedance;
  out.f_d_W = -f_N * a;
  out.v_d_W.setZero();
  out.f_peer_W = out.f_d_W;
}

/// On the trainer node: the student's force as a force to balance, f_e = f_s (HVO, FD v2, FVL).
void RenderStudentForce(const StrategyInput& in, SceneOutput& out) noexcept {
  const Eigen::Vector3d a = TaskAxis(in);
  RenderBalanceForce(PeerGain(in) * in.scene->peer.f_meas_W.dot(a), a, out);
}

// ---------------------------------------------------------------------------------------------

class Control final : public Strategy {
 public:
  using Strategy::Strategy;
  void Reset() noexcept override {}
  void Apply(const StrategyParams&, const StrategyInput&, SceneOutput&,
             StrategyEffects&) noexcept override {}
};

/// §4.1: visual and acoustic enhancement on/off; haptic enhancement eq. 4.1.
class Enhanced final : public Strategy {
 public:
  using Strategy::Strategy;
  void Reset() noexcept override {}
  void Apply(const StrategyParams& p, const StrategyInput& in, SceneOutput& out,
             StrategyEffects& fx) noexcept override {
    fx.visual = p.visual;
    fx.acoustic = p.acoustic;
    if (!p.visual) {
      out.force_indicator = scenes::ForceIndicator::kOff;
      out.end_position_warning = false;
    }
    if (!p.acoustic) out.cue = scenes::AcousticCue::kNone;
    if (!p.haptic || !in.scene || out.causality != Causality::kAdmittance) return;
    // eq. 4.1: v_ref = v(f) (or v′) inside [f_min, f_max], 0 otherwise — along the task axis.
    const Eigen::Vector3d a = TaskAxis(in);
    const double f = in.scene->self.f_meas_W.dot(a);
    const double v_along = out.v_d_W.dot(a);
    const bool inside = f >= in.band_min_N && f <= in.band_max_N;
    double v_new = 0.0;
    if (inside) v_new = p.v_prime_mps > 0.0 ? p.v_prime_mps : v_along;
    out.v_d_W += (v_new - v_along) * a;
  }
};

/// §4.2.2 HVO: the trainer node renders the student's force; the student performs. The
/// trainer, feeling that force, warns verbally (§4.3.5: beyond ±cue_threshold_N of the band
/// centre "apply larger / less force", "correct" once back inside); the trainer node sends the
/// cue to the student (fx.cue_out → Cue message) as a person at the console would. A warning
/// that still holds is repeated every cue_repeat_ms. hvo_cues = 0: he observes silently.
class Hvo final : public Strategy {
 public:
  using Strategy::Strategy;
  void Reset() noexcept override {
    last_ = kCueNone;
    since_s_ = std::numeric_limits<double>::infinity();
  }
  void Apply(const StrategyParams& p, const StrategyInput& in, SceneOutput& out,
             StrategyEffects& fx) noexcept override {
    if (!in.scene || in.role != Role::kTrainer) return;
    RenderStudentForce(in, out);  // f_e = f_s
    since_s_ += in.scene->dt_s;
    if (!p.hvo_cues || !in.scene->peer_valid) return;
    const double f_s = in.scene->peer.f_meas_W.dot(TaskAxis(in));
    // He judges the force once the student is in the task (pushes at least f_engage_N).
    if (!std::isfinite(f_s) || f_s < p.f_engage_N) return;
    const double e = 0.5 * (in.band_min_N + in.band_max_N) - f_s;  // > 0: too little
    fx.force_error_N = e;
    const double d = p.cue_spec_sign ? -e : e;
    const double thr = p.cue_threshold_N;
    uint32_t cue = kCueNone;
    if (d > thr) {
      cue = kCueApplyLarger;
    } else if (d < -thr) {
      cue = kCueApplyLess;
    } else if (last_ != kCueNone) {
      cue = kCueCorrect;
    }
    const double since_ms = since_s_ * 1e3 + 1e-6;  // ticks sum up to whole milliseconds
    const bool repeat =
        cue == last_ && cue != kCueCorrect && p.cue_repeat_ms > 0.0 && since_ms >= p.cue_repeat_ms;
    if (cue != kCueNone && (cue != last_ || repeat) && since_ms >= p.cue_min_interval_ms) {
      fx.cue_out = cue;
      last_ = cue;
      since_s_ = 0.0;
    }
  }

 private:
  uint32_t last_ = kCueNone;
  double since_s_ = std::numeric_limits<double>::infinity();
};

/// §4.2.3 FD v1 (and FD with the model, §4.3.2): the student balances the trainer's force and
/// watches the trainer's tool; the trainer performs.
class Fd1 final : public Strategy {
 public:
  using Strategy::Strategy;
  void Reset() noexcept override {}
  void Apply(const StrategyParams& p, const StrategyInput& in, SceneOutput& out,
             StrategyEffects& fx) noexcept override {
    if (!in.scene || in.role != Role::kStudent) return;
    const Eigen::Vector3d a = TaskAxis(in);
    const ForcePair f = Forces(in);
    fx.force_error_N = f.e;
    RenderBalanceForce(PeerGain(in) * p.fd_force_gain * f.f_t, a, out);  // f_s = f_e
    fx.show_avatar = true;
  }
};

/// §4.2.3 FD v2: f_s,ref = f0 + β·Δy presses the student along the task axis.
class Fd2 final : public Strategy {
 public:
  using Strategy::Strategy;
  void Reset() noexcept override {}
  void Apply(const StrategyParams& p, const StrategyInput& in, SceneOutput& out,
             StrategyEffects&) noexcept override {
    if (!in.scene) return;
    if (in.role == Role::kTrainer) {
      if (p.trainer_feels_student) RenderStudentForce(in, out);
      return;
    }
    // f_s,ref ≥ 0: the reference presses the student along the task axis and never reverses
    // into a pull (a large Δy once rendered −32.7 N).
    const double f = PeerGain(in) * std::max(0.0, p.f0_N + p.beta_N_per_m * ObservedDy(in));
    RenderBalanceForce(f, TaskAxis(in), out);
  }
};

/// §4.2.4 FVL: v_s,ref = v_c + f(f_s), v_c = γ·Δy (admittance); f_d += γ_f·Δy (impedance).
class Fvl final : public Strategy {
 public:
  using Strategy::Strategy;
  void Reset() noexcept override {}
  void Apply(const StrategyParams& p, const StrategyInput& in, SceneOutput& out,
             StrategyEffects& fx) noexcept override {
    if (!in.scene) return;
    if (in.role == Role::kTrainer) {
      if (p.trainer_feels_student) RenderStudentForce(in, out);
      return;
    }
    const Eigen::Vector3d a = TaskAxis(in);
    const double g = PeerGain(in), dy = ObservedDy(in);
    if (out.causality == Causality::kAdmittance) {
      fx.correction_W = g * p.gamma_per_s * dy * a;
      out.v_d_W += fx.correction_W;
    } else {
      fx.correction_W = g * p.gamma_f_N_per_m * dy * a;
      out.f_d_W += fx.correction_W;
      out.f_peer_W += fx.correction_W;
    }
  }
};

/// §4.3.2 HVO with the trainer model, and §4.3.5 its adaptive variant. Runs on the trainer
/// node (the model's, or a person's), which sends the cue to the student like a person at the
/// console would (docs/realtime-loop.md); the student node only records f_t − f_s.
class HvoModel final : public Strategy {
 public:
  HvoModel(const StrategyInfo& row, bool adaptive) noexcept : Strategy(row), adaptive_(adaptive) {}
  void Reset() noexcept override {
    last_ = kCueNone;
    since_s_ = std::numeric_limits<double>::infinity();
    est_.Reset();
  }
  const ReactionEstimator& estimator() const noexcept { return est_; }
  void Apply(const StrategyParams& p, const StrategyInput& in, SceneOutput&,
             StrategyEffects& fx) noexcept override {
    if (!in.scene) return;
    const ForcePair f = Forces(in);
    fx.force_error_N = f.e;
    if (in.role != Role::kTrainer) return;
    since_s_ += in.scene->dt_s;
    if (!f.valid) return;
    const double thr = p.cue_threshold_N;
    bool much = false;
    if (adaptive_) {
      est_.Configure({thr, p.kp_ref, p.recovery_ref_s});
      est_.Update(in.scene->dt_s, f.e);
      const double kp = est_.kp();
      fx.kp_estimate = kp;
      // Escalate for a large error, or for a student who recovers slowly (small K_p).
      much = std::abs(f.e) > p.much_factor * thr || (kp > 0.0 && kp < p.kp_ref / p.much_factor);
    }
    // d > 0: the student applies too little (thesis Fig. 4.16); cue_spec_sign flips it.
    const double d = p.cue_spec_sign ? -f.e : f.e;
    uint32_t cue = kCueNone;
    if (d > thr) {
      cue = much ? kCueApplyMuchLarger : kCueApplyLarger;
    } else if (d < -thr) {
      cue = much ? kCueApplyMuchLess : kCueApplyLess;
    } else if (last_ != kCueNone) {
      cue = kCueCorrect;  // back inside after a correction
    }
    if (cue != kCueNone && cue != last_ && since_s_ * 1e3 >= p.cue_min_interval_ms) {
      fx.cue_out = cue;
      last_ = cue;
      since_s_ = 0.0;
    }
  }

 private:
  bool adaptive_;
  uint32_t last_ = kCueNone;
  double since_s_ = std::numeric_limits<double>::infinity();
  ReactionEstimator est_;
};

/// §4.3.2 FVL with the trainer model, eq. 4.2–4.3, and §4.3.5 its adaptive variant (4.5).
/// Both nodes decide pause/play from the same f_t − f_s (the trainer node's model device reads
/// pause_model); the student node adds the correction T_c.
class FvlModel final : public Strategy {
 public:
  FvlModel(const StrategyInfo& row, bool adaptive) noexcept : Strategy(row), adaptive_(adaptive) {}
  void Reset() noexcept override {
    paused_s_ = 0.0;
    episode_s_ = 0.0;
    resume_left_s_ = 0.0;
    dwell_left_s_ = 0.0;
    pausing_ = false;
    est_.Reset();
  }
  double paused_s() const noexcept override { return paused_s_; }
  void Apply(const StrategyParams& p, const StrategyInput& in, SceneOutput& out,
             StrategyEffects& fx) noexcept override {
    if (!in.scene) return;
    const ForcePair f = Forces(in);
    fx.force_error_N = f.e;
    // eq. 4.2, once the trainer is in the task (|f_t| ≥ f_engage). A trainer does not wait
    // for ever: after max_pause_s in one pause the model plays for resume_s whatever the error
    // (a paused velocity-dependent model holds a force the student may never meet).
    // Once paused, the model plays again only below f_tol − play_hysteresis_N, and a decision
    // holds for pause_dwell_ms while the model is in the task with a valid peer.
    const double dt = in.scene->dt_s;
    const bool engaged = f.valid && std::abs(f.f_t) >= p.f_engage_N;
    const double tol = pausing_ ? std::max(0.0, p.f_tol_N - p.play_hysteresis_N) : p.f_tol_N;
    bool pause = engaged && std::abs(f.e) >= tol;
    if (engaged && pause != pausing_ && dwell_left_s_ > 0.5 * dt) pause = pausing_;
    dwell_left_s_ = std::max(0.0, dwell_left_s_ - dt);
    if (resume_left_s_ > 0.0) {
      resume_left_s_ -= dt;
      pause = false;
    } else if (pause) {
      episode_s_ += dt;
      if (p.max_pause_s > 0.0 && episode_s_ > p.max_pause_s) {
        pause = false;
        episode_s_ = 0.0;
        resume_left_s_ = p.resume_s;
      }
    } else {
      episode_s_ = 0.0;
    }
    if (pause != pausing_) dwell_left_s_ = p.pause_dwell_ms * 1e-3;
    pausing_ = pause;
    fx.pause_model = pause;
    if (pause) paused_s_ += dt;
    fx.paused_s = paused_s_;
    double scale = 1.0;
    if (adaptive_) {
      est_.Configure({p.f_tol_N, p.kp_ref, p.recovery_ref_s});
      est_.Update(in.scene->dt_s, f.e);
      const double kp = est_.kp();
      fx.kp_estimate = kp;
      if (kp > 0.0) scale = std::clamp(p.kp_ref / kp, 1.0 / p.adapt_max, p.adapt_max);  // 4.5
      fx.gain_scale = scale;
    }
    // eq. 4.3: T_c = γ·(f_t − f_s) whenever |f_t − f_s| ≥ f_tol while the trainer is in the
    // task — independent of the pause decision above, whose hysteresis, dwell and
    // max_pause_s/resume_s only decide when the model's reference stops (eq. 4.2).
    const bool correct = engaged && std::abs(f.e) >= p.f_tol_N;
    if (in.role != Role::kStudent || !correct) return;
    const Eigen::Vector3d a = TaskAxis(in);
    const double g = PeerGain(in);
    if (out.causality == Causality::kAdmittance) {
      fx.correction_W = g * scale * p.gamma2_mps_per_N * f.e * a;  // eq. 4.3, velocity
      out.v_d_W += fx.correction_W;
    } else {
      fx.correction_W = g * scale * p.gamma1 * f.e * a;  // eq. 4.3, force
      out.f_d_W += fx.correction_W;
      out.f_peer_W += fx.correction_W;
    }
  }

 private:
  bool adaptive_;
  double paused_s_ = 0.0, episode_s_ = 0.0, resume_left_s_ = 0.0, dwell_left_s_ = 0.0;
  bool pausing_ = false;
  ReactionEstimator est_;
};

template <class T, bool... kArgs>
std::unique_ptr<Strategy> MakeAs(const StrategyInfo& row) {
  return std::make_unique<T>(row, kArgs...);
}

// THE strategy table: one row per strategy, in wire-code order (the row's index is its wire
// code, HapticStateMsg::strategy: append new rows, never reorder). README "How to add a
// strategy".
// clang-format off
constexpr StrategyInfo kStrategies[] = {
  // name, wire code, factory, needs a peer, trainer's avatar, model trainer, study group,
  // thesis, parameters it reads, description.
  {"control", 0, MakeAs<Control>, false, false, false, "control", "—", "",
   "scene unchanged (the control group)"},
  {"enhanced", 1, MakeAs<Enhanced>, false, false, false, "enhanced", "§4.1, eq. 4.1",
   "visual acoustic haptic v_prime_mps",
   "indicators and acoustic cues on or off; haptic: the tool moves only while the force is in the band"},
  {"hvo", 2, MakeAs<Hvo>, true, false, false, "hvo", "§4.2.2, §4.3.5",
   "hvo_cues f_engage_N cue_threshold_N cue_min_interval_ms cue_repeat_ms cue_spec_sign",
   "haptic observation: the trainer feels the student's force and warns by spoken cues"},
  {"fd1", 3, MakeAs<Fd1>, true, true, false, "fd", "§4.2.3 v1", "fd_force_gain",
   "force display: the student balances the trainer's force and sees the trainer's tool"},
  {"fd2", 4, MakeAs<Fd2>, true, false, false, "fd2", "§4.2.3 v2",
   "f0_N beta_N_per_m trainer_feels_student",
   "force display v2: the student balances f0 + beta * the trainer's perpendicular displacement"},
  {"fvl", 5, MakeAs<Fvl>, true, false, false, "fvl", "§4.2.4",
   "gamma_per_s gamma_f_N_per_m trainer_feels_student",
   "force-velocity link: the trainer's perpendicular displacement corrects the student's velocity (force)"},
  {"hvo_model", 6, MakeAs<HvoModel, false>, true, false, true, "hvo-model", "§4.3.2",
   "cue_threshold_N cue_min_interval_ms cue_spec_sign",
   "HVO with the trainer model: the trainer node cues by f_t - f_s"},
  {"fd_model", 7, MakeAs<Fd1>, true, true, true, "fd-model", "§4.3.2", "fd_force_gain",
   "FD v1 with the trainer model's force and tool"},
  {"fvl_model", 8, MakeAs<FvlModel, false>, true, false, true, "fvl-model",
   "§4.3.2, eq. 4.2–4.3",
   "f_tol_N play_hysteresis_N pause_dwell_ms f_engage_N max_pause_s resume_s gamma1 gamma2_mps_per_N",
   "FVL with the trainer model: the model pauses while the force error is beyond f_tol, the student is corrected by gamma * error"},
  {"hvo_adaptive", 9, MakeAs<HvoModel, true>, true, false, true, "hvo-adaptive", "§4.3.5",
   "cue_threshold_N cue_min_interval_ms cue_spec_sign much_factor kp_ref recovery_ref_s",
   "HVO-model escalating to \"much larger / less\" for a large error or a slowly reacting student"},
  {"fvl_adaptive", 10, MakeAs<FvlModel, true>, true, false, true, "fvl-adaptive",
   "§4.3.5, eq. 4.5–4.7",
   "f_tol_N play_hysteresis_N pause_dwell_ms f_engage_N max_pause_s resume_s gamma1 gamma2_mps_per_N kp_ref recovery_ref_s adapt_max",
   "FVL-model with gamma scaled by K_p,ref / K_p, the student's estimated reaction"},
};
// clang-format on

constexpr bool WireCodesAreIndices() {
  for (std::size_t i = 0; i < std::size(kStrategies); ++i) {
    if (kStrategies[i].wire_code != i) return false;
  }
  return true;
}
static_assert(WireCodesAreIndices(), "kStrategies: a row's wire code is its index");
static_assert(std::size(kStrategies) < 255, "wire code 255 means unknown");

/// '|' would end a markdown table cell.
std::string Cell(const std::string& text) {
  std::string out;
  for (const char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string ParamsCell(const StrategyInfo& row) {
  std::istringstream words(row.params);
  std::string out, w;
  while (words >> w) {
    out += (out.empty() ? "" : ", ") +
           ("`" + w + "` [" + core::FormatNumber(ParameterDefault(w)) + "]");
  }
  return out.empty() ? "—" : out;
}

const char* YesNo(bool b) { return b ? "yes" : "—"; }
}  // namespace

const std::vector<StrategyInfo>& Strategies() {
  static const std::vector<StrategyInfo> rows(std::begin(kStrategies), std::end(kStrategies));
  return rows;
}

const StrategyInfo* FindStrategy(std::string_view name) noexcept {
  for (const StrategyInfo& row : Strategies()) {
    if (name == row.name) return &row;
  }
  return nullptr;
}

const StrategyInfo* StrategyByWireCode(int code) noexcept {
  const auto& rows = Strategies();
  if (code < 0 || code >= static_cast<int>(rows.size())) return nullptr;
  return &rows[static_cast<std::size_t>(code)];
}

bool ShowsTrainerAvatar(std::string_view strategy) noexcept {
  const StrategyInfo* row = FindStrategy(strategy);
  return row && row->shows_trainer_avatar;
}

bool ShowsTrainerAvatar(int index) noexcept {
  const StrategyInfo* row = StrategyByWireCode(index);
  return row && row->shows_trainer_avatar;
}

const std::vector<std::string>& StrategyNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const StrategyInfo& row : Strategies()) v.emplace_back(row.name);
    return v;
  }();
  return names;
}

const StrategyInfo& StrategyRow(const std::string& name) {
  if (const StrategyInfo* row = FindStrategy(name)) return *row;
  std::string list;
  for (const auto& n : StrategyNames()) list += (list.empty() ? "" : ", ") + n;
  throw core::InputError("unknown training strategy '" + name + "' (accepted: " + list + ")");
}

std::unique_ptr<Strategy> MakeStrategy(const std::string& name) {
  const StrategyInfo& row = StrategyRow(name);
  return row.make(row);
}

std::string StrategyHelp() {
  std::size_t width = 0;
  for (const StrategyInfo& row : Strategies()) width = std::max(width, std::strlen(row.name));
  std::string out;
  for (const StrategyInfo& row : Strategies()) {
    out += "\n  " + std::string(row.name) + std::string(width + 2 - std::strlen(row.name), ' ') +
           row.description;
  }
  return out;
}

std::string StrategyTableMarkdown() {
  std::string out =
      "| wire code | name | thesis | study group | needs a peer | trainer's avatar | trainer "
      "model (study) | parameters [default] | what |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const StrategyInfo& row : Strategies()) {
    out += "| " + std::to_string(row.wire_code) + " | `" + row.name + "` | " + row.thesis + " | `" +
           row.study_group + "` | " + YesNo(row.needs_peer) + " | " +
           YesNo(row.shows_trainer_avatar) + " | " + YesNo(row.model_trainer) + " | " +
           ParamsCell(row) + " | " + Cell(row.description) + " |\n";
  }
  return out;
}

}  // namespace hvt::training
