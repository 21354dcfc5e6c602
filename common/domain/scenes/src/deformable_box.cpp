#include "hvt/scenes/deformable_box.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "config_fields_internal.hpp"
#include "hvt/core/error.hpp"
#include "hvt/scenes/stability.hpp"

namespace hvt::scenes {

template <class V>
void VisitFields(V& v, DeformableBoxConfig& c) {
  v.Num("size_m", c.size_m, 0.01, 2.0, "m");
  v.Int("nodes_per_side", c.nodes_per_side, 2, 64);
  v.Vec3("origin_W", c.origin_W, -10.0, 10.0, false);
  v.Num("node_mass_kg", c.node_mass_kg, 1e-5, 10.0, "kg");
  v.Num("node_damping_Nspm", c.node_damping_Nspm, 0.0, 1e3, "Ns/m");
  v.Num("anchor_k_Npm", c.anchor_k_Npm, 0.0, 1e5, "N/m");
  v.Num("spring_k_Npm", c.spring_k_Npm, 0.0, 1e5, "N/m");
  v.Bool("shear_springs", c.shear_springs);
  v.Num("avatar_radius_m", c.avatar_radius_m, 0.001, 0.2, "m");
  v.Num("k_vc_Npm", c.k_vc_Npm, 0.0, 1e5, "N/m");
  v.Int("substeps", c.substeps, 1, 20);
}

DeformableBoxConfig ParseDeformableBoxConfig(const nlohmann::json& j, const std::string& source) {
  return internal::ReadConfig<DeformableBoxConfig>(j, internal::SceneContext("box", source));
}
nlohmann::json ToJson(const DeformableBoxConfig& c) { return internal::WriteConfig(c); }

namespace {

std::shared_ptr<const DeformableBoxScene::Model> BuildModel(const DeformableBoxConfig& c) {
  auto m = std::make_shared<DeformableBoxScene::Model>();
  const int n = c.nodes_per_side;
  const double h = c.size_m / (n - 1);
  auto id = [n](int ix, int iy) { return iy * n + ix; };
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) {
      m->rest_W.push_back(c.origin_W +
                          Eigen::Vector3d(-0.5 * c.size_m + ix * h, -0.5 * c.size_m + iy * h, 0));
    }
  }
  auto add = [&](int a, int b) {
    m->springs.push_back({a, b, (m->rest_W[b] - m->rest_W[a]).norm()});
  };
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) {
      if (ix + 1 < n) add(id(ix, iy), id(ix + 1, iy));
      if (iy + 1 < n) add(id(ix, iy), id(ix, iy + 1));
      if (c.shear_springs && ix + 1 < n && iy + 1 < n) {
        add(id(ix, iy), id(ix + 1, iy + 1));
        add(id(ix + 1, iy), id(ix, iy + 1));
      }
    }
  }
  // Most nodes a sphere of radius R can touch at once: try centres on a node and on a cell.
  int most = 0;
  for (double off : {0.0, 0.5 * h}) {
    const Eigen::Vector3d centre = c.origin_W + Eigen::Vector3d(off, off, 0.0);
    int count = 0;
    for (const auto& p : m->rest_W) count += (p - centre).norm() < c.avatar_radius_m ? 1 : 0;
    most = std::max(most, count);
  }
  m->k_max_Npm = c.k_vc_Npm * std::max(most, 1);
  return m;
}

}  // namespace

DeformableBoxScene::DeformableBoxScene(const DeformableBoxConfig& config,
                                       const DeviceLimits& device, const std::string& source)
    : config_(config), device_(device) {
  ValidateDeviceLimits(device);
  const std::string ctx = internal::SceneContext("box", source);
  model_ = BuildModel(config);
  // Symplectic Euler on the stiffest node: ω_max² ≤ (k^u + k_vc + 4·Σ_j k_ij)/m (Gershgorin).
  const double neighbours = config.shear_springs ? 8.0 : 4.0;
  const double k_node =
      config.anchor_k_Npm + config.k_vc_Npm + 2.0 * neighbours * config.spring_k_Npm;
  const double h = device.period_s() / config.substeps;
  const double omega_h = std::sqrt(k_node / config.node_mass_kg) * h;
  if (omega_h >= 1.9 || config.node_damping_Nspm * h / config.node_mass_kg >= 1.0) {
    std::ostringstream os;
    os << "explicit Euler unstable: omega_max*dt = " << omega_h
       << " (must be < 1.9) with the stiffest node k = " << k_node << " N/m and dt = " << h
       << " s; raise node_mass_kg or substeps, or lower the spring stiffnesses";
    internal::FailField(ctx, "node_mass_kg", os.str());
  }
  CheckColgate(model_->k_max_Npm, "k_vc_Npm", 0.0, "node_damping_Nspm", device, ctx);
  const size_t n = model_->rest_W.size();
  r_.resize(n);
  v_.resize(n);
  f_.resize(n);
  Reset();
}

