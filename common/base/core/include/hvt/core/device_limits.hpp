#pragma once
/// The one description of a haptic display's limits, shared by the device (which enforces
/// them), the scenes (which check stability against them and clamp their outputs) and the
/// peer filter (which refuses a peer state beyond them).

namespace hvt::core {

/// Mechanical and timing limits of one haptic display.
///
/// Defaults: ViSHaRD10 (thesis §2.4, Table 2.4) at a 1 kHz haptic rate.
/// b_md: ViSHaRD10 is admittance controlled — the human feels the closed inner position loop,
/// not the bare mechanism, so the damping a virtual environment sees is that loop's derivative
/// action. With moving mass m = 23 kg, a closed-loop bandwidth of ≈ 30 Hz and damping ratio
/// ζ ≈ 0.7: b_md ≈ 2ζ·m·ω = 2·0.7·23·2π·30 ≈ 6.1e3 Ns/m; we use 6000 Ns/m. A backdrivable
/// impedance-type display (e.g. a Phantom) has b_md of order 1–10 Ns/m; set it accordingly.
/// max_velocity: the thesis gives "> 1 m/s" for ViSHaRD10; 1.0 m/s is the rated figure every
/// part of the system uses (the device saturates there, scenes clamp there).
struct DeviceLimits {
  double b_md_Nspm = 6000.0;       ///< effective device damping b_md [Ns/m]
  double haptic_rate_Hz = 1000.0;  ///< haptic loop rate, T = 1 / rate [Hz]
  double max_force_N = 170.0;      ///< peak force [N] (ViSHaRD10: 170 N)
  double max_velocity_mps = 1.0;   ///< translational velocity limit [m/s] (ViSHaRD10: > 1 m/s)
  double moving_mass_kg = 23.0;    ///< mass of the moving parts [kg] (ViSHaRD10: ≈ 23 kg)
  double workspace_half_m = 0.6;   ///< |x|,|y|,|z| ≤ this around the origin [m]

  /// Haptic period T [s].
  double period_s() const noexcept { return 1.0 / haptic_rate_Hz; }
};

}  // namespace hvt::core
