#pragma once
/// Time-domain passivity control of the user–user coupling (issue 10, part 4; README of this
/// folder): a passivity observer (PO) and passivity controller (PC) after Ryu & Hannaford
/// (2002), in the network form of Ryu, Artigas & Preusche (2010): each node transmits its
/// CUMULATIVE input and output energies with its state, so a time-varying delay or a lost
/// packet only delays the energy budget — it never has to be integrated across the link.
///
/// The two-port. The coupling between user 1 and user 2 (the scene computed at both nodes
/// from delayed peer state, plus the network) is a two-port. At port i the power flowing INTO
/// the coupling is P_i = −f_i·v_i for an impedance port (f_i the coupling force on device i,
/// v_i its velocity) and P_i = f_i·v_i for an admittance port (f_i the force user i applies,
/// v_i the coupling's velocity command). Per tick, P_i·dt > 0 adds to E_in_i, < 0 to E_out_i;
/// both are non-decreasing. Its true energy W = E_in_1 − E_out_1 + E_in_2 − E_out_2 (+ the
/// scene's initial stored energy E_0) is ≥ 0 for a passive coupling.
///
/// Observer, one instance per node (node i, peer j; peer values as last received, age τ =
/// delay + jitter + the gaps of lost packets). Default, TdpaMode::kSplit with share w:
///   W_i(t) = E_0,i + w·E_in_i(t) + (1 − w)·E_in_j(t − τ) − E_out_i(t).
/// Every joule that enters the coupling is split once: node i may give back the share w of
/// its own input at once, the peer the rest after the delay. With w = ½ a user who stretches
/// the spring against a peer who holds still gets back half of that energy at once; the PC
/// absorbs the rest (the return stroke feels damped) unless the peer's input refills it.
///
/// Controller: when the tentative W_i of this tick is negative the node dissipates the
/// deficit on its own port, impedance f' = f − α v with α = −W_i/(|v|² dt), admittance
/// v' = v + β f with β = −W_i/(|f|² dt) (f the USER's force, so +βf is a series damper), α
/// and β bounded by the config. The dissipation lowers this tick's output (or, beyond it,
/// counts as input: the PC is inside the two-port, as in Ryu & Hannaford). Afterwards W_i = 0.
///
/// Bound (kSplit). Both nodes enforce W_i ≥ 0, and E_in_j(t − τ) ≤ E_in_j(t), so summing
///   E_out_1 + E_out_2 ≤ E_0 + E_in_1 + E_in_2,   i.e.   W(t) ≥ −E_0   at every instant,
/// for any delay, jitter and loss (cumulative values: a lost packet only makes τ longer).
/// E_0 = E_0,1 + E_0,2: give each node its share of the scene's initial stored energy (half
/// each), never the whole to both. Any clamped deficit (below) adds to the bound.
///
/// The shared pool (TdpaMode::kShared),
///   W_i(t) = E_0,i + E_in_i(t) − E_out_i(t) + E_in_j(t − τ) − E_out_j(t − τ) ≥ 0,
/// keeps the full local feel but only gives W(t) ≥ −E_0 − [E_out_j(t) − E_out_j(t − τ)]: both
/// nodes may spend the same joule before they hear of each other's output. That bound is
/// finite on a saturated device (≤ f_max·v_max·τ) but grows with the oscillation it should
/// stop; the unit test shows a light, weakly damped pair whose oscillation grows under it
/// while kSplit keeps W ≥ −E_0. Kept for comparison, not the default.
///
/// What it does not cover: the terminations (hand + device + minimum admittance) must be
/// passive. A display whose inner position loop lags or saturates is not, and can drive a
/// limit cycle through its motors while the coupling stays passive (closed_loop_test).
///
/// v ≈ 0 (impedance) or f ≈ 0 (admittance): the port exchanges no energy, so no energy can be
/// created there either; the PC then applies α_max (β_max), which changes the force by
/// α_max·|v| ≈ 0, and the deficit stays in W_i until the port moves. A held spring is
/// rendered at full force; the deficit is paid back by damping as soon as the hand moves.
///
/// Real-time safety: every member function except the constructor is noexcept, allocates
/// nothing, takes no lock and does no I/O.

#include <Eigen/Core>
#include <cstdint>

namespace hvt::coupling {

/// Whose energy a node may give back (see the file comment).
enum class TdpaMode : uint8_t {
  kSplit = 0,   ///< every joule split once between the nodes: W(t) ≥ −E_0 (default)
  kShared = 1,  ///< one pool seen by both: W(t) ≥ −E_0 − one window of the peer's output
};

struct TdpaConfig {
  TdpaMode mode = TdpaMode::kSplit;
  /// kSplit: the share w ∈ [0, 1] of a node's own input that it may give back itself; the
  /// rest may only be output by the peer.
  double own_share = 0.5;
  /// false: the observer still runs (energies are published) but the PC never acts.
  bool enable = true;
  /// Bound of the PC's damping α at an impedance port [Ns/m]. α·dt stays well below the
  /// minimum admittance's mass (5 kg at 1 kHz: α·dt/m_Y = 0.2), so the explicit damping is
  /// stable in the loop, and below the device's inner-loop damping (Colgate, eq. 2.20).
  double max_damping_Nspm = 1000.0;
  /// Bound of the PC's admittance β at an admittance port [m/(s·N)]; β·f adds velocity in
  /// the direction the user pushes (default: the load scene's μ).
  double max_admittance_mpsN = 0.005;
};

/// Throws core::InputError naming the field for a non-finite or negative bound.
void ValidateTdpaConfig(const TdpaConfig& config);

class CouplingTdpa {
 public:
  /// Throws core::InputError (see ValidateTdpaConfig).
  explicit CouplingTdpa(const TdpaConfig& config = {});