void DeformableBoxScene::Reset() noexcept {
  const size_t n = r_.size();
  for (size_t i = 0; i < n; ++i) {
    r_[i] = model_->rest_W[i];
    v_[i].setZero();
    f_[i].setZero();
  }
  energy_J_ = 0.0;
}

double DeformableBoxScene::MaxDisplacement() const noexcept {
  double worst = 0.0;
  for (size_t i = 0; i < r_.size(); ++i) {
    worst = std::max(worst, (r_[i] - model_->rest_W[i]).norm());
  }
  return worst;
}

void DeformableBoxScene::Update(const SceneInput& in, SceneOutput& out) noexcept {
  out = SceneOutput{};
  const Model& m = *model_;
  const size_t n = r_.size();
  const double dt = (in.dt_s > 0.0 ? in.dt_s : device_.period_s()) / config_.substeps;
  const double R = config_.avatar_radius_m;
  const Eigen::Vector3d c = in.self.p_W;
  Eigen::Vector3d f_tool = Eigen::Vector3d::Zero();
  double e_coupling = 0.0;
  uint32_t touched = 0;

  for (int step = 0; step < config_.substeps; ++step) {
    f_tool.setZero();
    e_coupling = 0.0;
    touched = 0;
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d d = r_[i] - c;
      const double dist = d.norm();
      Eigen::Vector3d fe = Eigen::Vector3d::Zero();
      if (dist < R) {
        const Eigen::Vector3d dir =
            dist > 1e-12 ? Eigen::Vector3d(d / dist) : Eigen::Vector3d(0, 0, -1);
        fe = config_.k_vc_Npm * (R - dist) * dir;  // f^e = k_vc·x (App. B.2)
        e_coupling += 0.5 * config_.k_vc_Npm * (R - dist) * (R - dist);
        ++touched;
      }
      f_tool -= fe;
      // eq. 2.6: external + f^u − d ṙ; springs added below.
      f_[i] = fe - config_.anchor_k_Npm * (r_[i] - m.rest_W[i]) - config_.node_damping_Nspm * v_[i];
    }
    for (const auto& s : m.springs) {
      const Eigen::Vector3d d = r_[s.j] - r_[s.i];
      const double len = d.norm();
      if (len < 1e-12) continue;
      const Eigen::Vector3d fij = config_.spring_k_Npm * (len - s.rest_m) / len * d;
      f_[s.i] += fij;
      f_[s.j] -= fij;
    }
    const double inv_m = 1.0 / config_.node_mass_kg;
    for (size_t i = 0; i < n; ++i) {
      v_[i] += dt * inv_m * f_[i];
      r_[i] += dt * v_[i];
    }
  }

  double e = e_coupling, deepest = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d u = r_[i] - m.rest_W[i];
    e += 0.5 * config_.anchor_k_Npm * u.squaredNorm() +
         0.5 * config_.node_mass_kg * v_[i].squaredNorm();
    deepest = std::max(deepest, u.norm());
  }
  for (const auto& s : m.springs) {
    const double ext = (r_[s.j] - r_[s.i]).norm() - s.rest_m;
    e += 0.5 * config_.spring_k_Npm * ext * ext;
  }
  energy_J_ = e;

  const double fn = f_tool.norm();
  if (fn > device_.max_force_N) f_tool *= device_.max_force_N / fn;
  out.causality = Causality::kImpedance;
  out.f_d_W = f_tool;
  out.state = touched;
  out.stored_energy_J = e;
  out.progress_m = deepest;
  out.indicator_force_N = f_tool.norm();
}

}  // namespace hvt::scenes
