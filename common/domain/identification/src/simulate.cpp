#include "hvt/identification/simulate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hvt/identification/record.hpp"
#include "hvt/identification/signals.hpp"

namespace hvt::identification {

using core::InputError;

namespace {
// xdd, xd, x and 1 come from the trajectory itself; any other regressor is an extra signal.
bool FromTrajectory(const std::string& name) {
  return name == kAcceleration || name == kVelocity || name == kPosition || name == kConstant;
}
}  // namespace

bool Crosses(const SwitchCondition& c, double before, double after) noexcept {
  if (c.variable != "position" && c.variable != "velocity") return false;
  return c.rising ? (before < c.threshold && after >= c.threshold)
                  : (before > c.threshold && after <= c.threshold);
}

int FollowCrossings(const Model& model, int state, double x_before, double x_after) noexcept {
  // A chain may pass several thresholds in one step (0→1→2); every hop must itself be crossed
  // by the same step, so a state is never left for a threshold the motion did not pass.
  for (int hops = 0; hops < model.num_states(); ++hops) {
    int next = -1;
    for (const auto& c : model.states[static_cast<std::size_t>(state)].switch_to) {
      if (c.variable == "position" && Crosses(c, x_before, x_after)) {
        next = c.to_state;
        break;
      }
    }
    if (next < 0 || next == state) break;
    state = next;
  }
  return state;
}

double PredictInRegion(const Model& model, int state, const double* row) noexcept {
  const StateModel& st = model.states[static_cast<std::size_t>(state)];
  if (!st.has_region()) return model.Predict(state, row);
  double x[kMaxRegressors];
  const Eigen::Index p = std::min<Eigen::Index>(st.theta.size(), kMaxRegressors);
  for (Eigen::Index c = 0; c < p; ++c) {
    x[c] = row[c];
    if (st.region_hi[c] >= st.region_lo[c])
      x[c] = std::clamp(x[c], st.region_lo[c], st.region_hi[c]);
  }
  return model.Predict(state, x);
}

void StateTracker::Reset(int state) noexcept {
  state_ = state;
  first_ = true;
  time_in_state_ = 0.0;
}

void StateTracker::Reset(int state, double x, double xd) noexcept {
  first_ = false;
  Enter(state, x, xd);
  x_prev_ = x;
  xd_prev_ = xd;
}

void StateTracker::Enter(int state, double x, double xd) noexcept {
  state_ = state;
  confirmed_ = false;
  time_in_state_ = 0.0;
  lo_[0] = hi_[0] = x;
  lo_[1] = hi_[1] = xd;
}

int StateTracker::Update(const Model& model, double x, double xd, double dt) noexcept {
  if (first_) {
    first_ = false;
    Enter(state_, x, xd);
    x_prev_ = x;
    xd_prev_ = xd;
    return state_;
  }
  if (dt > 0.0) time_in_state_ += dt;
  const bool grid = model.grid.valid && !model.states[0].cells.empty();
  // Outside the recorded range of x and ẋ (a slower trial, a deeper push) the grid knows
  // nothing: then the bare conditions.
  const int cell = grid && model.grid.Inside(x, xd) ? model.grid.Cell(x, xd) : -1;
  for (int hops = 0; hops < model.num_states(); ++hops) {
    int next = -1;
    for (const auto& c : model.states[static_cast<std::size_t>(state_)].switch_to) {
      bool fires = false;
      if (c.variable == "time") {
        fires = time_in_state_ >= c.threshold;
      } else if (c.variable == "position" || c.variable == "velocity") {
        const int v = c.variable == "position" ? 0 : 1;
        const double before = v == 0 ? x_prev_ : xd_prev_, now = v == 0 ? x : xd;
        // Armed: since entering the state the run was on the condition's own side beyond the
        // hysteresis (a bounce that starts the state already past the threshold does not fire).
        const bool armed =
            c.rising ? lo_[v] <= c.threshold - c.hysteresis : hi_[v] >= c.threshold + c.hysteresis;
        fires = armed && Crosses(c, before, now);
      }
      if (fires && c.to_state != state_ &&
          (cell < 0 ||
           model.grid.NearX(model.states[static_cast<std::size_t>(c.to_state)].cells, cell) > 0)) {
        next = c.to_state;
        break;
      }
    }
    if (next < 0) break;
    Enter(next, x, xd);
    // A chained hop must itself be crossed by this step: start its extremes from before.
    lo_[0] = std::min(lo_[0], x_prev_);
    hi_[0] = std::max(hi_[0], x_prev_);
    lo_[1] = std::min(lo_[1], xd_prev_);
    hi_[1] = std::max(hi_[1], xd_prev_);
  }
  // In a cell of the phase plane where the state was never seen, with no condition fired, once
  // the run had been where the state was seen since entering it: the state seen most often
  // there (a bounce took a wipe's exit; back on the wipe the replay stayed in free space at
  // the wipe's height and speed, where free space never was). A state just entered by its
  // condition is kept until then: a slower trial of a push-button enters its layer in cells
  // the layer was not seen in, and is still in the layer.
  const bool seen =
      cell >= 0 && model.grid.Near(model.states[static_cast<std::size_t>(state_)].cells, cell) > 0;
  if (seen) confirmed_ = true;
  if (cell >= 0 && !seen && confirmed_) {
    int best = -1, best_n = 0;
    for (int j = 0; j < model.num_states(); ++j) {
      // Seen at this very x (its own row of the grid), and near this (x, ẋ) most often.
      const auto& cells = model.states[static_cast<std::size_t>(j)].cells;
      const int n = model.grid.NearX(cells, cell, 0) > 0 ? model.grid.Near(cells, cell) : 0;
      if (n > best_n) {
        best = j;
        best_n = n;
      }
    }
    if (best >= 0) {
      Enter(best, x, xd);
      confirmed_ = true;
    }
  }
  lo_[0] = std::min(lo_[0], x);
  hi_[0] = std::max(hi_[0], x);
  lo_[1] = std::min(lo_[1], xd);
  hi_[1] = std::max(hi_[1], xd);
  x_prev_ = x;
  xd_prev_ = xd;
  return state_;
}

void TrainerModelRunner::Configure(const Model& model) {
  if (model.states.empty()) throw InputError("trainer model: no states");
  if (model.regressors.size() > static_cast<std::size_t>(kMaxRegressors)) {
    throw InputError("trainer model: more than " + std::to_string(kMaxRegressors) + " regressors");
  }
  for (std::size_t c = 0; c < model.regressors.size(); ++c) {
    const std::string& r = model.regressors[c];
    if (r == kConstant) {
      kind_[c] = 0;
    } else if (r == kPosition) {
      kind_[c] = 1;
    } else if (r == kVelocity) {
      kind_[c] = 2;
    } else if (r == kAcceleration) {
      kind_[c] = 3;
    } else {
      throw InputError("trainer model: regressor '" + r +
                       "' cannot be stepped (accepted: xdd, xd, x, 1)");
    }
  }
  model_ = model;
  Reset(model.initial_position);
}

void TrainerModelRunner::Reset(double x0) noexcept {
  state_ = model_.initial_state;
  tracker_.Reset(state_, x0, 0.0);
  x_ = x0;
  v_prev_ = 0.0;
  f_prev_ = 0.0;
  first_ = true;
  clamped_ = 0;
}

void TrainerModelRunner::SetForceLimit(double max_abs_N) noexcept {
  force_limit_N_ = max_abs_N > 0.0 ? max_abs_N : std::numeric_limits<double>::infinity();
}

double TrainerModelRunner::Advance(double dt, double v, double a) noexcept {
  double row[kMaxRegressors];
  const Eigen::Index p = model_.states[0].theta.size();
  for (Eigen::Index c = 0; c < p; ++c) {
    const int k = kind_[c];
    row[c] = k == 0 ? 1.0 : k == 1 ? x_ : k == 2 ? v : a;
  }
  state_ = tracker_.Update(model_, x_, v, dt);
  double f = PredictInRegion(model_, state_, row);
  // The trainer's hand does not step: no faster than the recording's own force rate.
  const double rate = model_.limits.force_rate_N_s;
  first_ = false;
  if (rate > 0.0 && dt > 0.0 && std::isfinite(f)) {
    f = std::clamp(f, f_prev_ - rate * dt, f_prev_ + rate * dt);
  }
  // The device limit and the model's own (its recording's largest force plus a margin): a
  // model run outside its trial (or an unstable state) must not command more than the display
  // can render or the trainer ever did. NaN (a non-finite input) is also replaced.
  const double limit = force_limit();
  if (!(std::abs(f) <= limit)) {
    ++clamped_;
    f = std::isnan(f) ? 0.0 : std::copysign(limit, f);
  }
  f_prev_ = f;
  return f;
}

double TrainerModelRunner::Step(double dt, double v, double a) noexcept {
  const bool first = first_;
  if (!first) x_ += 0.5 * (v_prev_ + v) * dt;
  v_prev_ = v;
  return Advance(dt, v, a);
}

double TrainerModelRunner::StepAt(double x, double v, double a, double dt) noexcept {
  x_ = x;
  v_prev_ = v;
  return Advance(dt, v, a);
}

SimulationResult Simulate(const Model& model, const SimulationInput& in) {
  const Eigen::Index n = in.t.size();
  if (n < 1) throw InputError("simulate: empty reference trajectory");
  if (in.velocity.size() != n) throw InputError("simulate: velocity and time lengths differ");
  if (in.position.size() != 0 && in.position.size() != n) {
    throw InputError("simulate: position and time lengths differ");
  }
  CheckStrictlyIncreasing(in.t, "simulate", "t");
  SimulationResult r;
  r.velocity = in.velocity;
  if (in.position.size() == n) {
    r.position = in.position;
  } else {
    r.position.resize(n);
    r.position[0] = model.initial_position;
    for (Eigen::Index k = 1; k < n; ++k) {
      r.position[k] =
          r.position[k - 1] + 0.5 * (in.velocity[k - 1] + in.velocity[k]) * (in.t[k] - in.t[k - 1]);
    }
  }
  const bool needs_acc = std::find(model.regressors.begin(), model.regressors.end(),
                                   kAcceleration) != model.regressors.end();
  if (in.acceleration.size() == n) {
    r.acceleration = in.acceleration;
  } else if (needs_acc && n >= 3) {
    r.acceleration =
        DifferentiateLocalQuadratic(in.t, in.velocity, model.derivative, "simulate").velocity;
  } else {
    r.acceleration = Eigen::VectorXd::Zero(n);
  }
  // Regressor sources, resolved once.
  const std::size_t p = model.regressors.size();
  std::vector<const Eigen::VectorXd*> src(p, nullptr);
  for (std::size_t c = 0; c < p; ++c) {
    const std::string& name = model.regressors[c];
    if (name == kAcceleration) {
      src[c] = &r.acceleration;
    } else if (name == kVelocity) {
      src[c] = &r.velocity;
    } else if (name == kPosition) {
      src[c] = &r.position;
    } else if (name != kConstant) {
      const auto it = in.extra.find(name);
      if (it == in.extra.end() || it->second.size() != n) {
        throw InputError("simulate: the model needs regressor '" + name +
                         "', which the reference trajectory does not provide");
      }
      src[c] = &it->second;
    }
  }
  r.force.resize(n);
  r.state.resize(static_cast<std::size_t>(n));
  StateTracker tracker;
  tracker.Reset(model.initial_state);
  double x[kMaxRegressors];
  for (Eigen::Index k = 0; k < n; ++k) {
    // Switching as identified (StateTracker; the first sample stays in the initial state).
    for (std::size_t c = 0; c < p; ++c) x[c] = src[c] ? (*src[c])[k] : 1.0;
    const int state =
        tracker.Update(model, r.position[k], r.velocity[k], k > 0 ? in.t[k] - in.t[k - 1] : 0.0);
    r.force[k] = PredictInRegion(model, state, x);
    r.state[static_cast<std::size_t>(k)] = state;
  }
  return r;
}

SimulationInput SimulationInputFromCsv(const CsvTable& table, const Model& model,
                                       const std::string& time_column,
                                       const std::string& velocity_column,
                                       const std::string& position_column) {
  auto vec = [&](const std::string& name) {
    const auto& v = table.Column(name);
    return Eigen::VectorXd(
        Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
  };
  SimulationInput in;
  CheckTimeInSeconds(table.Column(time_column), table.source, time_column);
  in.t = vec(time_column);
  CheckStrictlyIncreasing(in.t, table.source, time_column);
  if (table.Find(position_column) >= 0) in.position = vec(position_column);
  if (table.Find(velocity_column) >= 0) {
    in.velocity = vec(velocity_column);
  } else if (in.position.size() > 0) {
    // Like identify: ẋ from x with the model's differentiator (the one its θ was fitted on).
    in.velocity =
        DifferentiateLocalQuadratic(in.t, in.position, model.derivative, table.source).velocity;
  } else {
    table.Column(velocity_column);  // throws naming the missing column and the columns
  }
  if (table.Find(kAcceleration) >= 0) in.acceleration = vec(kAcceleration);
  for (const auto& name : model.regressors) {
    if (FromTrajectory(name)) continue;
    in.extra[name] = vec(name);
  }
  return in;
}

SimulationInput SimulationInputFromRegression(const Regression& reg, const Model& model) {
  const Eigen::Index n = reg.rows();
  if (reg.t.size() != n || reg.velocity.size() != n) {
    throw InputError(reg.source + ": no time or velocity to run the model forward along");
  }
  SimulationInput in;
  in.t = reg.t;
  in.velocity = reg.velocity;
  if (reg.position.size() == n) in.position = reg.position;
  const int ia = reg.Find(kAcceleration);
  if (ia >= 0) in.acceleration = reg.X.col(ia);
  for (const auto& name : model.regressors) {
    if (FromTrajectory(name)) continue;
    const int c = reg.Find(name);
    if (c < 0) {
      throw InputError(reg.source + ": the model's regressor '" + name +
                       "' is not among the regression's columns");
    }
    in.extra[name] = reg.X.col(c);
  }
  return in;
}

Model ReorderStates(const Model& model, const std::vector<int>& order) {
  const int s = model.num_states();
  if (static_cast<int>(order.size()) != s) {
    throw InputError("reorder: order must list all " + std::to_string(s) + " states");
  }
  std::vector<bool> seen(static_cast<std::size_t>(s), false);
  for (int o : order) {
    if (o < 0 || o >= s || seen[static_cast<std::size_t>(o)]) {
      throw InputError("reorder: order is not a permutation of 0.." + std::to_string(s - 1));
    }
    seen[static_cast<std::size_t>(o)] = true;
  }
  int ic = -1, ix = -1;
  for (std::size_t c = 0; c < model.regressors.size(); ++c) {
    if (model.regressors[c] == kConstant) ic = static_cast<int>(c);
    if (model.regressors[c] == kPosition) ix = static_cast<int>(c);
  }
  if (ic < 0 || ix < 0) throw InputError("reorder: the model needs regressors 'x' and '1'");
  // Thresholds of the old chain 0→1→…→s−1.
  std::vector<SwitchCondition> chain;
  for (int i = 0; i + 1 < s; ++i) {
    const auto& sw = model.states[static_cast<std::size_t>(i)].switch_to;
    const auto it = std::find_if(sw.begin(), sw.end(), [&](const SwitchCondition& c) {
      return c.to_state == i + 1 && c.variable == "position";
    });
    if (it == sw.end()) {
      throw InputError("reorder: state " + std::to_string(i) +
                       " has no position condition into state " + std::to_string(i + 1) +
                       " (the model is not a left-to-right chain)");
    }
    chain.push_back(*it);
  }
  Model out = model;
  for (int m = 0; m < s; ++m) {
    StateModel st = model.states[static_cast<std::size_t>(order[static_cast<std::size_t>(m)])];
    st.switch_to.clear();
    // Its layers' regions were where the old order had them: not valid in the new one.
    st.region_lo.resize(0);
    st.region_hi.resize(0);
    st.cells.clear();
    if (m > 0) {
      const double xs = chain[static_cast<std::size_t>(m - 1)].threshold;
      const StateModel& prev = out.states[static_cast<std::size_t>(m - 1)];
      const double spring_prev = prev.theta[ix] * xs + prev.theta[ic];
      st.theta[ic] = spring_prev - st.theta[ix] * xs;
    }
    if (m + 1 < s) {
      SwitchCondition c = chain[static_cast<std::size_t>(m)];
      c.to_state = m + 1;
      st.switch_to.push_back(c);
    }
    JudgeStability(out.regressors, &st);
    out.states[static_cast<std::size_t>(m)] = st;
  }
  out.initial_state = 0;
  out.grid = PhaseGrid{};
  out.segments.clear();
  out.transition.resize(0, 0);
  out.initial_distribution.resize(0);
  out.details["reordered_from"] = order;
  return out;
}

}  // namespace hvt::identification
