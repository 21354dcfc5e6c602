#include "hvt/session/start_gate.hpp"

#include <cmath>
#include <cstdio>

#include "hvt/core/error.hpp"

namespace hvt::session {

StartGate::StartGate(const StartGateConfig& c) : c_(c) {
  if (!(c.max_speed_mps > 0.0) || !std::isfinite(c.max_speed_mps)) {
    throw core::InputError("start gate: the rest speed must be > 0 m/s");
  }
  if (!(c.rest_s >= 0.0) || !std::isfinite(c.rest_s)) {
    throw core::InputError("start gate: the rest time must be >= 0 s");
  }
  if (!(c.timeout_s >= 0.0) || !std::isfinite(c.timeout_s)) {
    throw core::InputError("start gate: the start timeout must be >= 0 s");
  }
}

void StartGate::Reset() noexcept {
  observed_ = false;
  resting_ = false;
  state_ = 0;
  speed_ = 0.0;
  t_last_ = rest_since_ = 0.0;
}

void StartGate::Observe(double t_s, unsigned scene_state, double speed_mps) noexcept {
  const bool still = scene_state == 0 && std::isfinite(speed_mps) && speed_mps < c_.max_speed_mps;
  if (!still) {
    resting_ = false;
  } else if (!resting_) {
    resting_ = true;
    rest_since_ = t_s;
  }
  observed_ = true;
  state_ = scene_state;
  speed_ = speed_mps;
  t_last_ = t_s;
}

bool StartGate::ready() const noexcept {
  return observed_ && resting_ && t_last_ - rest_since_ >= c_.rest_s - 1e-9;
}

std::string StartGate::Why() const {
  if (ready()) return "";
  if (!observed_) return "nothing received";
  char b[96];
  if (state_ != 0) {
    std::snprintf(b, sizeof b, "still in contact (scene state %u)", state_);
  } else if (!(std::isfinite(speed_) && speed_ < c_.max_speed_mps)) {
    std::snprintf(b, sizeof b, "moving at %.1f mm/s (at rest below %.1f mm/s)", speed_ * 1e3,
                  c_.max_speed_mps * 1e3);
  } else {
    std::snprintf(b, sizeof b, "at rest for %.2f s of %.2f s", t_last_ - rest_since_, c_.rest_s);
  }
  return b;
}

}  // namespace hvt::session
