#include "hvt/training/trainer_model_device.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "hvt/core/error.hpp"
#include "hvt/identification/csv.hpp"
#include "hvt/identification/record.hpp"
#include "hvt/identification/regression.hpp"

namespace hvt::training {
namespace {

using core::InputError;

void CheckReference(const ReferenceProfile& r, const std::string& source) {
  if (r.t_s.size() != r.v_mps.size()) {
    throw InputError(source + ": t and velocity have different lengths (" +
                     std::to_string(r.t_s.size()) + " vs " + std::to_string(r.v_mps.size()) + ")");
  }
  if (!r.a_mps2.empty() && r.a_mps2.size() != r.v_mps.size()) {
    throw InputError(source + ": acceleration and velocity have different lengths");
  }
  for (std::size_t i = 0; i < r.t_s.size(); ++i) {
    if (!std::isfinite(r.t_s[i]) || !std::isfinite(r.v_mps[i]) ||
        (!r.a_mps2.empty() && !std::isfinite(r.a_mps2[i]))) {
      throw InputError(source + ": row " + std::to_string(i + 1) + ": non-finite value");
    }
    if (i > 0 && !(r.t_s[i] > r.t_s[i - 1])) {
      throw InputError(source + ": row " + std::to_string(i + 1) + ", column t: time " +
                       core::FormatNumber(r.t_s[i]) + " does not increase (previous " +
                       core::FormatNumber(r.t_s[i - 1]) + ")");
    }
  }
}

}  // namespace

ReferenceProfile LoadReference(const std::string& path, char axis) {
  const identification::CsvTable table = identification::ReadCsvFile(path);
  ReferenceProfile r;
  const char ax = static_cast<char>(std::tolower(static_cast<unsigned char>(axis)));
  if (ax != 'x' && ax != 'y' && ax != 'z') {
    throw InputError(path + ": reference axis '" + std::string(1, axis) +
                     "' is not one of x, y, z");
  }
  double t_scale = 1.0;
  std::string t_col, v_col;
  if (table.Find("t") >= 0 && table.Find("xd") >= 0) {
    t_col = "t";
    v_col = "xd";
  } else if (identification::LooksLikeRecord(table)) {
    // A haptic_node record: the rows of its first trial (or all of it when no session ran),
    // time in s from the trial start, the velocity of `axis` (identification/record.hpp).
    identification::RecordOptions o;
    o.axis = std::string(1, ax);
    // Tick time: the model device advances one period per tick, and a simulated display
    // integrated its physics one period per tick too (the clock of a loaded machine ran 17 %
    // slower than the ticks, and a model run along the velocity on clock time arrived at the
    // bone at another phase of the reference — still at the approach speed, 48 N at contact).
    o.time = "ticks";
    const identification::RecordTrial trial = identification::TrialFromRecord(table, o);
    r.t_s = trial.table.Column("t");
    const std::vector<double>& x = trial.table.Column("x");
    const std::vector<double>& vr = trial.table.Column("xd");
    // The record's velocity (the device's own: smooth, and the contact speed as it was), with a
    // correction that keeps its per-tick integral on the recorded position (time constant 10
    // ticks): integrated as is, a measured velocity drifts off the recorded contact by
    // millimetres on either time base. For a simulated display the correction is ≈ 0.
    const std::size_t n = x.size(), w = 25;
    r.v_mps.resize(n);
    double xi = n > 0 ? x[0] : 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double dt = i > 0 ? r.t_s[i] - r.t_s[i - 1] : 0.0;
      double v = vr[i];
      if (i > 0) {
        v += 0.1 * (x[i] - (xi + vr[i] * dt)) / dt;
        xi += v * dt;
      }
      r.v_mps[i] = v;
    }
    // The model's ẍ regressor takes the slope of v smoothed over ±25 ticks (50 ms at 1 kHz), like
    // the identification's derivative window.
    std::vector<double> smooth(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t lo = i >= w ? i - w : 0, hi = std::min(n - 1, i + w);
      double sum = 0.0;
      for (std::size_t k = lo; k <= hi; ++k) sum += r.v_mps[k];
      smooth[i] = sum / static_cast<double>(hi - lo + 1);
    }
    r.a_mps2.assign(n, 0.0);
    for (std::size_t i = 0; i + 1 < n; ++i) {
      r.a_mps2[i] = (smooth[i + 1] - smooth[i]) / (r.t_s[i + 1] - r.t_s[i]);
    }
    if (n > 1) r.a_mps2[n - 1] = r.a_mps2[n - 2];
    return r;
  } else {
    std::string cols;
    for (const auto& h : table.header) cols += (cols.empty() ? "" : ", ") + h;
    throw InputError(path +
                     ": a reference needs columns t and xd, or a haptic_node record's "
                     "t_s (or t_ns) and v" +
                     std::string(1, ax) + " (columns: " + cols + ")");
  }
  const auto& t = table.Column(t_col);  // throws naming the missing column
  const auto& v = table.Column(v_col);
  r.t_s.resize(t.size());
  r.v_mps = v;
  for (std::size_t i = 0; i < t.size(); ++i) r.t_s[i] = t[i] * t_scale;
  // Rows are data rows: line = row + 1 (header is line 1); report as "row" of the data.
  for (std::size_t i = 1; i < r.t_s.size(); ++i) {
    if (!(r.t_s[i] > r.t_s[i - 1])) {
      throw InputError(path + ": row " + std::to_string(i + 1) + ", column " + t_col + ": time " +
                       core::FormatNumber(t[i]) + " does not increase (previous " +
                       core::FormatNumber(t[i - 1]) + ")");
    }
  }
  if (t_scale != 1.0 && !r.t_s.empty()) {
    const double t0 = r.t_s.front();
    for (double& x : r.t_s) x -= t0;  // a record's clock starts anywhere
  }
  return r;
}

