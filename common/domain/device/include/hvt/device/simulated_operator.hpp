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
///   student:kp=1.4,ts=0.15,tau=0.2,tremor=0.5,bias=-8,plan=32.5,seed=1,...
///                               a drilling student who reacts to what he perceives (eq. 4.8)
///                               and learns across trials (two-rate model); simulated_people.hpp
///   trainer:force=40.5,observe=y,hold=0,seed=1,...
///                               a skilled trainer; observes the student's plotted force by a
///                               displacement Δy along `observe` (FD v2, FVL)
///   population:seed=S,index=I   student I of the seeded population (DrawStudent)
/// Common keys of idle/sine/force/track: tremor=AMPLITUDE_N (8–12 Hz), tremor_frequency=10.
/// Every key of student, trainer and population: common/domain/device/README.md.

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "hvt/core/types.hpp"
#include "hvt/device/simulated_people.hpp"

namespace hvt::device {

enum class OperatorKind : uint8_t { kIdle, kSine, kForce, kTrack, kStudent, kTrainer };

/// The flat fields are those of idle/sine/force/track; student and trainer read only their own
/// struct (`axis` mirrors their arm axis after ParseOperator).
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
  StudentConfig student;  ///< kStudent only
  TrainerConfig trainer;  ///< kTrainer only
};

/// Parses an operator specification; throws core::InputError naming the bad key or value and
/// the accepted ones.
OperatorConfig ParseOperator(const std::string& spec);

/// Force model of one simulated person. Construction may allocate and throw
/// core::InputError (student: dead-time buffer); Force() and Step() are real-time safe.
class SimulatedOperator {
 public:
  explicit SimulatedOperator(const OperatorConfig& c);
  /// Force the person applies to the device at time t for the given device state [N].
  /// idle/sine/force/track are functions of these arguments alone. student/trainer are
  /// stateful: Force() returns the force of their last Step() (zero before the first).
  Eigen::Vector3d Force(double t_s, const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W,
                        const Eigen::Vector3d& p0_W) const noexcept;
  /// One integration substep with everything the person senses (SimulatedDisplay calls this
  /// every substep). For idle/sine/force/track identical to Force(). Real-time safe.
  Eigen::Vector3d Step(const Sensation& s) noexcept;
  const OperatorConfig& config() const noexcept { return c_; }
  /// The student (kStudent) / trainer (kTrainer) behind this operator, else null.
  const SimulatedStudent* student() const noexcept;
  const SimulatedTrainer* trainer() const noexcept;

 private:
  OperatorConfig c_;
  SimulatedStudent student_;
  SimulatedTrainer trainer_;
  Eigen::Vector3d f_last_ = Eigen::Vector3d::Zero();
};

}  // namespace hvt::device
