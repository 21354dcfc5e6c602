#pragma once
// Internal to the transport backends: the field lists of every message, written once and
// expanded by each backend's converter (HVT_FIELDS_<Name> for every row of HVT_MESSAGE_TYPES,
// topics.hpp), so the mapping plain ↔ generated cannot drift
// between vendors. Fields needing special handling (sequences, strings) are not listed.

#include <array>
#include <cstddef>
#include <type_traits>

// clang-format off
#define HVT_FIELDS_HapticState(X)                                                          \
  X(user_id) X(user_name) X(role) X(device_mode) X(sequence_number) X(send_time_ns)         \
  X(position) X(orientation) X(linear_velocity) X(angular_velocity) X(measured_force)       \
  X(measured_torque) X(commanded_force) X(passivity_energy) X(scene_state) X(peer_sequence) \
  X(progress) X(indicator_force) X(indicator_velocity) X(indicator_acceleration)            \
  X(force_indicator) X(acoustic_cue) X(end_position_warning) X(scene_events) X(deflection)  \
  X(incarnation) X(coupling_energy_in) X(coupling_energy_out) X(vendor) \
  X(strategy)

#define HVT_FIELDS_Contact(X)                                                    \
  X(user_id) X(in_contact) X(object_id) X(entry_point) X(normal) X(axis) X(depth) \
  X(pose_sequence) X(pose_send_time_ns) X(send_time_ns)

#define HVT_FIELDS_ObjectPose(X) X(object_id) X(position) X(orientation)

#define HVT_FIELDS_SceneState(X) X(sequence_number) X(send_time_ns) X(scene_name) X(scene_state)

#define HVT_FIELDS_TrainingCommand(X)                                               \
  X(sequence_number) X(send_time_ns) X(kind) X(target_user) X(scenario) X(strategy) \
  X(parameter) X(value) X(trial)

#define HVT_FIELDS_Cue(X) \
  X(sequence_number) X(send_time_ns) X(target_user) X(kind) X(code) X(intensity)

#define HVT_FIELDS_TrialEvent(X)                                                             \
  X(sequence_number) X(send_time_ns) X(user_name) X(trial) X(kind) X(trial_time) X(position) \
  X(force) X(sample_sequence)

#define HVT_FIELDS_TrialResult(X)                                                    \
  X(sequence_number) X(send_time_ns) X(user_name) X(trial) X(success) X(skill_level) \
  X(features) X(distance) X(t_sim_start) X(t_drill_start) X(t_sim_stop) X(flags)
// clang-format on

namespace hvt::transport::internal {

// Scalars and enums, in either direction.
template <class D, class S>
std::enable_if_t<(std::is_arithmetic_v<D> || std::is_enum_v<D>)&&(std::is_arithmetic_v<S> ||
                                                                  std::is_enum_v<S>)>
CopyField(D& d, const S& s) noexcept {
  if constexpr (std::is_enum_v<S>) {
    d = static_cast<D>(static_cast<std::underlying_type_t<S>>(s));
  } else {
    d = static_cast<D>(s);
  }
}
template <class D, class S, std::size_t N>
void CopyField(std::array<D, N>& d, const std::array<S, N>& s) noexcept {
  for (std::size_t i = 0; i < N; ++i) CopyField(d[i], s[i]);
}
template <class D, class S, std::size_t N>
void CopyField(std::array<D, N>& d, const S (&s)[N]) noexcept {
  for (std::size_t i = 0; i < N; ++i) CopyField(d[i], s[i]);
}
template <class D, class S, std::size_t N>
void CopyField(D (&d)[N], const std::array<S, N>& s) noexcept {
  for (std::size_t i = 0; i < N; ++i) CopyField(d[i], s[i]);
}

}  // namespace hvt::transport::internal