TrainerModelDevice::TrainerModelDevice(const identification::Model& model,
                                       const TrainerModelDeviceConfig& c)
    : c_(c) {
  using namespace identification;
  if (model.states.empty()) throw InputError("trainer model: no states");
  for (const auto& r : model.regressors) {
    if (r != kAcceleration && r != kVelocity && r != kPosition && r != kConstant) {
      throw InputError("trainer model: regressor '" + r +
                       "' cannot be run as a device (accepted: xdd, xd, x, 1)");
    }
  }
  // Passivity judged from θ here (a model file's flags may be stale).
  std::string bad;
  for (std::size_t i = 0; i < model.states.size(); ++i) {
    StateModel s = model.states[i];
    JudgeStability(model.regressors, &s);
    if (!s.passive) {
      non_passive_ = true;
      if (bad.empty())
        bad = "state " + std::to_string(i) + (s.note.empty() ? "" : " (" + s.note + ")");
    }
  }
  if (non_passive_ && !c.accept_non_passive) {
    throw InputError("trainer model: " + bad +
                     " is not passive (m, d, k must be ≥ 0); pass --accept-non-passive to run it "
                     "as a device anyway");
  }
  if (!(c.period_s > 0.0) || !std::isfinite(c.period_s)) {
    throw InputError("trainer model device: period_s must be > 0");
  }
  const double n = c.task_axis_W.norm();
  if (!(n > 1e-9) || !std::isfinite(n)) {
    throw InputError("trainer model device: task_axis_W must be a non-zero vector");
  }
  c_.task_axis_W = c.task_axis_W / n;
  if (!c.start_W.allFinite()) throw InputError("trainer model device: start_W is not finite");
  if (c.reference.t_s.empty()) {
    if (!std::isfinite(c.v_ref_mps) || std::abs(c.v_ref_mps) > c.limits.max_velocity_mps) {
      throw InputError("trainer model device: v_ref_mps = " + core::FormatNumber(c.v_ref_mps) +
                       " must be finite and within ±max_velocity_mps (" +
                       core::FormatNumber(c.limits.max_velocity_mps) + ")");
    }
  } else {
    CheckReference(c.reference, "trainer model reference");
  }
  if (!(c.limits.max_force_N > 0.0)) {
    throw InputError("trainer model device: limits.max_force_N must be > 0");
  }
  runner_.Configure(model);
  x0_ = model.initial_position;
  x_ = x0_;
  runner_.Reset(x0_);
}

