#include <algorithm>
#include <cmath>

#include "hvt/core/error.hpp"
#include "hvt/device/simulated_people.hpp"

namespace hvt::device {

Eigen::Vector3d WithdrawForce(const Eigen::Vector3d& home, const Eigen::Vector3d& p,
                              const Eigen::Vector3d& v, const ArmConfig& arm) noexcept {
  // The arm's own stiffness, critically damped on the mass the hand feels in free space (the
  // VR-independent control's minimum admittance, 5 kg), and a third of the strongest push: a
  // person pulls the tool out calmly. (4× the stiffness, damped for the display's 23 kg and
  // bounded at the strongest push, made the hand and the admittance ring at ±120 N between
  // trials, seen on the trainer's dashboard.)
  //
  // Along the hole first: while the tool is more than kOutOfHoleM ahead of home along the task
  // axis it is pulled straight back along the axis and held on its line across it (a drill is
  // pulled out of its hole, not levered sideways); then the spring takes it home.
  constexpr double kFeltMassKg = 5.0;
  constexpr double kOutOfHoleM = 0.005;
  const double k = arm.stiffness_N_per_m;
  const double d = 2.0 * std::sqrt(k * kFeltMassKg);
  Eigen::Vector3d to_home = home - p;
  const double along = arm.axis.dot(to_home);  // < 0: ahead of home, in the work piece
  if (along < -kOutOfHoleM) to_home = arm.axis * along;
  Eigen::Vector3d f = k * to_home - d * v;
  const double n = f.norm();
  const double f_max = arm.max_force_N / 3.0;
  if (n > f_max) f *= f_max / n;
  return f;
}

namespace {

constexpr double kPi = 3.14159265358979323846;

void Require(bool ok, const std::string& what) {
  if (!ok) throw core::InputError("trainer: " + what);
}

}  // namespace

SimulatedTrainer::SimulatedTrainer(const TrainerConfig& c) : c_(c), rng_(c.seed) {
  Require(c.force_N > 0.0, "force must be > 0 [N]");
  Require(c.tremor_N >= 0.0 && c.drift_N >= 0.0 && c.trial_sd_N >= 0.0,
          "tremor, drift and trial_sd must be >= 0 [N]");
  Require(c.drift_time_s > 0.0, "drift_time must be > 0 [s]");
  Require(c.observe_max_m >= 0.0 && c.observe_lag_s >= 0.0,
          "observe_max and observe_lag must be >= 0");
  Require(c.arm.speed_mps > 0.0 && c.arm.reach_m > 0.0 && c.arm.max_force_N > 0.0 &&
              c.arm.stiffness_N_per_m >= 0.0 && c.arm.damping_Ns_per_m >= 0.0 &&
              c.arm.ramp_s >= 0.0 && c.arm.contact_force_N > 0.0,
          "speed, reach, max_force and contact_force must be > 0; stiffness, damping and "
          "ramp >= 0");
  const double an = c.arm.axis.norm(), on = c.observe_axis.norm();
  Require(an > 1e-9 && on > 1e-9, "axis and observe must not be zero");
  c_.arm.axis /= an;
  c_.observe_axis /= on;
  Require(std::abs(c_.arm.axis.dot(c_.observe_axis)) < 1e-6,
          "observe must be perpendicular to axis (FD v2 / FVL read Δy off the task axis)");
  tremor_phase_ = 2.0 * kPi * std::uniform_real_distribution<double>(0.0, 1.0)(rng_);
  trial_offset_N_ = c_.trial_sd_N * normal_(rng_);
}

Eigen::Vector3d SimulatedTrainer::Step(const Sensation& s) noexcept {
  return LimitHandForceRate(f_out_W_, Intent(s), s.dt_s);
}

Eigen::Vector3d SimulatedTrainer::Intent(const Sensation& s) noexcept {
  const Presentation* P = s.shown;
  const bool running = P && P->trial_running;
  const uint32_t trial = P ? P->trial : 0;
  if (!started_) {
    started_ = true;
    home_W_ = s.p_W;
    trial_ = trial;
  } else if (trial != trial_) {
    trial_ = trial;
    in_trial_ = false;
    trial_offset_N_ = c_.trial_sd_N * normal_(rng_);  // trial-to-trial variation
  }
  if (running) ever_running_ = true;
  const ArmConfig& arm = c_.arm;
  const Eigen::Vector3d& ax = arm.axis;
  const double h = s.dt_s;

  // Slow drift of his aim (Ornstein–Uhlenbeck, exact discretisation).
  const double a = std::exp(-h / c_.drift_time_s);
  drift_N_ = a * drift_N_ + c_.drift_N * std::sqrt(1.0 - a * a) * normal_(rng_);
  aim_N_ = c_.force_N + trial_offset_N_ + drift_N_;

  // Watching the student's force plot (FD v2, FVL): displace along the observation axis by
  // k·(correct − student thrust) while the student is drilling and he is the observer (holding
  // still with the student's force on his hand); otherwise come back to 0. While he performs
  // (FD v1) he does not displace: the drilling scene holds his tool on the hole's axis, and a
  // displacement built up against it sprang free across the axis when a switch let go of it.
  double dy_target = 0.0;
  if (P && P->peer_valid && running && held_in_trial_ && !done_) {
    const double n = P->task_axis_W.norm();
    const Eigen::Vector3d task = n > 1e-9 ? Eigen::Vector3d(P->task_axis_W / n) : ax;
    const double thrust = P->peer_force_W.dot(task);
    if (thrust >= arm.contact_force_N) {
      dy_target = std::clamp(c_.observe_gain_m_per_N * (c_.force_N - thrust), -c_.observe_max_m,
                             c_.observe_max_m);
    }
  }
  const double b = c_.observe_lag_s > 0.0 ? std::exp(-h / c_.observe_lag_s) : 0.0;
  dy_m_ = b * dy_m_ + (1.0 - b) * dy_target;

  const bool active = running || (!ever_running_ && !(P && P->session));
  if (!active) {
    in_trial_ = false;
    pushing_ = false;
    was_holding_ = false;
    // Between trials he withdraws the tool to where he started the session (out of the hole
    // drilled), then rests there: a firm arm spring, bounded by his strength.
    return WithdrawForce(home_W_, s.p_W, s.v_W, arm);
  }
  if (!in_trial_) {
    in_trial_ = true;
    pushing_ = false;
    done_ = false;
    held_in_trial_ = false;
    was_holding_ = false;
    p_start_W_ = s.p_W;
    t_start_ = s.t_s;
  }
  // A skilled trainer stops drilling when his screen says the end point is reached, and holds
  // the tool there until the trial ends (he does not drill on into the skull).
  if (P && P->end_point_reached) done_ = true;
  if (done_) {
    pushing_ = false;
    const Eigen::Vector3d line = p_start_W_ + c_.observe_axis * dy_m_;
    Eigen::Vector3d off = line - s.p_W;
    off -= ax * ax.dot(off);
    return arm.stiffness_N_per_m * off - arm.damping_Ns_per_m * s.v_W;
  }
  // Once he has held still in a trial (the student's force on his hand: HVO, FD v2, FVL), he
  // is the observer for the rest of it and keeps holding when that force vanishes (the student
  // stopped or finished), instead of starting to drill himself into free space.
  held_in_trial_ = held_in_trial_ || c_.hold || std::abs(s.f_render_W.dot(ax)) > c_.hold_force_N;
  holding_ = held_in_trial_;
  const Eigen::Vector3d line_W = p_start_W_ + c_.observe_axis * dy_m_;
  if (holding_) {
    // HVO, FD v2, FVL: he holds his device still and lets the student's force press on his
    // hand: along the task axis where it is when he starts holding (the trial start, or
    // mid-trial at a switch, not back at the trial start), from the force he applies then and
    // matching the force he feels (integral of the position error); across it on his line.
    if (!was_holding_) {
      was_holding_ = true;
      p_hold_W_ = s.p_W;
      hold_bias_N_ = ax.dot(f_out_W_);
    }
    pushing_ = false;
    const Eigen::Vector3d target = line_W + ax * ax.dot(p_hold_W_ - line_W);
    const double e_ax = ax.dot(target - s.p_W);
    hold_bias_N_ = std::clamp(hold_bias_N_ + h * arm.stiffness_N_per_m / kHoldIntegralTimeS * e_ax,
                              -arm.max_force_N, arm.max_force_N);
    return ax * hold_bias_N_ + arm.stiffness_N_per_m * (target - s.p_W) -
           arm.damping_Ns_per_m * s.v_W;
  }
  Eigen::Vector3d d = line_W - s.p_W;
  d -= ax * ax.dot(d);
  const Eigen::Vector3d v_off = s.v_W - ax * ax.dot(s.v_W);
  const Eigen::Vector3d f_off = arm.stiffness_N_per_m * d - arm.damping_Ns_per_m * v_off;
  if (!pushing_) {
    const double s0 = ax.dot(p_start_W_), tau = s.t_s - t_start_;
    double s_target = s0 + arm.speed_mps * tau, v_target = arm.speed_mps;
    if (s_target >= s0 + arm.reach_m) {
      s_target = s0 + arm.reach_m;
      v_target = 0.0;
    }
    double u = arm.stiffness_N_per_m * (s_target - ax.dot(s.p_W)) +
               arm.damping_Ns_per_m * (v_target - ax.dot(s.v_W));
    u = std::clamp(u, -arm.max_force_N, arm.max_force_N);
    if (tau > 0.1 && u >= arm.contact_force_N && ax.dot(s.v_W) < arm.speed_mps / 3.0) {
      pushing_ = true;
      t_contact_ = s.t_s;
      f_contact_ = u;
    } else {
      return ax * u + f_off;
    }
  }
  const double r = arm.ramp_s > 0.0 ? std::min(1.0, (s.t_s - t_contact_) / arm.ramp_s) : 1.0;
  const double tremor =
      c_.tremor_N * std::sin(2.0 * kPi * c_.tremor_frequency_hz * s.t_s + tremor_phase_);
  const double u =
      std::clamp(f_contact_ + (aim_N_ - f_contact_) * r + tremor, 0.0, arm.max_force_N);
  return ax * u + f_off;
}

}  // namespace hvt::device
