#pragma once
/// Plain data types shared by every library. No DDS type ever crosses into algorithms:
/// transport backends convert generated IDL types to and from these structs.
/// Frames: _W = world (the virtual scene), _T = tool frame (z = drill axis). SI units.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace hvt::core {

/// State of one user's haptic display end-effector, as measured in one 1 kHz tick.
struct ToolState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();             ///< position [m]
  Eigen::Quaterniond q_WT = Eigen::Quaterniond::Identity();  ///< orientation tool→world
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();             ///< linear velocity [m/s]
  Eigen::Vector3d w_W = Eigen::Vector3d::Zero();             ///< angular velocity [rad/s]
  Eigen::Vector3d f_meas_W = Eigen::Vector3d::Zero();    ///< force the human applies, sensor [N]
  Eigen::Vector3d tau_meas_W = Eigen::Vector3d::Zero();  ///< torque the human applies [Nm]
};

/// Latest collision result for one user's tool, as computed by vr_server (Contact topic).
struct ContactInfo {
  bool in_contact = false;
  uint32_t object_id = 0;                                   ///< which scene object
  Eigen::Vector3d entry_point_W = Eigen::Vector3d::Zero();  ///< first contact point [m]
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();      ///< outward surface normal
  Eigen::Vector3d axis_W = Eigen::Vector3d::UnitZ();        ///< drill axis at entry
  double depth_m = 0.0;           ///< depth of the tool tip past the entry point along axis_W
  uint64_t pose_sequence = 0;     ///< sequence of the HapticState this contact answers
  int64_t pose_send_time_ns = 0;  ///< send time of that HapticState (monotonic)
};

}  // namespace hvt::core