void TrainerModelDevice::Read(core::ToolState& out) noexcept {
  out = core::ToolState{};
  out.p_W = c_.start_W + (x_ - x0_) * c_.task_axis_W;
  out.v_W = v_ * c_.task_axis_W;
  out.f_meas_W = f_ * c_.task_axis_W;
}

void TrainerModelDevice::Write(const device::DeviceCommand& cmd) noexcept {
  if (cmd.shown.trial != trial_) {
    // A new trial: the reference starts again.
    trial_ = cmd.shown.trial;
    tau_ = 0.0;
    ref_index_ = 0;
    runner_.Reset(x0_);
    x_ = x0_;
    v_ = v_prev_ = 0.0;
    f_ = 0.0;
    paused_ = 0;
  }
  if (cmd.shown.session && !cmd.shown.trial_running) {
    // A session starts the trials: between them the model is back at its start, out of the
    // hole and at rest (a person withdraws and waits), so the next trial starts from the
    // task's start state and not from where the last one ended (which made the next trial's
    // collision and drill start fire at t = 0 from the old contact).
    if (x_ != x0_ || v_ != 0.0 || f_ != 0.0) {
      runner_.Reset(x0_);
      x_ = x0_;
      v_ = v_prev_ = 0.0;
      f_ = 0.0;
    }
    return;
  }
  if (cmd.shown.end_point_reached) {
    // Its task is done (T_simstop): the trainer stops pushing and holds the tool where it is, as
    // a person does, the force going out at the recording's force rate (no step). Before, the
    // model drilled on along the reference's last velocity into the overshoot while the trial
    // waited for the student (found by the Chain test).
    const double rate = runner_.model().limits.force_rate_N_s;
    const double df = (rate > 0.0 ? rate : 1000.0) * c_.period_s;
    f_ = f_ > 0.0 ? std::max(0.0, f_ - df) : std::min(0.0, f_ + df);
    v_ = 0.0;
    return;
  }
  if (cmd.shown.pause) {
    // eq. 4.2: v_t = 0. The model holds its position and its force (the trainer "stops
    // pushing and fixes his force", §4.3.3), and resumes from there.
    ++paused_;
    v_ = 0.0;
    return;
  }
  // v_t,ref(τ) and its slope (the acceleration regressor), piecewise-linear in τ.
  double v = c_.v_ref_mps, a = 0.0;
  const auto& T = c_.reference.t_s;
  const auto& V = c_.reference.v_mps;
  if (!T.empty()) {
    if (tau_ <= T.front()) {
      v = V.front();
    } else if (tau_ >= T.back()) {
      v = V.back();
    } else {
      while (ref_index_ + 1 < T.size() && T[ref_index_ + 1] <= tau_) ++ref_index_;
      const std::size_t i = ref_index_;
      const double s = (tau_ - T[i]) / (T[i + 1] - T[i]);
      v = V[i] + s * (V[i + 1] - V[i]);
      const auto& A = c_.reference.a_mps2;
      a = A.size() == V.size() ? A[i] + s * (A[i + 1] - A[i])
                               : (V[i + 1] - V[i]) / (T[i + 1] - T[i]);
    }
  }
  tau_ += c_.period_s;
  // No faster than the trainer ever accelerated (the model's recording): resuming after a
  // pause ramps up to the reference instead of jumping to it.
  const double accel = runner_.model().limits.accel_mps2;
  if (accel > 0.0) {
    const double dv = accel * c_.period_s;
    v = std::clamp(v, v_ - dv, v_ + dv);
  }
  double f = runner_.Step(c_.period_s, v, a);
  if (!std::isfinite(f)) f = 0.0;
  if (std::abs(f) > c_.limits.max_force_N) {
    f = std::copysign(c_.limits.max_force_N, f);
    ++clamped_;
  }
  x_ = runner_.position();
  v_prev_ = v_;
  v_ = v;
  f_ = f;
}

}  // namespace hvt::training
