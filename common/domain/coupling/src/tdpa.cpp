#include "hvt/coupling/tdpa.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "hvt/core/error.hpp"

namespace {
constexpr double kInfinity = std::numeric_limits<double>::infinity();
}  // namespace

namespace hvt::coupling {

void ValidateTdpaConfig(const TdpaConfig& c) {
  if (!std::isfinite(c.max_damping_Nspm) || c.max_damping_Nspm < 0.0) {
    throw core::InputError("tdpa: max_damping_Nspm must be a finite value >= 0 Ns/m, got " +
                           core::FormatNumber(c.max_damping_Nspm));
  }
  if (!std::isfinite(c.own_share) || c.own_share < 0.0 || c.own_share > 1.0) {
    throw core::InputError("tdpa: own_share must be in [0, 1], got " +
                           core::FormatNumber(c.own_share));
  }
  if (!std::isfinite(c.max_admittance_mpsN) || c.max_admittance_mpsN < 0.0) {
    throw core::InputError("tdpa: max_admittance_mpsN must be a finite value >= 0 m/(s N), got " +
                           core::FormatNumber(c.max_admittance_mpsN));
  }
}

CouplingTdpa::CouplingTdpa(const TdpaConfig& config) : config_(config) {
  ValidateTdpaConfig(config);
  Reset();
}

void CouplingTdpa::Reset(double initial_energy_J) noexcept {
  // The peer's latest counters (if any) are kept as the window's base: a node that starts
  // while its peer has been coupled before (a restart) credits only what enters from now on,
  // never the peer's cumulative history.
  e_in_ = e_out_ = dissipated_ = 0.0;
  Rebase(initial_energy_J);
}

void CouplingTdpa::Rebase(double initial_energy_J) noexcept {
  e0_ = std::isfinite(initial_energy_J) ? std::max(0.0, initial_energy_J) : 0.0;
  base_in_ = e_in_;
  base_out_ = e_out_;
  peer_base_in_ = peer_in_;
  peer_base_out_ = peer_out_;
  peer_credit_in_ = peer_credit_out_ = 0.0;
  alpha_ = 0.0;
  ++rebases_;
}

void CouplingTdpa::OnPeerEnergy(double e_in_J, double e_out_J) noexcept {
  if (!std::isfinite(e_in_J) || !std::isfinite(e_out_J) || e_in_J < 0.0 || e_out_J < 0.0) return;
  if (e_in_J < peer_in_ || e_out_J < peer_out_) {
    // The peer's counters went back: a restarted peer (its counters start again at 0) that
    // reached this budget before the loop re-based it. Keep what the old counters credited in
    // this window and count the new ones from their first value: nothing is credited twice,
    // and the budget never drops (no PC step).
    peer_credit_in_ += peer_in_ - peer_base_in_;
    peer_credit_out_ += peer_out_ - peer_base_out_;
    peer_base_in_ = e_in_J;
    peer_base_out_ = e_out_J;
    ++peer_restarts_;
  }
  peer_in_ = e_in_J;
  peer_out_ = e_out_J;
}

double CouplingTdpa::Budget(double e_in_J, double e_out_J) const noexcept {
  // Everything since the last Reset/Rebase: own energies from the own counters' values then,
  // the peer's from its counters' values then (plus earlier counter segments of this window).
  const double in = e_in_J - base_in_, out = e_out_J - base_out_;
  const double peer_in = peer_credit_in_ + (peer_in_ - peer_base_in_);
  if (config_.mode == TdpaMode::kShared) {
    const double peer_out = peer_credit_out_ + (peer_out_ - peer_base_out_);
    return e0_ + in - out + peer_in - peer_out;
  }
  const double s = config_.own_share;
  return e0_ + s * in + (1.0 - s) * peer_in - out;
}

double CouplingTdpa::Observe(double power_W, double effort_sq, double gain_max,
                             double dt_s) noexcept {
  if (!(dt_s > 0.0) || !std::isfinite(power_W) || !std::isfinite(effort_sq)) return 0.0;
  const double e = power_W * dt_s;  // energy into the coupling this tick, before the PC
  const double w_tentative = e >= 0.0 ? Budget(e_in_ + e, e_out_) : Budget(e_in_, e_out_ - e);
  double gain = 0.0;
  if (config_.enable && w_tentative < 0.0) {
    // Dissipation D that brings the budget back to exactly 0 (Ryu & Hannaford 2002). D first
    // cancels this tick's output (the budget rises 1:1), any rest counts as input (rises by
    // the input's weight: 1 shared, own_share split).
    double need = -w_tentative;
    double d = 0.0;
    if (e < 0.0) {
      d = std::min(need, -e);
      need -= d;
    }
    const double in_weight = config_.mode == TdpaMode::kShared ? 1.0 : config_.own_share;
    if (need > 0.0) d = in_weight > 0.0 ? d + need / in_weight : kInfinity;
    const double denominator = effort_sq * dt_s;
    gain = denominator > 0.0 ? std::min(d / denominator, gain_max) : gain_max;
  }
  const double dissipated = gain * effort_sq * dt_s;
  const double e_total = e + dissipated;  // energy into the coupling, PC included
  if (e_total >= 0.0) {
    e_in_ += e_total;
  } else {
    e_out_ -= e_total;
  }
  dissipated_ += dissipated;
  alpha_ = gain;
  return gain;
}

Eigen::Vector3d CouplingTdpa::FilterForce(const Eigen::Vector3d& f_W, const Eigen::Vector3d& v_W,
                                          double dt_s) noexcept {
  const double a = Observe(-f_W.dot(v_W), v_W.squaredNorm(), config_.max_damping_Nspm, dt_s);
  return f_W - a * v_W;
}

Eigen::Vector3d CouplingTdpa::FilterVelocity(const Eigen::Vector3d& v_d_W,
                                             const Eigen::Vector3d& f_W, double dt_s) noexcept {
  const double b = Observe(f_W.dot(v_d_W), f_W.squaredNorm(), config_.max_admittance_mpsN, dt_s);
  return v_d_W + b * f_W;
}

}  // namespace hvt::coupling
