#pragma once
/// The identified trainer model as a haptic display (thesis §4.3): the model runs
/// along the trainer's reference velocity v_t,ref on the task axis and yields the trainer's
/// force f_t; Read() reports the model's position p_t and f_t as a person's device would
/// report the hand's, so the node publishes its HapticState exactly as for a person and the
/// student's node cannot tell a model from a person. Write() advances the reference by one
/// period unless the strategy paused the model (DeviceCommand::shown.pause, eq. 4.2–4.3); a
/// new trial number starts the reference again.
///
/// Lifecycle: construct (allocates, throws core::InputError), then Read()/Write() real-time
/// safe.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hvt/device/device.hpp"
#include "hvt/identification/model.hpp"
#include "hvt/identification/simulate.hpp"

namespace hvt::training {

/// v_t,ref(t): piecewise-linear in t, held at its last value after the end.
struct ReferenceProfile {
  std::vector<double> t_s;
  std::vector<double> v_mps;
  std::vector<double> a_mps2;  ///< the acceleration regressor; empty: the slope of v_mps
};

/// Reads a reference from CSV (columns t [s] and xd [m/s], or a haptic_node record: the
/// recorded path of `axis` tick by tick — time = ticks × the median period, velocity = the
/// record's velocity plus a correction that keeps its per-tick integral on the recorded
/// position (within 10 ticks), acceleration = the slope of that velocity smoothed over ±25
/// ticks — so the model is where the trainer was, at the trainer's speed, at every tick).
/// Throws core::InputError naming the file, row and column.
ReferenceProfile LoadReference(const std::string& path, char axis = 'z');

struct TrainerModelDeviceConfig {
  Eigen::Vector3d task_axis_W = Eigen::Vector3d::UnitZ();  ///< the model's 1-DoF axis
  Eigen::Vector3d start_W = Eigen::Vector3d::Zero();       ///< p_t at x = model.initial_position
  ReferenceProfile reference;                              ///< empty: constant v_ref_mps
  double v_ref_mps = 0.01;  ///< constant reference when `reference` is empty
  double period_s = 1e-3;
  device::DeviceLimits limits;      ///< f_t is clamped to max_force_N (and counted)
  bool accept_non_passive = false;  ///< refuse a model with a non-passive state unless set
};

class TrainerModelDevice final : public device::Device {
 public:
  /// Throws core::InputError: regressors the runner cannot evaluate, a non-passive state
  /// without accept_non_passive, an invalid reference.
  TrainerModelDevice(const identification::Model& model, const TrainerModelDeviceConfig& c);
  const char* Name() const noexcept override { return "trainer_model"; }
  const device::DeviceLimits& limits() const noexcept override { return c_.limits; }
  void Read(core::ToolState& out) noexcept override;
  void Write(const device::DeviceCommand& cmd) noexcept override;

  /// Ticks f_t was clamped to the device's force limit.
  uint64_t clamped_ticks() const noexcept { return clamped_; }
  /// Ticks spent paused in the current trial.
  uint64_t paused_ticks() const noexcept { return paused_; }
  int state() const noexcept { return runner_.state(); }
  bool has_non_passive_state() const noexcept { return non_passive_; }

 private:
  TrainerModelDeviceConfig c_;
  identification::TrainerModelRunner runner_;
  double x0_ = 0.0, x_ = 0.0, v_ = 0.0, v_prev_ = 0.0, f_ = 0.0, tau_ = 0.0;
  uint32_t trial_ = 0;
  size_t ref_index_ = 0;
  uint64_t clamped_ = 0, paused_ = 0;
  bool non_passive_ = false;
};

}  // namespace hvt::training
