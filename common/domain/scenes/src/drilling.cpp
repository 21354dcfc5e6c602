#include "hvt/scenes/drilling.hpp"

#include <algorithm>
#include <cmath>

#include "config_fields_internal.hpp"
#include "hvt/core/error.hpp"
#include "hvt/scenes/stability.hpp"

namespace hvt::scenes {

template <class V>
void VisitFields(V& v, DrillingConfig& c) {
  v.Num("lambda", c.lambda, 0.0, 1e-3, "m/(s N^2)");
  v.Num("f_min_N", c.f_min_N, 0.0, 1000.0, "N");
  v.Num("f_max_N", c.f_max_N, 0.0, 1000.0, "N");
  v.Num("end_depth_m", c.end_depth_m, 0.001, 0.5, "m");
  v.Num("end_window_m", c.end_window_m, 0.0, 0.05, "m");
  v.Num("time_limit_s", c.time_limit_s, 0.1, 3600.0, "s");
  v.Num("drill_start_depth_m", c.drill_start_depth_m, 0.0, 0.01, "m");
  v.Num("exit_depth_m", c.exit_depth_m, 0.0, 0.05, "m");
  v.Bool("stop_at_end_point", c.stop_at_end_point);
  v.Bool("visual_force_indicator", c.visual_force_indicator);
  v.Bool("motion_indicators", c.motion_indicators);
  v.Bool("end_position_warning", c.end_position_warning);
  v.Num("end_warning_distance_m", c.end_warning_distance_m, 0.0, 0.05, "m");
  v.Bool("acoustic_cue", c.acoustic_cue);
  v.Bool("haptic_enhancement", c.haptic_enhancement);
  v.Num("indicator_filter_Hz", c.indicator_filter_Hz, 0.1, 500.0, "Hz");
}

DrillingConfig ParseDrillingConfig(const nlohmann::json& j, const std::string& source) {
  const std::string ctx = internal::SceneContext("drilling", source);
  DrillingConfig c = internal::ReadConfig<DrillingConfig>(j, ctx);
  if (!(c.f_min_N < c.f_max_N)) {
    internal::FailField(ctx, "f_min_N", "must be below field 'f_max_N' (the correct band)");
  }
  if (!(c.end_window_m < c.end_depth_m)) {
    internal::FailField(ctx, "end_window_m", "must be below field 'end_depth_m'");
  }
  return c;
}

nlohmann::json ToJson(const DrillingConfig& c) { return internal::WriteConfig(c); }

DrillingScene::DrillingScene(const DrillingConfig& config, const DeviceLimits& device)
    : config_(config), device_(device) {
  ValidateDeviceLimits(device);
  // Admittance law: nothing is stiff, nothing is digitally damped; eq. 2.26 holds for Λ >= 0.
  CheckColgate(0.0, "lambda", 0.0, "lambda", device, internal::SceneContext("drilling", ""));
  Reset();
}

void DrillingScene::Reset() noexcept {
  state_ = kDrillFree;
  armed_ = true;
  drill_started_ = end_reached_ = overshoot_ = time_up_ = false;
  axis_W_ = Eigen::Vector3d::UnitZ();
  p0_W_.setZero();
  depth0_m_ = 0.0;
  v_filt_ = a_filt_ = 0.0;
  filt_init_ = false;
}

double DrillingScene::FeedVelocity(double thrust_N) const noexcept {
  const double s = thrust_N > 0.0 ? 1.0 : (thrust_N < 0.0 ? -1.0 : 0.0);
  return config_.lambda * thrust_N * thrust_N * s;  // eq. 2.23
}

void DrillingScene::Update(const SceneInput& in, SceneOutput& out) noexcept {
  const double dt = in.dt_s > 0.0 ? in.dt_s : device_.period_s();
  out = SceneOutput{};

  if (in.contact_valid && in.contact_fresh && !in.contact.in_contact) armed_ = true;

  // Collision: latch the entry frame (axis, device position, depth) once.
  if (state_ == kDrillFree && armed_ && in.contact_valid && in.contact_fresh &&
      in.contact.in_contact) {
    const double n = in.contact.axis_W.norm();
    axis_W_ = n > 1e-9 ? Eigen::Vector3d(in.contact.axis_W / n)
                       : Eigen::Vector3d(in.self.q_WT * Eigen::Vector3d::UnitZ());
    p0_W_ = in.self.p_W;
    depth0_m_ = in.contact.depth_m;
    state_ = kDrillContact;
    armed_ = false;
    out.events |= kEventCollision;
  }

  const bool in_contact = state_ != kDrillFree;
  const Eigen::Vector3d axis_W =
      in_contact ? axis_W_ : Eigen::Vector3d(in.self.q_WT * Eigen::Vector3d::UnitZ());
  const double thrust_N = in.self.f_meas_W.dot(axis_W);
  double depth_m = in_contact ? depth0_m_ + (in.self.p_W - p0_W_).dot(axis_W_) : 0.0;

  if (in_contact && depth_m < -config_.exit_depth_m) {
    state_ = kDrillFree;  // retracted out of the hole
    depth_m = 0.0;
  }

  const double end_lo = config_.end_depth_m - config_.end_window_m;
  const double end_hi = config_.end_depth_m + config_.end_window_m;
  if (state_ != kDrillFree) {
    if (!drill_started_ && depth_m >= config_.drill_start_depth_m) {
      drill_started_ = true;
      out.events |= kEventDrillStart;
    }
    if (!end_reached_ && depth_m >= end_lo) {
      end_reached_ = true;
      out.events |= kEventEndPoint;
    }
    if (!overshoot_ && depth_m > end_hi) {
      overshoot_ = true;
      out.events |= kEventOvershoot;
    }
    if (overshoot_ && depth_m > end_hi) {
      state_ = kDrillOvershoot;
    } else if (depth_m >= end_lo) {
      state_ = kDrillEndPoint;
    } else if (depth_m >= config_.drill_start_depth_m) {
      state_ = kDrillDrilling;
    } else {
      state_ = kDrillContact;
    }
  }
  if (!time_up_ && in.t_s >= config_.time_limit_s) {
    time_up_ = true;
    out.events |= kEventTimeLimit;
  }

  const bool in_band = thrust_N >= config_.f_min_N && thrust_N <= config_.f_max_N;
  if (state_ == kDrillFree) {
    out.causality = Causality::kImpedance;  // free space: no force
  } else {
    double v = FeedVelocity(thrust_N);
    if (config_.haptic_enhancement && !in_band) v = 0.0;  // eq. 4.1
    if (config_.stop_at_end_point && depth_m >= end_lo && v > 0.0) v = 0.0;
    v = std::clamp(v, -device_.max_velocity_mps, device_.max_velocity_mps);
    out.causality = Causality::kAdmittance;
    out.v_d_W = v * axis_W_;  // eq. 2.32: velocity fixing, only along the axis
    out.lock_rotation = true;
  }
  out.state = state_;
  out.progress_m = depth_m;

  // Indicators for viewers (thesis §2.4.2, §4.1.1).
  out.indicator_force_N = thrust_N;
  if (state_ != kDrillFree) {
    const ForceIndicator fi = thrust_N < config_.f_min_N   ? ForceIndicator::kTooSmall
                              : thrust_N > config_.f_max_N ? ForceIndicator::kTooLarge
                                                           : ForceIndicator::kCorrect;
    if (config_.visual_force_indicator) out.force_indicator = fi;
    if (config_.acoustic_cue) {
      out.cue = fi == ForceIndicator::kTooSmall   ? AcousticCue::kTooSmall
                : fi == ForceIndicator::kTooLarge ? AcousticCue::kExcessive
                                                  : AcousticCue::kDrilling;
    }
    if (config_.end_position_warning) {
      out.end_position_warning = depth_m >= config_.end_depth_m - config_.end_warning_distance_m;
    }
  }
  const double v_axis = in.self.v_W.dot(axis_W);
  const double alpha = 1.0 - std::exp(-2.0 * M_PI * config_.indicator_filter_Hz * dt);
  if (!filt_init_) {
    v_filt_ = v_axis;
    a_filt_ = 0.0;
    filt_init_ = true;
  } else {
    const double v_prev = v_filt_;
    v_filt_ += alpha * (v_axis - v_filt_);
    a_filt_ += alpha * ((v_filt_ - v_prev) / dt - a_filt_);
  }
  if (config_.motion_indicators) {
    out.indicator_velocity_mps = v_filt_;
    out.indicator_acceleration_mps2 = a_filt_;
  }
}

}  // namespace hvt::scenes
