#include "hvt/scenes/wall.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "config_fields_internal.hpp"
#include "hvt/scenes/stability.hpp"

namespace hvt::scenes {

template <class V>
void VisitFields(V& v, WallConfig& c) {
  v.Num("k_s_Npm", c.k_s_Npm, 0.0, 1e7, "N/m");
  v.Num("b_s_Nspm", c.b_s_Nspm, 0.0, 1e5, "Ns/m");
  v.Num("avatar_radius_m", c.avatar_radius_m, 0.0, 0.2, "m");
  v.Vec3("origin_W", c.origin_W, -10.0, 10.0, false);
  v.Vec3("up_W", c.up_W, -1.0, 1.0, true);
  v.Vec3("run_W", c.run_W, -1.0, 1.0, true);
  v.List("step_heights_m", c.step_heights_m, -1.0, 1.0, 1, WallScene::kMaxSteps, "m");
  v.Num("step_depth_m", c.step_depth_m, 0.001, 2.0, "m");
}

WallConfig ParseWallConfig(const nlohmann::json& j, const std::string& source) {
  const std::string ctx = internal::SceneContext("wall", source);
  WallConfig c = internal::ReadConfig<WallConfig>(j, ctx);
  if (std::abs(c.up_W.dot(c.run_W)) > 1e-6) {
    internal::FailField(ctx, "run_W", "must be perpendicular to field 'up_W'");
  }
  return c;
}
nlohmann::json ToJson(const WallConfig& c) { return internal::WriteConfig(c); }

WallScene::WallScene(const WallConfig& config, const DeviceLimits& device,
                     const std::string& source)
    : config_(config), device_(device) {
  ValidateDeviceLimits(device);
  CheckColgate(config.k_s_Npm, "k_s_Npm", config.b_s_Nspm, "b_s_Nspm", device,
               internal::SceneContext("wall", source));
  n_steps_ = static_cast<int>(std::min<size_t>(config.step_heights_m.size(), kMaxSteps));
  for (int i = 0; i < n_steps_; ++i) heights_[i] = config.step_heights_m[static_cast<size_t>(i)];
  Reset();
}

void WallScene::Reset() noexcept {
  in_contact_ = false;
  n_s_ = 0.0;
  n_h_ = 1.0;
}

void WallScene::Update(const SceneInput& in, SceneOutput& out) noexcept {
  out = SceneOutput{};
  const Eigen::Vector3d rel = in.self.p_W - config_.origin_W;
  const double s = rel.dot(config_.run_W);
  const double h = rel.dot(config_.up_W);
  const double R = config_.avatar_radius_m;
  const double w = config_.step_depth_m;
  const double inf = std::numeric_limits<double>::infinity();

  // Closest solid point over the step rectangles [s_lo, s_hi] × (−∞, H_i].
  double best_d2 = inf, cs = 0.0, ch = 0.0;
  int best_i = -1, inside_i = -1;
  for (int i = 0; i < n_steps_; ++i) {
    const double s_lo = i == 0 ? -inf : i * w;
    const double s_hi = i == n_steps_ - 1 ? inf : (i + 1) * w;
    const double px = std::clamp(s, s_lo, s_hi);
    const double py = std::min(h, heights_[i]);
    const double d2 = (s - px) * (s - px) + (h - py) * (h - py);
    if (d2 == 0.0 && inside_i < 0) inside_i = i;
    if (d2 < best_d2) {
      best_d2 = d2;
      cs = px;
      ch = py;
      best_i = i;
    }
  }

  double pen = 0.0;
  if (inside_i >= 0) {
    // Centre inside a step: keep the previous normal (no pop-through).
    const int i = inside_i;
    const double s_lo = i == 0 ? -inf : i * w;
    const double s_hi = i == n_steps_ - 1 ? inf : (i + 1) * w;
    if (!in_contact_ || n_h_ > 0.5) {
      n_s_ = 0.0;
      n_h_ = 1.0;
      pen = R + (heights_[i] - h);
    } else if (n_s_ < 0.0) {
      pen = R + (s - s_lo);
    } else {
      pen = R + (s_hi - s);
    }
    best_i = i;
  } else if (best_d2 < R * R) {
    const double d = std::sqrt(best_d2);
    n_s_ = (s - cs) / d;
    n_h_ = (h - ch) / d;
    pen = R - d;
  }

  out.causality = Causality::kImpedance;
  if (pen > 0.0) {
    const Eigen::Vector3d n_W = n_s_ * config_.run_W + n_h_ * config_.up_W;
    const double v_pen = -in.self.v_W.dot(n_W);             // > 0 while entering
    const double b = v_pen > 0.0 ? config_.b_s_Nspm : 0.0;  // b_s = 0 while leaving (B.3)
    const double f = std::min(config_.k_s_Npm * pen + b * v_pen, device_.max_force_N);  // eq. B.1
    out.f_d_W = f * n_W;
    out.state = 1u + static_cast<uint32_t>(best_i);
    out.stored_energy_J = SaturatedSpringEnergy(config_.k_s_Npm, pen, device_.max_force_N);
    out.progress_m = pen;
    out.indicator_force_N = f;
    if (!in_contact_) out.events |= kEventCollision;
    in_contact_ = true;
  } else {
    in_contact_ = false;
  }
}

}  // namespace hvt::scenes
