#include "hvt/device/kinematics.hpp"

#include <cmath>
#include <fstream>

#include "hvt/core/error.hpp"
#include "hvt/core/input_file.hpp"

namespace hvt::device {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Eigen::Vector3d Vector3(const nlohmann::json& v, const std::string& where) {
  if (!v.is_array() || v.size() != 3) {
    throw core::InputError(where + ": expected an array of 3 numbers");
  }
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>())) {
      throw core::InputError(where + ": element " + std::to_string(i) + " is not a finite number");
    }
    out[i] = v[i].get<double>();
  }
  return out;
}

}  // namespace

bool KinematicsConfig::identity() const noexcept {
  return R_wv_wh.angularDistance(Eigen::Quaterniond::Identity()) < 1e-12 && t_wv.isZero() &&
         scale == 1.0 && !calibrate_tool &&
         R_eh_ev.angularDistance(Eigen::Quaterniond::Identity()) < 1e-12;
}

Eigen::Quaterniond RotationFromRpyDeg(double roll, double pitch, double yaw) noexcept {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw * kDeg, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch * kDeg, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll * kDeg, Eigen::Vector3d::UnitX()))
      .normalized();
}

KinematicsConfig ParseKinematicsConfig(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw core::InputError(source + ": expected a JSON object");
  KinematicsConfig c;
  bool tool = false;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const std::string where = source + ": field '" + k + "'";
    if (k == "mount_rpy_deg") {
      const Eigen::Vector3d r = Vector3(it.value(), where);
      c.R_wv_wh = RotationFromRpyDeg(r.x(), r.y(), r.z());
    } else if (k == "offset_m") {
      c.t_wv = Vector3(it.value(), where);
      if (c.t_wv.cwiseAbs().maxCoeff() > 10.0) throw core::InputError(where + ": |x| <= 10 m");
    } else if (k == "scale") {
      if (!it.value().is_number()) throw core::InputError(where + ": expected a number");
      c.scale = it.value().get<double>();
      if (!(c.scale >= 0.01 && c.scale <= 100.0)) {
        throw core::InputError(where + ": must be in [0.01, 100]");
      }
    } else if (k == "tool_rpy_deg" || k == "calibrate_tool_rpy_deg") {
      if (tool) {
        throw core::InputError(
            source + ": give either 'tool_rpy_deg' or 'calibrate_tool_rpy_deg', not both");
      }
      tool = true;
      const Eigen::Vector3d r = Vector3(it.value(), where);
      if (k == "tool_rpy_deg") {
        c.R_eh_ev = RotationFromRpyDeg(r.x(), r.y(), r.z());
      } else {
        c.calibrate_tool = true;
        c.initial_R_wv_ev = RotationFromRpyDeg(r.x(), r.y(), r.z());
      }
    } else {
      throw core::InputError(source + ": unknown key '" + k +
                             "'; accepted: mount_rpy_deg, offset_m, scale, tool_rpy_deg, "
                             "calibrate_tool_rpy_deg");
    }
  }
  return c;
}

KinematicsConfig LoadKinematicsFile(const std::string& path) {
  const std::string text = core::ReadTextFile(path, "--kinematics");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError("--kinematics " + path +
                           ": not JSON: " + core::Printable(e.what(), 200));
  }
  return ParseKinematicsConfig(j, path);
}

KinematicsMap::KinematicsMap(const KinematicsConfig& c) : c_(c) {
  if (!(c.scale >= 0.01 && c.scale <= 100.0)) {
    throw core::InputError("kinematics: scale must be in [0.01, 100]");
  }
  if (!c.t_wv.allFinite()) throw core::InputError("kinematics: offset must be finite");
  c_.R_wv_wh.normalize();
  c_.R_eh_ev.normalize();
  c_.initial_R_wv_ev.normalize();
  R_ = c_.R_wv_wh.toRotationMatrix();
}

