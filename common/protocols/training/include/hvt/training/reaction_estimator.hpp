#pragma once
/// Online estimate of the student's reaction to a correction (thesis §4.3.5), used by
/// the adaptive trainer (hvo_adaptive, fvl_adaptive).
///
/// The force error e = f_t − f_s is watched tick by tick. A *correction episode* starts when
/// |e| reaches the tolerance (the trainer corrects) and ends when |e| is back below it (the
/// student recovered). Two estimates are kept:
///
/// * eq. 4.4, S_r = K_p·T_c, read as the thesis reads it (Fig. 4.16–4.17): the faster the
///   return to tolerance, the larger K_p. K_p = K_p,ref · T_ref / T_rec, T_ref the recovery
///   time of the reference student (thesis: 1 s ⇒ K_p,ref; 5 s ⇒ 0.2·K_p,ref, eq. 4.6–4.7),
///   T_rec an exponentially weighted mean of the measured recovery times. While an episode
///   runs longer than T_rec, the elapsed time is used, so a slow recovery lowers K_p before
///   it ends (the adaptive HVO escalates, the adaptive FVL raises its gain).
/// * eq. 4.8, S_r(s) = K/(1 + T_s s)·e^(−τs)·T_c(s): per episode, the normalised error
///   z = |e|/|e_0| is sampled every `sample_s` (block mean, which also averages sensor
///   noise). Until z falls clearly (0.05) below its peak the student has not reacted; from
///   then on recursive least squares fits the step response of the lag, z[j] = a·z[j−1] + c,
///   so T_s = −Δ/ln a and the steady state z_∞ = c/(1 − a); the reaction gain K = 1 − z_∞ is
///   the fraction of the error the reaction removes for good; τ is where the fitted lag,
///   started from the peak, meets the first fitted sample.
///   Episode results are averaged like T_rec. Reported for the record (StrategyEffects does
///   not carry them; read them from here).
///
/// Real-time: Configure/Reset/Update are noexcept and allocate nothing. Estimates persist over
/// trials (a student's K_p is a property of the student); Forget() starts a new student.

#include <cstdint>

namespace hvt::training {

struct ReactionEstimatorConfig {
  double tolerance_N = 3.0;     ///< |e| ≥ this starts an episode, < this ends it [N]
  double kp_ref = 1.0;          ///< K_p,ref (eq. 4.5) [-]
  double recovery_ref_s = 1.0;  ///< T_ref: recovery time of the reference student [s]
  double sample_s = 0.01;       ///< RLS sample period (block mean of |e|) [s]
  double memory = 0.5;          ///< weight of the newest episode in the running means [-]
  double min_episode_s = 0.05;  ///< shorter episodes are sensor noise, not a correction [s]
  /// An episode ends once |e| stayed below the tolerance this long; the recovery time is the
  /// moment it went below (noise at the edge does not cut an episode into pieces) [s].
  double settle_s = 0.05;
};

class ReactionEstimator {
 public:
  /// Sets the configuration; keeps the estimates (a parameter change mid-session). Real-time
  /// safe.
  void Configure(const ReactionEstimatorConfig& c) noexcept;
  const ReactionEstimatorConfig& config() const noexcept { return c_; }
  /// Ends a running episode without counting it (trial start). Keeps the estimates.
  void Reset() noexcept;
  /// Forgets every estimate (a new student). Real-time safe.
  void Forget() noexcept;
  /// One tick of dt [s] with force error e = f_t − f_s [N]. Non-finite input is ignored.
  void Update(double dt, double e) noexcept;

  /// K_p of eq. 4.4 (see above); 0 until a first episode has lasted min_episode_s.
  double kp() const noexcept;
  bool in_episode() const noexcept { return active_; }
  double elapsed_s() const noexcept { return active_ ? t_ : 0.0; }
  int episodes() const noexcept { return episodes_; }
  double recovery_mean_s() const noexcept { return t_rec_; }
  double last_recovery_s() const noexcept { return last_rec_; }
  /// eq. 4.8 fit, running means over episodes (0 until one episode had a usable fit).
  double lag_Ts_s() const noexcept { return ts_; }
  double dead_time_s() const noexcept { return tau_; }
  double lag_gain() const noexcept { return k48_; }

 private:
  void EndEpisode() noexcept;
  ReactionEstimatorConfig c_;
  bool active_ = false;
  double t_ = 0.0, e0_ = 0.0;
  // Block mean of |e| for the RLS samples.
  double block_sum_ = 0.0, block_t_ = 0.0;
  double z_prev_ = 0.0, z_peak_ = 0.0, t_peak_ = 0.0, t_first_ = 0.0, z_first_ = 0.0;
  double below_since_ = -1.0;
  bool past_peak_ = false;
  int n_fit_ = 0;
  double th_[2] = {0.0, 0.0}, P_[2][2] = {{0.0, 0.0}, {0.0, 0.0}};
  // Results.
  int episodes_ = 0, fits_ = 0;
  double t_rec_ = 0.0, last_rec_ = 0.0, ts_ = 0.0, tau_ = 0.0, k48_ = 0.0;
};

}  // namespace hvt::training
