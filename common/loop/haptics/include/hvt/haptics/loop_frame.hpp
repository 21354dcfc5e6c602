#pragma once
/// What one tick of the haptic loop computed (TickFrame), and the two field tables that copy it
/// into the outgoing HapticState and into the trial record (TickRecord). Each table is one
/// list of rows "destination field ← frame value" (src/loop_frame.cpp), like the transport's
/// message field lists, so no field is copied by hand in the loop. Real-time safe.

#include <Eigen/Core>
#include <cstdint>

#include "hvt/core/messages.hpp"
#include "hvt/device/device.hpp"
#include "hvt/scenes/scene.hpp"
#include "hvt/training/strategy.hpp"

namespace hvt::haptics {

/// One sample of the trial record (drained off the loop by the recorder).
struct TickRecord {
  int64_t t_ns;
  uint64_t sequence;
  double p[3], v[3], f_meas[3], f_d[3], v_d[3];
  double peer_p[3], peer_f[3];
  uint32_t scene_state;
  uint32_t events;
  uint8_t causality;
  uint8_t peer_fresh;
  double contact_depth;
  uint8_t in_contact;
  uint8_t cue;  ///< scenes::AcousticCue
  double passivity_J;
  uint8_t peer_valid;     ///< a fresh valid peer sample within peer_timeout
  double peer_gain;       ///< weight of peer-dependent forces [0, 1]
  double f_peer[3];       ///< the peer-dependent force the scene applied [N]
  uint8_t contact_fresh;  ///< the latest Contact is within contact_timeout
  double t_trial_s;       ///< since the trial started [s]
  uint32_t trial;         ///< trial number (0 = before the first trial)
  uint8_t trial_running;  ///< between start and stop of the trial
  uint8_t strategy;       ///< index into training::StrategyNames()
  uint8_t paused;         ///< the strategy holds the trainer model (FVL-model)
  uint8_t cue_heard;      ///< training::CueCode of the last cue this node heard
  uint8_t cue_sent;       ///< cue sent to the peer in this tick (0 = none)
  double correction[3];   ///< T_c the strategy applied (force [N] or velocity [m/s])
  double force_error_N;   ///< f_t − f_s as the strategy saw it
  double progress;        ///< the scene's task coordinate [m] (drilling depth, HapticState)
  uint8_t task_axis;      ///< the scene's task axis: 0 x, 1 y, 2 z (scenes::SceneTraits)
  double kp_estimate;     ///< adaptive trainer: the student's K_p estimate (eq. 4.4; 0 none)
  double gain_scale;      ///< FVL-adaptive: γ̄/γ = K_p,ref/K_p as applied (eq. 4.5; 1 otherwise)
  double f_render[3];     ///< the force commanded to the display (DeviceCommand::f_render_W) [N]
};

/// The values of one tick, written by the loop's stages in turn (docs/realtime-loop.md): the
/// device's state and the peer's and the contact (in), what the scene, the strategy, the
/// passivity controller and the clamp made of them (out, fx), the device command (cmd).
struct TickFrame {
  int64_t t_ns = 0;       ///< tick time
  uint64_t sequence = 0;  ///< HapticState.sequence_number published in this tick
  scenes::SceneInput in{};
  scenes::SceneOutput out{};
  training::StrategyEffects fx{};
  device::DeviceCommand cmd{};
  Eigen::Vector3d x_d_W = Eigen::Vector3d::Zero();  ///< VR-independent control's output
  Eigen::Vector3d v_d_W = Eigen::Vector3d::Zero();
  double passivity_J = 0.0;            ///< scenes::PassivityMonitor::margin_J() [J]
  double coupling_energy_in_J = 0.0;   ///< the coupling's passivity counters (TDPA) [J]
  double coupling_energy_out_J = 0.0;  ///<
  bool peer_fresh = false;             ///< this tick used a new peer sample
  bool peer_alive = false;             ///< a fresh valid peer sample within peer_timeout
  bool contact_alive = false;          ///< the latest Contact is within contact_timeout
  uint32_t trial = 0;                  ///< trial number (0 = before the first trial)
  bool trial_running = false;          ///< between start and stop of the trial
  int strategy = 0;                    ///< index into training::StrategyNames()
  uint32_t cue_heard = 0;              ///< training::CueCode of the last cue heard
  uint64_t cue_heard_seq = 0;          ///< grows with every cue heard
  Eigen::Index task_axis = 2;          ///< the scene's task axis: 0 x, 1 y, 2 z
};

/// Copies the frame into the state fields of `m` (not its identity, sequence number or send
/// time). Real-time safe.
void FillState(const TickFrame& f, core::HapticStateMsg& m) noexcept;
/// Copies the frame into every field of `r`. Real-time safe.
void FillRecord(const TickFrame& f, TickRecord& r) noexcept;

}  // namespace hvt::haptics
