// The training strategies of thesis Ch. 4 (SPEC §6), registered by name. Every strategy is a
// small class with its per-user state; Apply() is noexcept and allocates nothing.
//
// Force conventions (README "Sign conventions"): f_meas_W is the force the person applies to
// the device; the task force of a user is f = f_meas·a, a = task_axis_W. f_d_W is the force on
// the tool (on the hand): a force the person must balance by pushing along +a is f_d = −f·a.
#include <algorithm>
#include <cmath>
#include <limits>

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
  const char* Name() const noexcept override { return "control"; }
  bool NeedsPeer() const noexcept override { return false; }
  void Reset() noexcept override {}
  void Apply(const StrategyParams&, const StrategyInput&, SceneOutput&,
             StrategyEffects&) noexcept override {}
};

/// §4.1: visual and acoustic enhancement on/off; haptic enhancement eq. 4.1.
class Enhanced final : public Strategy {
 public:
  const char* Name() const noexcept override { return "enhanced"; }
  bool NeedsPeer() const noexcept override { return false; }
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
  const char* Name() const noexcept override { return "hvo"; }
  bool NeedsPeer() const noexcept override { return true; }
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
class Fd1 : public Strategy {
 public:
  explicit Fd1(const char* name) : name_(name) {}
  const char* Name() const noexcept override { return name_; }
  bool NeedsPeer() const noexcept override { return true; }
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

 private:
  const char* name_;
};

/// §4.2.3 FD v2: f_s,ref = f0 + β·Δy presses the student along the task axis.
class Fd2 final : public Strategy {
 public:
  const char* Name() const noexcept override { return "fd2"; }
  bool NeedsPeer() const noexcept override { return true; }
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
  const char* Name() const noexcept override { return "fvl"; }
  bool NeedsPeer() const noexcept override { return true; }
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
/// console would (DESIGN "A training session"); the student node only records f_t − f_s.
class HvoModel final : public Strategy {
 public:
  explicit HvoModel(bool adaptive) : adaptive_(adaptive) {}
  const char* Name() const noexcept override { return adaptive_ ? "hvo_adaptive" : "hvo_model"; }
  bool NeedsPeer() const noexcept override { return true; }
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
  explicit FvlModel(bool adaptive) : adaptive_(adaptive) {}
  const char* Name() const noexcept override { return adaptive_ ? "fvl_adaptive" : "fvl_model"; }
  bool NeedsPeer() const noexcept override { return true; }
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

const char* const kNames[] = {"control",   "enhanced",     "hvo",         "fd1",
                              "fd2",       "fvl",          "hvo_model",   "fd_model",
                              "fvl_model", "hvo_adaptive", "fvl_adaptive"};

std::unique_ptr<Strategy> Make(int i) {
  switch (i) {
    case 0:
      return std::make_unique<Control>();
    case 1:
      return std::make_unique<Enhanced>();
    case 2:
      return std::make_unique<Hvo>();
    case 3:
      return std::make_unique<Fd1>("fd1");
    case 4:
      return std::make_unique<Fd2>();
    case 5:
      return std::make_unique<Fvl>();
    case 6:
      return std::make_unique<HvoModel>(false);
    case 7:
      return std::make_unique<Fd1>("fd_model");
    case 8:
      return std::make_unique<FvlModel>(false);
    case 9:
      return std::make_unique<HvoModel>(true);
    case 10:
      return std::make_unique<FvlModel>(true);
    default:
      return nullptr;
  }
}

}  // namespace

bool ShowsTrainerAvatar(std::string_view strategy) noexcept {
  return strategy == "fd1" || strategy == "fd_model";
}

bool ShowsTrainerAvatar(int index) noexcept {
  const auto& names = StrategyNames();
  return index >= 0 && index < static_cast<int>(names.size()) &&
         ShowsTrainerAvatar(std::string_view(names[static_cast<std::size_t>(index)]));
}

const std::vector<std::string>& StrategyNames() {
  static const std::vector<std::string> names(std::begin(kNames), std::end(kNames));
  return names;
}

std::unique_ptr<Strategy> MakeStrategy(const std::string& name) {
  const auto& names = StrategyNames();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return Make(static_cast<int>(i));
  }
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw core::InputError("unknown training strategy '" + name + "' (accepted: " + list + ")");
}

}  // namespace hvt::training
