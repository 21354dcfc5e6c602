#pragma once
/// Kinematics mapping between a haptic display and the virtual scene (thesis §2.4.4,
/// eq. 2.28–2.31). Four frames: the display's world frame (wh) and end-effector frame
/// (eh), the virtual scene's world frame (wv) and the virtual tool's frame (ev).
///  * ^wv R_wh — how the display is mounted relative to the scene (fixed, configured);
///  * ^wh R_eh — the display's end-effector orientation (measured every tick);
///  * ^eh R_ev — the virtual tool's orientation in the end-effector frame (fixed). Either
///    configured, or calibrated once from the initial orientations (eq. 2.28–2.29):
///      ^ev R_eh = ^ev R_wv · ^wv R_wh · ^wh R_eh   ⇒   ^eh R_ev = (^ev R_eh)ᵀ;
///  * the virtual tool's orientation (eq. 2.30):  ^wv R_ev = ^wv R_wh · ^wh R_eh · ^eh R_ev.
///    (Eq. 2.31 is the transpose OpenInventor wants; Eigen needs none.)
/// Positions map as p_wv = t + s · ^wv R_wh · p_wh (workspace scale s). Velocities scale with s,
/// forces with 1/s, so that f·v — the power through the port — is the same in both frames and
/// the mapping adds no energy (passivity, eq. 2.24–2.27, is unaffected). Velocity fixing
/// (eq. 2.32) follows: a desired velocity along the virtual tool's axis maps to one along the
/// end-effector's z axis when ^eh R_ev maps the tool axis onto it.
///
/// The loop runs in the virtual frame: MappedDevice maps every Read() into it and every
/// Write() back, so the peer, vr_server and the recorder see one shared world whatever way
/// each display is mounted. Real-time safe after construction.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "hvt/device/device.hpp"

namespace hvt::device {

struct KinematicsConfig {
  Eigen::Quaterniond R_wv_wh = Eigen::Quaterniond::Identity();  ///< display mount → scene
  Eigen::Vector3d t_wv = Eigen::Vector3d::Zero();  ///< scene position of the display origin [m]
  double scale = 1.0;                              ///< workspace scale s (virtual / device)
  Eigen::Quaterniond R_eh_ev = Eigen::Quaterniond::Identity();  ///< virtual tool in the EE
  /// true: ^eh R_ev is calibrated at the first Read() so that the virtual tool starts at
  /// `initial_R_wv_ev` (eq. 2.29); false: R_eh_ev as given.
  bool calibrate_tool = false;
  Eigen::Quaterniond initial_R_wv_ev = Eigen::Quaterniond::Identity();

  bool identity() const noexcept;
};

/// Reads a kinematics JSON object. Keys (all optional; unknown keys are refused):
///   "mount_rpy_deg": [roll, pitch, yaw] of ^wv R_wh (Z-Y-X: R = Rz(yaw)·Ry(pitch)·Rx(roll)),
///   "offset_m": [x, y, z] = t, "scale": s in [0.01, 100],
///   "tool_rpy_deg": [r, p, y] of ^eh R_ev, or
///   "calibrate_tool_rpy_deg": [r, p, y] of the virtual tool's initial orientation ^wv R_ev(0).
/// Throws core::InputError naming `source` and the key.
KinematicsConfig ParseKinematicsConfig(const nlohmann::json& j, const std::string& source);
/// Loads ParseKinematicsConfig from a file; throws core::InputError naming it.
KinematicsConfig LoadKinematicsFile(const std::string& path);
/// Rotation Rz(yaw)·Ry(pitch)·Rx(roll) from degrees.
Eigen::Quaterniond RotationFromRpyDeg(double roll, double pitch, double yaw) noexcept;

class KinematicsMap {
 public:
  explicit KinematicsMap(const KinematicsConfig& c = {});

  /// Eq. 2.28–2.29: ^eh R_ev such that the tool's orientation is `R_wv_ev` while the
  /// end-effector's is `R_wh_eh`. Real-time safe.
  void CalibrateTool(const Eigen::Quaterniond& R_wh_eh, const Eigen::Quaterniond& R_wv_ev) noexcept;

  /// Display → scene: pose (eq. 2.30), velocities, measured force and torque. Real-time safe.
  void ToVirtual(const core::ToolState& device, core::ToolState& virt) const noexcept;
  /// Scene → display: desired position, velocity and rendered force of a command, and the
  /// vectors the person at the display perceives (task axis, peer force, avatar position).
  void ToDevice(const DeviceCommand& virt, DeviceCommand& device) const noexcept;

  Eigen::Vector3d PositionToVirtual(const Eigen::Vector3d& p_wh) const noexcept;
  Eigen::Vector3d PositionToDevice(const Eigen::Vector3d& p_wv) const noexcept;
  /// Eq. 2.30: ^wv R_ev from the end-effector's ^wh R_eh.
  Eigen::Quaterniond ToolOrientation(const Eigen::Quaterniond& R_wh_eh) const noexcept;

  const KinematicsConfig& config() const noexcept { return c_; }

 private:
  KinematicsConfig c_;
  Eigen::Matrix3d R_;  ///< ^wv R_wh
};

/// A Device seen through a KinematicsMap: the loop reads and commands it in the scene's frame.
/// limits(): the inner device's, with velocities ×s and forces ÷s (the scene's units).
class MappedDevice final : public Device {
 public:
  /// Throws core::InputError when `inner` is null.
  MappedDevice(std::unique_ptr<Device> inner, const KinematicsConfig& c);
  const char* Name() const noexcept override { return inner_->Name(); }
  const DeviceLimits& limits() const noexcept override { return limits_; }
  void Read(core::ToolState& out) noexcept override;
  void Write(const DeviceCommand& cmd) noexcept override;

  Device& inner() noexcept { return *inner_; }
  const KinematicsMap& map() const noexcept { return map_; }

 private:
  std::unique_ptr<Device> inner_;
  KinematicsMap map_;
  DeviceLimits limits_;
  bool calibrated_ = false;
  core::ToolState raw_;
  DeviceCommand cmd_;
};

}  // namespace hvt::device
