#pragma once
/// Simulated human operators: the force a person applies to the end-effector, as a function
/// of time and the device's motion (arm impedance). They are parameters of the simulated
/// display, never special cases in the loop, so a real person on a real device is the same
/// code path.
///
/// Specification string (flag --operator): NAME[:key=value,key=value...]
///   idle                        no force (sensor noise only)
///   sine:amplitude=3,frequency=0.5,axis=z
///                               push gently back and forth [N, Hz]
///   force:force=40,ramp=0.5,axis=z,start=0
///                               hold a constant force [N] after a ramp [s] from time start [s]
///   track:to=0.10,speed=0.02,stiffness=800,damping=60,axis=z,start=0,max_force=80
///                               move along the axis to position `to` [m] at `speed` [m/s]
///                               with arm stiffness [N/m] and damping [Ns/m]
/// Common keys: tremor=AMPLITUDE_N (8–12 Hz), tremor_frequency=10, seed=N.

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "hvt/core/types.hpp"

namespace hvt::device {

enum class OperatorKind : uint8_t { kIdle, kSine, kForce, kTrack };

struct OperatorConfig {
  OperatorKind kind = OperatorKind::kIdle;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double amplitude_N = 3.0;
  double frequency_hz = 0.5;
  double force_N = 40.0;
  double ramp_s = 0.5;
  double start_s = 0.0;
  double to_m = 0.10;
  double speed_mps = 0.02;
  double stiffness_N_per_m = 800.0;
  double damping_Ns_per_m = 60.0;
  double max_force_N = 80.0;
  double tremor_N = 0.0;
  double tremor_frequency_hz = 10.0;
};

/// Parses an operator specification; throws core::InputError naming the bad key or value and
/// the accepted ones.
OperatorConfig ParseOperator(const std::string& spec);

/// Real-time safe force model of one simulated person.
class SimulatedOperator {
 public:
  explicit SimulatedOperator(const OperatorConfig& c) : c_(c) {}
  /// Force the person applies to the device at time t for the given device state [N].
  Eigen::Vector3d Force(double t_s, const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W,
                        const Eigen::Vector3d& p0_W) const noexcept;
  const OperatorConfig& config() const noexcept { return c_; }

 private:
  OperatorConfig c_;
};

}  // namespace hvt::device
