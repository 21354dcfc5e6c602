#pragma once
/// A haptic scene (virtual environment) rendered inside the 1 kHz haptic loop.
///
/// Lifecycle (ros2_control style): construct from a SceneConfig/JSON (may allocate, may throw
/// core::InputError naming the field), Reset() before a trial, then Update() every tick.
/// Update() is real-time safe: no allocation, no locks, no I/O, never throws.
///
/// Causality per state (thesis §2.2, VR-independent control): an impedance state outputs a desired
/// force f_d_W on the tool; an admittance state outputs a desired velocity v_d_W. The haptic
/// node converts either into the device's desired position (impedance: minimum admittance Y,
/// admittance: x_d = ∫ v_d dt), so the device's inner loop never changes.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>

#include "hvt/core/types.hpp"

namespace hvt::scenes {

enum class Causality : uint8_t { kImpedance = 0, kAdmittance = 1 };

/// Visual force indicator (thesis §2.4 enhancements, §4.1.1): where the applied force
/// lies relative to the correct band [f_min, f_max]. kOff: indicator disabled or not in contact.
enum class ForceIndicator : uint8_t { kOff = 0, kTooSmall = 1, kCorrect = 2, kTooLarge = 3 };

/// Acoustic cue state (thesis §2.4.2, Fig. 2.12): which of the three sounds should play.
/// The scene only sets the state; playback happens outside the loop (see cue_sound.hpp).
enum class AcousticCue : uint8_t { kNone = 0, kTooSmall = 1, kDrilling = 2, kExcessive = 3 };

/// Everything a scene may read in one tick.
struct SceneInput {
  double t_s = 0.0;         ///< time since Reset() [s]
  double dt_s = 1e-3;       ///< haptic period [s]
  core::ToolState self;     ///< this user's device state (world frame)
  core::ToolState peer;     ///< the other user's latest state (two-user scenes)
  bool peer_valid = false;  ///< false until a valid peer sample has arrived
  /// Weight of every peer-dependent force in [0, 1]. The loop ramps it to 0 within 50 ms when
  /// the peer is lost (no fresh valid sample for --peer-timeout) and back to 1 when it returns,
  /// so a dead peer's last force never stays on this user's hand. Two-user scenes multiply
  /// every term that depends on the peer by it.
  double peer_gain = 1.0;
  /// Changes when the peer restarted (new incarnation): scenes re-take the peer's origin.
  uint64_t peer_incarnation = 0;
  core::ContactInfo contact;   ///< latest Contact from vr_server
  bool contact_valid = false;  ///< false until a Contact has arrived
  /// false while the latest Contact is older than --contact-timeout (vr_server lost): a stale
  /// contact never starts anything (drilling does not arm or enter on it).
  bool contact_fresh = true;
  /// Weight of contact-dependent forces in [0, 1]: ramps to 0 while vr_server is lost, so
  /// impedance contact scenes fade their contact force instead of dropping it in one step.
  double contact_gain = 1.0;
};

/// Events a scene raises in a tick (bit flags, OR-ed).
enum SceneEvent : uint32_t {
  kEventNone = 0,
  kEventCollision = 1u << 0,    ///< first contact with the object (T_simstart)
  kEventDrillStart = 1u << 1,   ///< material removal started (T_drillstart)
  kEventEndPoint = 1u << 2,     ///< target end point reached inside its window (T_simstop)
  kEventOvershoot = 1u << 3,    ///< passed the end point window: failed trial
  kEventTimeLimit = 1u << 4,    ///< trial time limit reached
  kEventLayerChange = 1u << 5,  ///< push-button layer changed
};

/// What a scene writes in a tick.
struct SceneOutput {
  Causality causality = Causality::kImpedance;
  Eigen::Vector3d f_d_W = Eigen::Vector3d::Zero();  ///< impedance: force on the tool [N]
  Eigen::Vector3d v_d_W = Eigen::Vector3d::Zero();  ///< admittance: desired velocity [m/s]
  bool lock_rotation = false;  ///< velocity fixing (eq. 2.32): rotations blocked
  /// Scene's discrete state (e.g. 0 free, 1 contact, 2 drilling). 0 must mean "out of
  /// contact, the task's start state": a session starts a trial only then (StartGate).
  uint32_t state = 0;
  uint32_t events = kEventNone;  ///< SceneEvent flags raised in this tick
  double stored_energy_J = 0.0;  ///< energy stored by the scene (springs), for passivity
  /// The part of the force acting on this user that depends on the peer [N] (two-user scenes:
  /// the coupling force; for admittance scenes the force-equivalent that drives v_d). Zero in
  /// single-user scenes. Recorded, so a fault test can see the coupling fade.
  Eigen::Vector3d f_peer_W = Eigen::Vector3d::Zero();

  // ---- State for viewers, the trainer console and the logger (not rendered haptically) ----
  /// Task coordinate [m]: drilling depth past the entry point; button travel along the push
  /// axis; penetration for walls/box/saw. 0 when the scene has none.
  double progress_m = 0.0;
  ForceIndicator force_indicator = ForceIndicator::kOff;  ///< visual force indicator
  double indicator_force_N = 0.0;            ///< force shown on the indicator (thrust) [N]
  double indicator_velocity_mps = 0.0;       ///< velocity bar: feed velocity along the axis [m/s]
  double indicator_acceleration_mps2 = 0.0;  ///< acceleration bar [m/s^2]
  bool end_position_warning = false;         ///< close to (or past) the drilling end point
  AcousticCue cue = AcousticCue::kNone;      ///< which acoustic cue should be playing
  /// Deformable tool (saw blade): deflection of the loaded tip node, world frame [m].
  Eigen::Vector3d deflection_W = Eigen::Vector3d::Zero();
};

/// Interface every scene implements. One instance per user (per-user mutable state).
class Scene {
 public:
  virtual ~Scene() = default;
  /// Short name as used by `--scene` (e.g. "drilling").
  virtual const char* Name() const noexcept = 0;
  /// Back to the initial state. Real-time safe.
  virtual void Reset() noexcept = 0;
  /// One haptic tick. Real-time safe: no allocation, lock, I/O or throw.
  virtual void Update(const SceneInput& in, SceneOutput& out) noexcept = 0;
};

}  // namespace hvt::scenes
