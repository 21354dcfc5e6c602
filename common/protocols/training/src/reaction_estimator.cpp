#include "hvt/training/reaction_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace hvt::training {

void ReactionEstimator::Configure(const ReactionEstimatorConfig& c) noexcept { c_ = c; }

void ReactionEstimator::Reset() noexcept { active_ = false; }

void ReactionEstimator::Forget() noexcept {
  active_ = false;
  episodes_ = fits_ = 0;
  t_rec_ = last_rec_ = ts_ = tau_ = k48_ = 0.0;
}

double ReactionEstimator::kp() const noexcept {
  double t = t_rec_;
  if (active_ && t_ >= c_.min_episode_s) {
    // A running episode: it counts once it is longer than what we expect.
    t = episodes_ == 0 ? std::max(c_.recovery_ref_s, t_) : std::max(t_rec_, t_);
  }
  if (t <= 0.0) return 0.0;
  return c_.kp_ref * c_.recovery_ref_s / t;
}

void ReactionEstimator::EndEpisode() noexcept {
  active_ = false;
  if (t_ < c_.min_episode_s) return;
  const double w = episodes_ == 0 ? 1.0 : c_.memory;
  last_rec_ = t_;
  t_rec_ = (1.0 - w) * t_rec_ + w * t_;
  ++episodes_;
  // eq. 4.8 from the RLS fit: a usable lag needs 0 < a < 1 and a few samples.
  const double a = th_[0], cc = th_[1];
  if (n_fit_ >= 3 && a > 1e-6 && a < 1.0 - 1e-9) {
    const double ts = -c_.sample_s / std::log(a);
    const double z_inf = cc / (1.0 - a);
    const double k = 1.0 - z_inf;
    // Dead time: where the fitted lag, started from z = z_peak, passes the first fitted sample.
    double tau = t_peak_;
    const double r = (z_first_ - z_inf) / (z_peak_ - z_inf);
    if (r > 0.0 && r < 1.0) tau = std::max(0.0, t_first_ + ts * std::log(r));
    if (std::isfinite(ts) && std::isfinite(k) && std::isfinite(tau)) {
      const double wf = fits_ == 0 ? 1.0 : c_.memory;
      ts_ = (1.0 - wf) * ts_ + wf * ts;
      tau_ = (1.0 - wf) * tau_ + wf * tau;
      k48_ = (1.0 - wf) * k48_ + wf * k;
      ++fits_;
    }
  }
}

void ReactionEstimator::Update(double dt, double e) noexcept {
  if (!std::isfinite(e) || !std::isfinite(dt) || dt <= 0.0) return;
  const double ae = std::abs(e);
  if (!active_) {
    if (ae < c_.tolerance_N) return;
    active_ = true;
    t_ = 0.0;
    e0_ = ae;
    block_sum_ = block_t_ = 0.0;
    z_prev_ = 1.0;
    z_peak_ = 1.0;
    t_peak_ = 0.0;
    past_peak_ = false;
    below_since_ = -1.0;
    n_fit_ = 0;
    th_[0] = 1.0;
    th_[1] = 0.0;
    P_[0][0] = P_[1][1] = 1e3;
    P_[0][1] = P_[1][0] = 0.0;
  }
  t_ += dt;
  if (ae < c_.tolerance_N) {
    // Back inside: recovered once it stays inside for settle_s (sensor noise at the edge).
    if (below_since_ < 0.0) below_since_ = t_ - dt;
    if (t_ - below_since_ >= c_.settle_s) {
      t_ = below_since_;
      EndEpisode();
    }
    return;
  }
  below_since_ = -1.0;
  block_sum_ += ae * dt;
  block_t_ += dt;
  if (block_t_ + 1e-12 < c_.sample_s) return;
  const double z = block_sum_ / block_t_ / e0_;
  const double t_z = t_ - 0.5 * block_t_;  // the block mean belongs to the block's middle
  block_sum_ = block_t_ = 0.0;
  if (!past_peak_) {
    // Dead time: the error still grows (or holds) until the student reacts.
    if (z >= z_peak_) {
      z_peak_ = z;
      t_peak_ = t_z;
    } else if (z < z_peak_ - 0.05) {
      past_peak_ = true;
      t_first_ = t_z;
      z_first_ = z;
    }
    z_prev_ = z;
    if (!past_peak_) return;
  }
  // RLS step on z[j] = a·z[j−1] + c (regressor φ = [z[j−1], 1]).
  const double phi[2] = {z_prev_, 1.0};
  const double Pphi[2] = {P_[0][0] * phi[0] + P_[0][1] * phi[1],
                          P_[1][0] * phi[0] + P_[1][1] * phi[1]};
  const double den = 1.0 + phi[0] * Pphi[0] + phi[1] * Pphi[1];
  const double err = z - (th_[0] * phi[0] + th_[1] * phi[1]);
  const double k0 = Pphi[0] / den, k1 = Pphi[1] / den;
  th_[0] += k0 * err;
  th_[1] += k1 * err;
  const double p00 = P_[0][0] - k0 * Pphi[0], p01 = P_[0][1] - k0 * Pphi[1];
  const double p10 = P_[1][0] - k1 * Pphi[0], p11 = P_[1][1] - k1 * Pphi[1];
  P_[0][0] = p00;
  P_[0][1] = 0.5 * (p01 + p10);
  P_[1][0] = P_[0][1];
  P_[1][1] = p11;
  ++n_fit_;
  z_prev_ = z;
}

}  // namespace hvt::training