  /// Zero own energies; the peer's latest counters (0 before the first OnPeerEnergy) are the
  /// base its input is credited from, so a restarted node never credits what its peer had
  /// accumulated before. `initial_energy_J` ≥ 0 is this node's share E_0,i of the energy the
  /// scene holds at the start and may give back (half of the load's potential energy, say); 0
  /// for a spring that starts relaxed. Real-time safe.
  void Reset(double initial_energy_J = 0.0) noexcept;

  /// Starts a new budget window at a re-coupling (the peer back after a loss, a new peer
  /// incarnation): W_i counts only what happens from now on,
  ///   W_i = E_0,i + w·[E_in_i − E_in_i(now)] + (1 − w)·[E_in_j − E_in_j,latest] − [E_out_i −
  ///   E_out_i(now)],
  /// with `initial_energy_J` the fresh share E_0,i of what the scene stores NOW. A deficit the
  /// old window carried is dropped (it belonged to the coupling that ended), the PC gain is 0.
  /// The published counters (energy_in_J/energy_out_J) stay cumulative and monotonic, so the
  /// peer — re-based or not — never sees them go back. Call it after OnPeerEnergy of the
  /// first sample of the new window. Bound: if both ports exchanged nothing between their
  /// last sample before the window and their own re-base (the loop fades the coupling out and
  /// stops observing while the peer is lost), W(t) − W(re-base) ≥ −(E_0,1 + E_0,2) from then
  /// on; in any case the windows credit disjoint stretches of each counter, so over the whole
  /// run W ≥ −Σ E_0 minus the deficits dropped. Real-time safe.
  void Rebase(double initial_energy_J) noexcept;

  /// The peer's cumulative energies from its latest received sample, any age. Non-finite or
  /// negative values are ignored (the sample is invalid); a value lower than the previous one
  /// means a restarted peer: its new counters are credited from that value on and what the old
  /// ones credited in this window is kept (the budget never drops). Real-time safe.
  void OnPeerEnergy(double e_in_J, double e_out_J) noexcept;

  /// Impedance port: coupling force f_W on this device at the device's velocity v_W [m/s]
  /// → the force to render, f_W − α v_W [N]. dt_s > 0 is the tick period. Real-time safe.
  Eigen::Vector3d FilterForce(const Eigen::Vector3d& f_W, const Eigen::Vector3d& v_W,
                              double dt_s) noexcept;

  /// Admittance port: coupling velocity command v_d_W for this device given the force f_W
  /// that the user applies to it → the velocity to command, v_d_W + β f_W [m/s]. Real-time
  /// safe.
  Eigen::Vector3d FilterVelocity(const Eigen::Vector3d& v_d_W, const Eigen::Vector3d& f_W,
                                 double dt_s) noexcept;

  /// Cumulative energy into (out of) the coupling at this node's port [J]; sent to the peer
  /// in HapticState.coupling_energy_in / coupling_energy_out.
  double energy_in_J() const noexcept { return e_in_; }
  double energy_out_J() const noexcept { return e_out_; }
  double peer_energy_in_J() const noexcept { return peer_in_; }
  double peer_energy_out_J() const noexcept { return peer_out_; }
  /// W_i after this tick's PC [J]; < 0 only while a clamp or v ≈ 0 leaves a deficit.
  double observed_J() const noexcept { return Budget(e_in_, e_out_); }
  /// Energy dissipated by the PC so far [J] (part of energy_in_J()).
  double dissipated_J() const noexcept { return dissipated_; }
  /// The damping α [Ns/m] (impedance) or admittance β [m/(s·N)] of the last tick.
  double alpha() const noexcept { return alpha_; }
  const TdpaConfig& config() const noexcept { return config_; }
  /// Windows started (Reset and Rebase calls) and peer counter restarts seen by OnPeerEnergy.
  uint64_t rebases() const noexcept { return rebases_; }
  uint64_t peer_counter_restarts() const noexcept { return peer_restarts_; }

 private:
  /// Books P·dt (power into the coupling) and returns the PC gain for this tick given the
  /// port's "PC effort" |x|² (|v|² or |f|²).
  double Budget(double e_in_J, double e_out_J) const noexcept;
  double Observe(double power_W, double effort_sq, double gain_max, double dt_s) noexcept;

  TdpaConfig config_;
  double e0_ = 0.0;
  double e_in_ = 0.0, e_out_ = 0.0;
  double peer_in_ = 0.0, peer_out_ = 0.0;                ///< latest raw peer counters
  double base_in_ = 0.0, base_out_ = 0.0;                ///< own counters at the window's start
  double peer_base_in_ = 0.0, peer_base_out_ = 0.0;      ///< peer counters at the segment's start
  double peer_credit_in_ = 0.0, peer_credit_out_ = 0.0;  ///< earlier segments of the window
  uint64_t rebases_ = 0, peer_restarts_ = 0;
  double dissipated_ = 0.0;
  double alpha_ = 0.0;
};

}  // namespace hvt::coupling