void KinematicsMap::CalibrateTool(const Eigen::Quaterniond& R_wh_eh,
                                  const Eigen::Quaterniond& R_wv_ev) noexcept {
  // Eq. 2.28: ^ev R_eh = ^ev R_wv · ^wv R_wh · ^wh R_eh, with ^ev R_wv = (^wv R_ev)ᵀ.
  const Eigen::Quaterniond R_ev_eh = R_wv_ev.conjugate() * c_.R_wv_wh * R_wh_eh;
  c_.R_eh_ev = R_ev_eh.conjugate().normalized();
}

Eigen::Vector3d KinematicsMap::PositionToVirtual(const Eigen::Vector3d& p_wh) const noexcept {
  return c_.t_wv + c_.scale * (R_ * p_wh);
}

Eigen::Vector3d KinematicsMap::PositionToDevice(const Eigen::Vector3d& p_wv) const noexcept {
  return R_.transpose() * (p_wv - c_.t_wv) / c_.scale;
}

Eigen::Quaterniond KinematicsMap::ToolOrientation(
    const Eigen::Quaterniond& R_wh_eh) const noexcept {
  return (c_.R_wv_wh * R_wh_eh * c_.R_eh_ev).normalized();  // eq. 2.30
}

void KinematicsMap::ToVirtual(const core::ToolState& d, core::ToolState& v) const noexcept {
  const double s = c_.scale;
  v.p_W = PositionToVirtual(d.p_W);
  v.q_WT = ToolOrientation(d.q_WT);
  v.v_W = s * (R_ * d.v_W);
  v.w_W = R_ * d.w_W;
  v.f_meas_W = (R_ * d.f_meas_W) / s;  // f·v is the same in both frames
  v.tau_meas_W = R_ * d.tau_meas_W;
}

void KinematicsMap::ToDevice(const DeviceCommand& v, DeviceCommand& d) const noexcept {
  const double s = c_.scale;
  const Eigen::Matrix3d Rt = R_.transpose();
  d = v;
  d.x_d_W = PositionToDevice(v.x_d_W);
  d.v_d_W = Rt * v.v_d_W / s;
  d.f_render_W = s * (Rt * v.f_render_W);
  d.shown.task_axis_W = Rt * v.shown.task_axis_W;
  d.shown.avatar_p_W = PositionToDevice(v.shown.avatar_p_W);
  d.shown.peer_force_W = s * (Rt * v.shown.peer_force_W);
}

MappedDevice::MappedDevice(std::unique_ptr<Device> inner, const KinematicsConfig& c)
    : inner_(std::move(inner)), map_(c) {
  if (!inner_) throw core::InputError("MappedDevice: no device to map");
  // The display's figures in the scene's units: v ×s, f ÷s, so impedances (b_md, mass) ÷s².
  // A rotated box's axis-aligned bound grows by up to √3.
  const double s = c.scale;
  const bool rotated = c.R_wv_wh.angularDistance(Eigen::Quaterniond::Identity()) > 1e-12;
  limits_ = inner_->limits();
  limits_.max_velocity_mps *= s;
  limits_.max_force_N /= s;
  limits_.b_md_Nspm /= s * s;
  limits_.moving_mass_kg /= s * s;
  limits_.workspace_half_m = s * limits_.workspace_half_m * (rotated ? std::sqrt(3.0) : 1.0) +
                             c.t_wv.cwiseAbs().maxCoeff();
}

void MappedDevice::Read(core::ToolState& out) noexcept {
  inner_->Read(raw_);
  if (!calibrated_) {
    calibrated_ = true;
    if (map_.config().calibrate_tool) {
      map_.CalibrateTool(raw_.q_WT, map_.config().initial_R_wv_ev);  // eq. 2.29, once
    }
  }
  map_.ToVirtual(raw_, out);
}

void MappedDevice::Write(const DeviceCommand& cmd) noexcept {
  map_.ToDevice(cmd, cmd_);
  inner_->Write(cmd_);
}

}  // namespace hvt::device
