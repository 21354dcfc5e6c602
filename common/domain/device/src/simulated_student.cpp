#include <algorithm>
#include <cmath>

#include "hvt/core/error.hpp"
#include "hvt/device/simulated_people.hpp"

namespace hvt::device {
namespace {

constexpr double kPi = 3.14159265358979323846;
// A channel must have delivered for this long in a trial to count for e(n) [s].
constexpr double kMinEvidenceS = 0.1;

int Index(Channel c) { return static_cast<int>(c); }

/// Sign cue of a 3-state indicator (1 too small, 2 correct, 3 too large): the force error it
/// stands for (positive = push more). Returns false for 0 (nothing shown) or unknown codes.
bool SignCue(uint8_t code, double& value_N) {
  switch (code) {
    case 1:
      value_N = kSignCueN;
      return true;
    case 2:
      value_N = 0.0;
      return true;
    case 3:
      value_N = -kSignCueN;
      return true;
    default:
      return false;
  }
}

/// training::CueCode → force error it stands for. False for 0 or an unknown code.
bool VerbalCue(uint32_t code, double& value_N) {
  switch (code) {
    case 1:  // apply larger force
      value_N = kSignCueN;
      return true;
    case 2:  // apply less force
      value_N = -kSignCueN;
      return true;
    case 3:  // apply much larger force
      value_N = 2.0 * kSignCueN;
      return true;
    case 4:  // apply much less force
      value_N = -2.0 * kSignCueN;
      return true;
    case 5:  // correct, keep it
      value_N = 0.0;
      return true;
    default:
      return false;
  }
}

void Require(bool ok, const std::string& what) {
  if (!ok) throw core::InputError("student: " + what);
}

}  // namespace

TwoRateConstants SmithPublishedConstants() noexcept {
  TwoRateConstants c;
  c.a_fast = 0.92;
  c.a_slow = 0.996;
  c.b_fast = 0.03;
  c.b_slow = 0.004;
  return c;
}

LearnerKind ParseLearner(const std::string& name) {
  if (name == "two-rate") return LearnerKind::kTwoRate;
  if (name == "emken") return LearnerKind::kEmken;
  throw core::InputError("unknown learner '" + name + "' (accepted: two-rate, emken)");
}

const char* LearnerName(LearnerKind k) noexcept {
  return k == LearnerKind::kEmken ? "emken" : "two-rate";
}

const char* ChannelName(Channel c) noexcept {
  switch (c) {
    case Channel::kVisual:
      return "visual";
    case Channel::kAcoustic:
      return "acoustic";
    case Channel::kVerbal:
      return "verbal";
    case Channel::kHaptic:
      return "haptic";
    case Channel::kPicture:
      return "picture";
    default:
      return "";
  }
}

// Project defaults (README "Channels"): reading a bar on the screen is the most reliable
// sign, a sound less so, a spoken phrase is heard once; force on the hand follows Weber's
// law; the between-trial picture is read off a plot after the fact.
const std::array<ChannelConstants, kChannelCount> kChannels = {{
    {0.5, 0.0},   // visual
    {1.0, 0.0},   // acoustic
    {1.0, 0.0},   // verbal
    {0.2, 0.07},  // haptic: σ = 0.07·|f| + 0.2 N (force JND ≈ 7 %, Pang, Tan & Durlach 1991)
    {3.0, 0.0},   // picture
}};

double CombineTrialErrors(const std::array<double, kChannelCount>& e_N,
                          const std::array<double, kChannelCount>& sigma_N,
                          const std::array<bool, kChannelCount>& valid,
                          double* sigma_out) noexcept {
  double num = 0.0, den = 0.0;
  for (int c = 0; c < kChannelCount; ++c) {
    if (!valid[c] || !(sigma_N[c] > 0.0)) continue;
    const double w = 1.0 / (sigma_N[c] * sigma_N[c]);
    num += w * e_N[c];
    den += w;
  }
  if (sigma_out) *sigma_out = den > 0.0 ? 1.0 / std::sqrt(den) : HUGE_VAL;
  return den > 0.0 ? num / den : 0.0;
}

double ShrinkError(double e_N, double sigma_N, double prior_sd_N) noexcept {
  if (!std::isfinite(sigma_N)) return 0.0;
  const double p2 = prior_sd_N * prior_sd_N;
  return p2 > 0.0 ? e_N * p2 / (p2 + sigma_N * sigma_N) : 0.0;
}

SimulatedStudent::SimulatedStudent(const StudentConfig& c)
    : c_(c), learner_(c.learning), emken_(c.emken), rng_(c.seed) {
  Require(c.emken.f >= 0.0 && c.emken.f <= 1.0 && c.emken.g >= 0.0 && c.emken.g <= 1.0,
          "emken_f and emken_g must be in [0, 1]");
  Require(c.kp_per_s >= 0.0, "kp must be >= 0 [1/s]");
  Require(c.ts_s >= 0.0, "ts must be >= 0 [s]");
  Require(c.tau_s >= 0.0 && c.tau_s <= kMaxDeadTimeS,
          "tau must be in [0, " + core::FormatNumber(kMaxDeadTimeS) + "] s");
  Require(c.tremor_N >= 0.0, "tremor must be >= 0 [N]");
  Require(c.band_min_N < c.band_max_N, "band_min must be below band_max");
  Require(c.max_correction_N > 0.0, "max_correction must be > 0 [N]");
  Require(c.prior_sd_N > 0.0, "prior_sd must be > 0 [N]");
  Require(c.arm.speed_mps > 0.0 && c.arm.reach_m > 0.0 && c.arm.max_force_N > 0.0 &&
              c.arm.stiffness_N_per_m >= 0.0 && c.arm.damping_Ns_per_m >= 0.0 &&
              c.arm.ramp_s >= 0.0 && c.arm.contact_force_N > 0.0,
          "speed, reach, max_force and contact_force must be > 0; stiffness, damping and "
          "ramp >= 0");
  const double an = c.arm.axis.norm();
  Require(an > 1e-9, "axis must not be zero");
  c_.arm.axis /= an;
  delay_n_ = static_cast<std::size_t>(std::lround(c.tau_s / kReactionTickS));
  delay_.assign(delay_n_ + 1, 0.0);
  a_lag_ = c.ts_s > 0.0 ? std::exp(-kReactionTickS / c.ts_s) : 0.0;
  tremor_phase_ = 2.0 * kPi * std::uniform_real_distribution<double>(0.0, 1.0)(rng_);
}

double SimulatedStudent::Noise(Channel c) noexcept { return glance_noise_[Index(c)]; }

void SimulatedStudent::BeginTrial(const Sensation& s) noexcept {
  in_trial_ = false;
  trace_.pushing = trace_.passive = false;
  trace_.correction_N = trace_.reaction_N_per_s = trace_.input_N = 0.0;
  std::fill(delay_.begin(), delay_.end(), 0.0);
  delay_head_ = 0;
  sum_.fill(0.0);
  sum_sigma_.fill(0.0);
  count_.fill(0);
  sum_thrust_ = sum_correction_ = 0.0;
  push_ticks_ = 0;
  verbal_until_s_ = -1.0;
  if (s.shown) verbal_seq_ = s.shown->verbal_cue_seq;  // a cue of the last trial is old news
  next_tick_s_ = s.t_s;
  next_glance_s_ = s.t_s;
}

void SimulatedStudent::Learn(double e_N) noexcept {
  if (c_.learner == LearnerKind::kEmken) {
    emken_.Update(e_N);
  } else {
    learner_.Update(e_N);
  }
  last_error_N_ = e_N;
  ++trials_learned_;
}

void SimulatedStudent::EndTrial() noexcept {
  if (!trial_was_running_) return;
  trial_was_running_ = false;
  std::array<double, kChannelCount> e{}, sigma{};
  std::array<bool, kChannelCount> valid{};
  const auto min_ticks = static_cast<uint64_t>(kMinEvidenceS / kReactionTickS);
  for (int c = 0; c < kChannelCount; ++c) {
    if (c == Index(Channel::kPicture) || count_[c] < min_ticks) continue;
    valid[c] = true;
    e[c] = sum_[c] / static_cast<double>(count_[c]);
    // Glance noise averages over the independent glances; a sign cannot say where inside the
    // band he is (uniform over ±kSignCueN).
    const double glances =
        std::max(1.0, static_cast<double>(count_[c]) * kReactionTickS / kGlanceS);
    const double s_noise = sum_sigma_[c] / static_cast<double>(count_[c]) / std::sqrt(glances);
    const bool sign = c == Index(Channel::kVisual) || c == Index(Channel::kAcoustic) ||
                      c == Index(Channel::kVerbal);
    sigma[c] = std::sqrt(s_noise * s_noise + (sign ? kSignCueN * kSignCueN / 3.0 : 0.0));
  }
  if (push_ticks_ >= min_ticks) {
    // Fig. 5.4, shown to every group: his mean thrust against the band. The plan error is what
    // the plot shows plus what he had added on top of his plan during the trial.
    const int p = Index(Channel::kPicture);
    const double n = static_cast<double>(push_ticks_);
    valid[p] = true;
    sigma[p] = kChannels[p].sigma_N;
    e[p] = band_centre_N_ - sum_thrust_ / n + sum_correction_ / n + sigma[p] * normal_(rng_);
  }
  double sigma_e = 0.0;
  const double e_combined = CombineTrialErrors(e, sigma, valid, &sigma_e);
  Learn(ShrinkError(e_combined, sigma_e, c_.prior_sd_N));
}

void SimulatedStudent::ReactionTick(const Sensation& s, double u_N) noexcept {
  const Presentation* P = s.shown;
  const double t = s.t_s;
  if (t >= next_glance_s_) {
    for (double& n : glance_noise_) n = normal_(rng_);
    next_glance_s_ += kGlanceS;
    if (next_glance_s_ <= t) next_glance_s_ = t + kGlanceS;
  }
  // Perceived error signals of this tick [N], positive = "push more".
  std::array<double, kChannelCount> sig{}, sd{};
  std::array<bool, kChannelCount> on{};
  double v = 0.0;
  if (P && SignCue(P->force_indicator, v)) {
    const int k = Index(Channel::kVisual);
    sd[k] = kChannels[k].sigma_N;
    sig[k] = v + sd[k] * glance_noise_[k];
    on[k] = true;
  }
  if (P && SignCue(P->acoustic_cue, v)) {
    const int k = Index(Channel::kAcoustic);
    sd[k] = kChannels[k].sigma_N;
    sig[k] = v + sd[k] * glance_noise_[k];
    on[k] = true;
  }
  if (P && P->verbal_cue_seq != verbal_seq_) {
    verbal_seq_ = P->verbal_cue_seq;
    if (VerbalCue(P->verbal_cue, v)) {
      const int k = Index(Channel::kVerbal);
      verbal_value_N_ = v + kChannels[k].sigma_N * normal_(rng_);  // heard once
      verbal_until_s_ = t + kVerbalHoldS;
    }
  }
  if (t < verbal_until_s_) {
    const int k = Index(Channel::kVerbal);
    sd[k] = kChannels[k].sigma_N;
    sig[k] = verbal_value_N_;
    on[k] = true;
  }
  const int h = Index(Channel::kHaptic);
  const double f_foreign = s.f_render_W.dot(c_.arm.axis);
  const double sd_h =
      kChannels[h].weber * (std::abs(u_N) + std::abs(f_foreign)) + kChannels[h].sigma_N;
  const double felt = f_foreign + sd_h * glance_noise_[h];
  const bool passive = trace_.passive;
  if (!passive && std::abs(felt) > kHapticDetectSigma * sd_h) {
    // FVL: a correction mixed into the interaction force, told apart from his own force.
    sd[h] = sd_h;
    sig[h] = felt;
    on[h] = true;
  }

  // Eq. 4.8 on the reliability-weighted perceived error: dead time, then first-order lag.
  double num = 0.0, den = 0.0;
  for (int k = 0; k < kChannelCount; ++k) {
    if (!on[k]) continue;
    const double w = 1.0 / (sd[k] * sd[k]);
    num += w * sig[k];
    den += w;
  }
  const double e_in = den > 0.0 ? num / den : 0.0;
  delay_[delay_head_] = e_in;
  delay_head_ = (delay_head_ + 1) % delay_.size();
  const double e_delayed = delay_[delay_head_];  // written delay_n_ ticks ago
  double& y = trace_.reaction_N_per_s;
  y = a_lag_ * y + (1.0 - a_lag_) * c_.kp_per_s * e_delayed;
  trace_.input_N = e_in;
  if (trace_.pushing) {
    // The reaction is a rate (thesis §4.3.5: the time a correction stays on is ∝ 1/K_p;
    // crossover model of McRuer: an operator controlling force integrates the error).
    trace_.correction_N = std::clamp(trace_.correction_N + kReactionTickS * y, -c_.max_correction_N,
                                     c_.max_correction_N);
  }

  // Evidence for the end of the trial.
  if (trace_.pushing) {
    for (int k = 0; k < kChannelCount; ++k) {
      if (!on[k]) continue;
      sum_[k] += trace_.correction_N + sig[k];
      sum_sigma_[k] += sd[k];
      ++count_[k];
    }
    sum_thrust_ += u_N;
    sum_correction_ += trace_.correction_N;
    ++push_ticks_;
  } else if (passive && std::abs(felt) >= c_.arm.contact_force_N) {
    // FD: the trainer's force on his passive hand is the force to learn.
    sum_[h] += std::abs(felt) - planned_N();
    sum_sigma_[h] += sd_h;
    ++count_[h];
  }
}

Eigen::Vector3d LimitHandForceRate(Eigen::Vector3d& f_out, const Eigen::Vector3d& f_intent,
                                   double dt_s) noexcept {
  Eigen::Vector3d df = f_intent - f_out;
  if (!df.allFinite()) return f_out;
  const double max = kMaxHandForceRateNps * std::max(0.0, dt_s), n = df.norm();
  if (n > max) df *= max / n;
  f_out += df;
  return f_out;
}

Eigen::Vector3d SimulatedStudent::Step(const Sensation& s) noexcept {
  return LimitHandForceRate(f_out_W_, Intent(s), s.dt_s);
}

Eigen::Vector3d SimulatedStudent::Intent(const Sensation& s) noexcept {
  const Presentation* P = s.shown;
  const bool running = P && P->trial_running;
  const uint32_t trial = P ? P->trial : 0;
  if (!started_) {
    started_ = true;
    home_W_ = s.p_W;
    trial_ = trial;
    BeginTrial(s);
  } else if (trial != trial_) {
    EndTrial();
    trial_ = trial;
    BeginTrial(s);
  }
  if (running) {
    ever_running_ = true;
    trial_was_running_ = true;
  }
  if (P && P->band_max_N > P->band_min_N) {
    band_centre_N_ = 0.5 * (P->band_min_N + P->band_max_N);
  } else {
    band_centre_N_ = 0.5 * (c_.band_min_N + c_.band_max_N);
  }
  const ArmConfig& arm = c_.arm;
  const Eigen::Vector3d& ax = arm.axis;
  // Before any session (nothing ever running) he drills freely, so a bare
  // `--operator student` works without a trainer console.
  const bool active = running || (!ever_running_ && !(P && P->session));
  if (!active) {
    // Between trials: the hand rests on the handle (damps the motion, no push).
    in_trial_ = false;
    trace_.pushing = false;
    trace_.thrust_N = 0.0;
    next_tick_s_ = s.t_s;  // perception resumes with the next trial, no catching up
    // Between trials he withdraws the tool to where he started the session (out of the hole
    // drilled), then rests there: a firm arm spring, bounded by his strength.
    return WithdrawForce(home_W_, s.p_W, s.v_W, arm);
  }
  if (!in_trial_) {
    in_trial_ = true;
    p_start_W_ = s.p_W;
    t_start_ = s.t_s;
    approach_s0_ = ax.dot(s.p_W);
    approach_t0_ = s.t_s;
    trace_.pushing = false;
    was_passive_ = false;
    end_seen_s_ = -1.0;
  }
  trace_.passive = P && P->avatar;
  if (was_passive_ && !trace_.passive) {
    // The avatar went away mid-trial (a switch from FD): he performs again from where he is,
    // not from the trial start (its approach target ran on while he held still).
    approach_s0_ = ax.dot(s.p_W);
    approach_t0_ = s.t_s;
    trace_.pushing = false;
  }
  // He recognises the end point when his screen says so (T_simstop), after his dead time τ,
  // stops pushing and holds the tool where it is until the trial ends. (Before, he drilled on
  // until the session stopped the trial: in a trial the trainer stops by hand, into the
  // overshoot.)
  if (P && P->end_point_reached && end_seen_s_ < 0.0) end_seen_s_ = s.t_s;
  if (end_seen_s_ >= 0.0 && s.t_s >= end_seen_s_ + c_.tau_s) {
    trace_.pushing = false;
    trace_.thrust_N = 0.0;
    u_last_N_ = 0.0;
    Eigen::Vector3d off = p_start_W_ - s.p_W;
    off -= ax * ax.dot(off);
    return arm.stiffness_N_per_m * off - arm.damping_Ns_per_m * s.v_W;
  }

  // Arm around an intended position: the trial start (passive, off-axis) or the moving
  // approach target.
  const double s0 = approach_s0_;
  const double tau = s.t_s - approach_t0_;
  double s_target = s0 + arm.speed_mps * tau, v_target = arm.speed_mps;
  if (s_target >= s0 + arm.reach_m) {
    s_target = s0 + arm.reach_m;
    v_target = 0.0;
  }
  Eigen::Vector3d f;
  double u = 0.0;
  if (trace_.passive) {
    // FD: watches the trainer's avatar and holds his hand still against the device, where it
    // is when the avatar appears (trial start, or mid-trial at a switch), starting from the
    // force he applies then and matching the force he feels (integral of the position error).
    if (!was_passive_) {
      p_hold_W_ = s.p_W;
      hold_bias_N_ = ax.dot(f_out_W_);
    }
    trace_.pushing = false;
    const double e_ax = ax.dot(p_hold_W_ - s.p_W);
    hold_bias_N_ =
        std::clamp(hold_bias_N_ + s.dt_s * arm.stiffness_N_per_m / kHoldIntegralTimeS * e_ax,
                   -arm.max_force_N, arm.max_force_N);
    f = ax * hold_bias_N_ + arm.stiffness_N_per_m * (p_hold_W_ - s.p_W) -
        arm.damping_Ns_per_m * s.v_W;
    u = f.dot(ax);
  } else if (!trace_.pushing) {
    Eigen::Vector3d x_t = p_start_W_ + ax * (s_target - ax.dot(p_start_W_));
    f = arm.stiffness_N_per_m * (x_t - s.p_W) + arm.damping_Ns_per_m * (ax * v_target - s.v_W);
    const double n = f.norm();
    if (n > arm.max_force_N) f *= arm.max_force_N / n;
    u = f.dot(ax);
    if (tau > 0.1 && u >= arm.contact_force_N && ax.dot(s.v_W) < arm.speed_mps / 3.0) {
      trace_.pushing = true;  // the tool stopped although he pushes: the work piece
      t_contact_ = s.t_s;
      f_contact_ = u;
      push_deepest_ = ax.dot(s.p_W);
    }
  }
  was_passive_ = trace_.passive;
  if (trace_.pushing) {
    const double r = arm.ramp_s > 0.0 ? std::min(1.0, (s.t_s - t_contact_) / arm.ramp_s) : 1.0;
    const double tremor =
        c_.tremor_N * std::sin(2.0 * kPi * c_.tremor_frequency_hz * s.t_s + tremor_phase_);
    u = f_contact_ + (planned_N() - f_contact_) * r + trace_.correction_N + tremor;
    // Pushed back by the display (FD v2 presses harder than he pushes), his arm resists being
    // moved behind the deepest point of this push like a spring: he is not thrown out of the
    // hole.
    const double s_now = ax.dot(s.p_W);
    push_deepest_ = std::max(push_deepest_, s_now);
    const double back = push_deepest_ - s_now;
    if (back > 0.0) {
      u += arm.stiffness_N_per_m * back - arm.damping_Ns_per_m * std::min(0.0, ax.dot(s.v_W));
    }
    u = std::clamp(u, 0.0, arm.max_force_N);
    // Off the axis the arm holds the line of the trial start.
    Eigen::Vector3d d = p_start_W_ - s.p_W;
    d -= ax * ax.dot(d);
    Eigen::Vector3d v_off = s.v_W - ax * ax.dot(s.v_W);
    f = ax * u + arm.stiffness_N_per_m * d - arm.damping_Ns_per_m * v_off;
  }
  trace_.thrust_N = u;
  u_last_N_ = u;

  // The person's perception and reaction run at kReactionTickS whatever the substep.
  while (s.t_s + 1e-12 >= next_tick_s_) {
    ReactionTick(s, u);
    next_tick_s_ += kReactionTickS;
  }
  return f;
}

}  // namespace hvt::device
