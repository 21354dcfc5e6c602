#include "hvt/scenes/push_button.hpp"

#include <algorithm>
#include <limits>

#include "config_fields_internal.hpp"
#include "hvt/scenes/stability.hpp"

namespace hvt::scenes {

template <class V>
void VisitFields(V& v, PushButtonConfig& c) {
  v.Int("button", c.button, 1, 3);
  v.Vec3("push_dir_W", c.push_dir_W, -1.0, 1.0, true);
  v.Vec3("origin_W", c.origin_W, -10.0, 10.0, false);
  v.Num("free_travel_m", c.free_travel_m, 0.0, 1.0, "m");
  v.Num("layer1_end_m", c.layer1_end_m, 0.0, 1.0, "m");
  v.Num("wall_m", c.wall_m, 0.0, 1.0, "m");
  v.Num("k_soft_Npm", c.k_soft_Npm, 0.0, 1e6, "N/m");
  v.Num("d_soft_Nspm", c.d_soft_Nspm, 0.0, 1e5, "Ns/m");
  v.Num("k_hard_Npm", c.k_hard_Npm, 0.0, 1e6, "N/m");
  v.Num("d_hard_Nspm", c.d_hard_Nspm, 0.0, 1e5, "Ns/m");
  v.Num("k_single_Npm", c.k_single_Npm, 0.0, 1e6, "N/m");
  v.Num("d_single_Nspm", c.d_single_Nspm, 0.0, 1e5, "Ns/m");
  v.Num("k_wall_Npm", c.k_wall_Npm, 0.0, 1e7, "N/m");
  v.Num("d_wall_Nspm", c.d_wall_Nspm, 0.0, 1e5, "Ns/m");
}

PushButtonConfig ParsePushButtonConfig(const nlohmann::json& j, const std::string& source) {
  const std::string ctx = internal::SceneContext("buttons", source);
  PushButtonConfig c = internal::ReadConfig<PushButtonConfig>(j, ctx);
  if (!(c.free_travel_m < c.layer1_end_m)) {
    internal::FailField(ctx, "layer1_end_m", "must be above field 'free_travel_m'");
  }
  if (!(c.layer1_end_m < c.wall_m)) {
    internal::FailField(ctx, "wall_m", "must be above field 'layer1_end_m'");
  }
  return c;
}

nlohmann::json ToJson(const PushButtonConfig& c) { return internal::WriteConfig(c); }

PushButtonScene::PushButtonScene(const PushButtonConfig& config, const DeviceLimits& device,
                                 const std::string& source)
    : config_(config), device_(device) {
  ValidateDeviceLimits(device);
  const std::string ctx = internal::SceneContext("buttons", source);
  const auto& c = config_;
  const double wall_end = std::numeric_limits<double>::infinity();
  if (c.button == 3) {
    layers_[0] = {c.free_travel_m, c.wall_m, c.k_single_Npm, c.d_single_Nspm, 1};
    layers_[1] = {c.wall_m, wall_end, c.k_wall_Npm, c.d_wall_Nspm, 3};
    n_layers_ = 2;
  } else {
    const bool soft_first = c.button == 1;
    const double k1 = soft_first ? c.k_soft_Npm : c.k_hard_Npm;
    const double d1 = soft_first ? c.d_soft_Nspm : c.d_hard_Nspm;
    const double k2 = soft_first ? c.k_hard_Npm : c.k_soft_Npm;
    const double d2 = soft_first ? c.d_hard_Nspm : c.d_soft_Nspm;
    layers_[0] = {c.free_travel_m, c.layer1_end_m, k1, d1, 1};
    layers_[1] = {c.layer1_end_m, c.wall_m, k2, d2, 2};
    layers_[2] = {c.wall_m, wall_end, c.k_wall_Npm, c.d_wall_Nspm, 3};
    n_layers_ = 3;
  }
  // The wall is the stiffest, most damped layer unless a config makes a layer stiffer.
  double k_max = 0.0, d_max = 0.0;
  const char* k_field = "k_wall_Npm";
  const char* d_field = "d_wall_Nspm";
  for (int i = 0; i < n_layers_; ++i) {
    k_max = std::max(k_max, layers_[i].k);
    d_max = std::max(d_max, layers_[i].d);
  }
  if (k_max > c.k_wall_Npm) k_field = c.button == 3 ? "k_single_Npm" : "k_soft_Npm/k_hard_Npm";
  if (d_max > c.d_wall_Nspm) d_field = c.button == 3 ? "d_single_Nspm" : "d_soft_Nspm/d_hard_Nspm";
  CheckColgate(k_max, k_field, d_max, d_field, device, ctx);
  Reset();
}

void PushButtonScene::Reset() noexcept { last_layer_ = 0; }

double PushButtonScene::Force(double x, double xdot, uint32_t* layer,
                              double* energy_J) const noexcept {
  double f_static = 0.0;  // full-travel force of the layers already through (blocked)
  double energy = 0.0;
  uint32_t index = 0;
  double f = 0.0;
  for (int i = 0; i < n_layers_; ++i) {
    const Layer& L = layers_[i];
    if (x <= L.start_m) break;
    const double f_max = device_.max_force_N;
    if (x <= L.end_m || i == n_layers_ - 1) {
      const double dx = x - L.start_m;
      f = f_static + L.k * dx + L.d * xdot;
      energy += SaturatedSpringEnergy(L.k, dx, f_max, f_static);
      index = L.index;
      break;
    }
    const double full = L.end_m - L.start_m;  // layer i is through: blocked at full travel
    energy += SaturatedSpringEnergy(L.k, full, f_max, f_static);
    f_static += L.k * full;
  }
  if (layer != nullptr) *layer = index;
  if (energy_J != nullptr) *energy_J = energy;
  return std::max(0.0, f);  // a massless button can only push
}

void PushButtonScene::Update(const SceneInput& in, SceneOutput& out) noexcept {
  out = SceneOutput{};
  const Eigen::Vector3d& n = config_.push_dir_W;
  const double x = (in.self.p_W - config_.origin_W).dot(n);
  const double xdot = in.self.v_W.dot(n);
  uint32_t layer = 0;
  double energy = 0.0;
  double f = Force(x, xdot, &layer, &energy);
  f = std::min(f, device_.max_force_N);
  out.causality = Causality::kImpedance;
  out.f_d_W = -f * n;  // opposes the push
  out.state = layer;
  if (layer != last_layer_) out.events |= kEventLayerChange;
  last_layer_ = layer;
  out.stored_energy_J = energy;
  out.progress_m = x;
  out.indicator_force_N = f;
}

}  // namespace hvt::scenes
