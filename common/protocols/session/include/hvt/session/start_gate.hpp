#pragma once
/// A trial starts from the task's start state (README "Sessions"): every user's tool out of
/// contact and at rest. The session runner, the trainer console and the in-silico study feed
/// one StartGate per user with what that user's node publishes (HapticState: scene_state,
/// linear_velocity) and start trial n only when every gate is ready; after `timeout_s` they
/// refuse with one line naming the user (StartGate::Why()).
///
/// "Out of contact" is the scene's discrete state 0 (every scene's free state: drilling
/// kDrillFree, the button released, the load and spring tasks at rest); "at rest" is
/// |v| < max_speed_mps without interruption for rest_s.

#include <string>

namespace hvt::session {

struct StartGateConfig {
  double max_speed_mps = 0.005;  ///< at rest below this speed [m/s]
  double rest_s = 0.2;           ///< for at least this long [s]
  double timeout_s = 30.0;       ///< the runner refuses the trial after this long [s]
};

class StartGate {
 public:
  /// Throws core::InputError for a non-positive speed, a negative rest or timeout.
  explicit StartGate(const StartGateConfig& c = {});
  /// Forgets what was observed (before a new trial).
  void Reset() noexcept;
  /// One observation at time t [s] (any monotonic clock): the scene's discrete state and the
  /// tool's speed [m/s]. A non-finite speed counts as moving.
  void Observe(double t_s, unsigned scene_state, double speed_mps) noexcept;
  /// Out of contact and at rest for rest_s, as of the last observation.
  bool ready() const noexcept;
  /// Something was observed since Reset().
  bool observed() const noexcept { return observed_; }
  /// Why the gate is not ready, for the refusal line ("still in contact (scene state 2)",
  /// "moving at 9.1 mm/s", "nothing received"); empty when ready.
  std::string Why() const;
  const StartGateConfig& config() const noexcept { return c_; }

 private:
  StartGateConfig c_;
  bool observed_ = false;
  unsigned state_ = 0;
  double speed_ = 0.0;
  double t_last_ = 0.0;
  double rest_since_ = 0.0;  ///< start of the current stretch out of contact and at rest
  bool resting_ = false;
};

}  // namespace hvt::session
