#pragma once
/// Time-domain passivity control of the user–user coupling (issue 10, part 4): a passivity
/// observer (PO) and passivity controller (PC) after Ryu & Hannaford (2002), in the network
/// form of Ryu, Artigas & Preusche (2010): each node transmits its CUMULATIVE input and
/// output energies with its state, so a time-varying delay or a lost packet only delays the
/// energy budget — it never has to be integrated across the link.
///
/// The two-port. The coupling between user 1 and user 2 (the scene computed at both nodes
/// from delayed peer state, plus the network) is a two-port. At port i the power flowing INTO
/// the coupling is P_i = −f_i·v_i for an impedance port (f_i the coupling force on device i,
/// v_i its velocity) and P_i = f_i·v_i for an admittance port (f_i the force user i applies,
/// v_i the coupling's velocity command). Per tick, P_i·dt > 0 adds to E_in_i, < 0 to E_out_i;
/// both are non-decreasing. Its true energy W = E_in_1 − E_out_1 + E_in_2 − E_out_2 (+ the
/// scene's initial stored energy E_0) is ≥ 0 for a passive coupling.
///
/// Observer, one instance per node (node i, peer j, peer values as last received, age τ):
///   W_i(t) = E_0 + E_in_i(t) − E_out_i(t) + E_in_j(t − τ) − E_out_j(t − τ).
/// It keeps the local spring feel: user i can take back the energy he put in even while the
/// peer holds still (the strict per-direction form E_out_i ≤ E_in_j(t−τ) would absorb it).
///
/// Controller: when the tentative W_i of this tick is negative the node dissipates the
/// deficit on its own port, impedance f' = f − α v with α = −W_i/(|v|² dt), admittance
/// v' = v + β f with β = −W_i/(|f|² dt) (f the USER's force, so +βf is a series damper), α
/// and β bounded by the config. The dissipation is energy taken from the port and counts into
/// E_in_i (the PC is inside the two-port, as in Ryu & Hannaford). Afterwards W_i = 0.
///
/// Bound. Node i enforces W_i(t) ≥ 0, and E_in_j only grows, so
///   W(t) = W_i(t) + [E_in_j(t) − E_in_j(t−τ)] − [E_out_j(t) − E_out_j(t−τ)]
///        ≥ −[E_out_j(t) − E_out_j(t−τ)]        (and symmetrically with i, j exchanged):
/// the energy the coupling can ever have created is at most what one node output during the
/// age τ of the other's latest sample (delay + jitter + the gaps of lost packets), itself at
/// most max_force·max_velocity·τ on the device. It is a bound at every instant and does not
/// accumulate: the coupling is passive with a finite offset, so with damped terminations
/// (a hand, the device) an oscillation cannot be sustained. Stale or lost samples never make
/// it worse than this: they only lengthen τ. While a clamp (α_max, β_max) limits the PC,
/// W_i stays negative and the rest of the deficit is carried to the next ticks.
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
  /// W_i = E_0 + w·E_in_i + (1 − w)·E_in_j(t − τ) − E_out_i ≥ 0, w = own_share: every joule
  /// that enters is split once between the two nodes. Strictly passive: W(t) ≥ −E_0.
  kSplit = 0,
  /// W_i = E_0 + E_in_i − E_out_i + E_in_j(t − τ) − E_out_j(t − τ) ≥ 0: both nodes see one
  /// pool. W(t) ≥ −(one node's output within τ) only; both nodes can spend the same joule
  /// within τ, and a light, weakly damped pair sustains an oscillation (tdpa_test).
  kShared = 1,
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

  /// Zero energies, no peer values yet. `initial_energy_J` ≥ 0 is E_0, the energy the scene
  /// holds at the start and may give back (e.g. the load's potential energy); 0 for a spring
  /// that starts relaxed. Real-time safe.
  void Reset(double initial_energy_J = 0.0) noexcept;

  /// The peer's cumulative energies from its latest received sample, any age. Non-finite or
  /// negative values are ignored (the sample is invalid); a value lower than the previous one
  /// means a restarted peer and replaces it. Real-time safe.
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

 private:
  /// Books P·dt (power into the coupling) and returns the PC gain for this tick given the
  /// port's "PC effort" |x|² (|v|² or |f|²).
  double Budget(double e_in_J, double e_out_J) const noexcept;
  double Observe(double power_W, double effort_sq, double gain_max, double dt_s) noexcept;

  TdpaConfig config_;
  double e0_ = 0.0;
  double e_in_ = 0.0, e_out_ = 0.0;
  double peer_in_ = 0.0, peer_out_ = 0.0;
  double dissipated_ = 0.0;
  double alpha_ = 0.0;
};

}  // namespace hvt::coupling
