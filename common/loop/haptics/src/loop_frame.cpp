#include "hvt/haptics/loop_frame.hpp"

#include <type_traits>

namespace hvt::haptics {
namespace {

// clang-format off
/// HapticState field ← frame value. The scene's values are the previous tick's: the state is
/// published before the scene runs (docs/realtime-loop.md).
#define HVT_STATE_FIELDS(X)                                                          \
  X(position, f.in.self.p_W) X(orientation, f.in.self.q_WT)                          \
  X(linear_velocity, f.in.self.v_W) X(angular_velocity, f.in.self.w_W)               \
  X(measured_force, f.in.self.f_meas_W) X(measured_torque, f.in.self.tau_meas_W)     \
  X(commanded_force, f.out.f_d_W) X(device_mode, WireMode(f.out.causality))          \
  X(passivity_energy, f.passivity_J) X(scene_state, f.out.state)                     \
  X(progress, f.out.progress_m) X(indicator_force, f.out.indicator_force_N)          \
  X(indicator_velocity, f.out.indicator_velocity_mps)                                \
  X(indicator_acceleration, f.out.indicator_acceleration_mps2)                       \
  X(force_indicator, f.out.force_indicator) X(acoustic_cue, f.out.cue)               \
  X(end_position_warning, f.out.end_position_warning) X(scene_events, f.out.events)  \
  X(deflection, f.out.deflection_W) X(coupling_energy_in, f.coupling_energy_in_J)    \
  X(coupling_energy_out, f.coupling_energy_out_J) X(strategy, f.strategy)

/// TickRecord field ← frame value.
#define HVT_RECORD_FIELDS(X)                                                              \
  X(t_ns, f.t_ns) X(sequence, f.sequence) X(p, f.in.self.p_W) X(v, f.in.self.v_W)         \
  X(f_meas, f.in.self.f_meas_W) X(f_d, f.out.f_d_W) X(v_d, f.v_d_W)                       \
  X(peer_p, f.in.peer.p_W) X(peer_f, f.in.peer.f_meas_W) X(scene_state, f.out.state)      \
  X(events, f.out.events) X(causality, f.out.causality) X(peer_fresh, f.peer_fresh)       \
  X(contact_depth, f.in.contact.depth_m) X(in_contact, f.in.contact.in_contact)           \
  X(cue, f.out.cue) X(passivity_J, f.passivity_J) X(peer_valid, f.peer_alive)             \
  X(peer_gain, f.in.peer_gain) X(f_peer, f.out.f_peer_W)                                  \
  X(contact_fresh, f.contact_alive) X(t_trial_s, f.in.t_s) X(trial, f.trial)              \
  X(trial_running, f.trial_running) X(strategy, f.strategy) X(paused, f.fx.pause_model)   \
  X(cue_heard, f.cue_heard) X(cue_sent, f.fx.cue_out) X(correction, f.fx.correction_W)    \
  X(force_error_N, f.fx.force_error_N) X(progress, f.out.progress_m)                      \
  X(task_axis, f.task_axis) X(kp_estimate, f.fx.kp_estimate)                              \
  X(gain_scale, f.fx.gain_scale) X(f_render, f.cmd.f_render_W)
// clang-format on

core::WireDeviceMode WireMode(scenes::Causality c) noexcept {
  return c == scenes::Causality::kAdmittance ? core::WireDeviceMode::kAdmittance
                                             : core::WireDeviceMode::kImpedance;
}

// One overload per kind of slot: scalars and enums (as the value's integer), vectors, the
// orientation as w, x, y, z.
template <class D, class S>
std::enable_if_t<std::is_arithmetic_v<D> || std::is_enum_v<D>> Assign(D& d, const S& s) noexcept {
  d = static_cast<D>(s);
}
void Assign(core::Vec3& d, const Eigen::Vector3d& v) noexcept { d = {v.x(), v.y(), v.z()}; }
void Assign(double (&d)[3], const Eigen::Vector3d& v) noexcept {
  d[0] = v.x();
  d[1] = v.y();
  d[2] = v.z();
}
void Assign(core::Quat& d, const Eigen::Quaterniond& q) noexcept {
  d = {q.w(), q.x(), q.y(), q.z()};
}

}  // namespace

void FillState(const TickFrame& f, core::HapticStateMsg& m) noexcept {
#define HVT_COPY(slot, value) Assign(m.slot, value);
  HVT_STATE_FIELDS(HVT_COPY)
#undef HVT_COPY
}

void FillRecord(const TickFrame& f, TickRecord& r) noexcept {
#define HVT_COPY(slot, value) Assign(r.slot, value);
  HVT_RECORD_FIELDS(HVT_COPY)
#undef HVT_COPY
}

}  // namespace hvt::haptics
