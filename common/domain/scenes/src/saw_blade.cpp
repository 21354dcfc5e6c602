#include "hvt/scenes/saw_blade.hpp"

#include <algorithm>
#include <cmath>

#include "config_fields_internal.hpp"
#include "hvt/core/error.hpp"
#include "hvt/scenes/stability.hpp"

namespace hvt::scenes {

template <class V>
void VisitFields(V& v, SawBladeConfig& c) {
  v.Num("length_m", c.length_m, 0.001, 2.0, "m");
  v.Num("width_m", c.width_m, 0.001, 1.0, "m");
  v.Num("thickness_m", c.thickness_m, 1e-5, 0.1, "m");
  v.Int("elements_length", c.elements_length, 1, 400);
  v.Int("elements_width", c.elements_width, 1, 40);
  v.Num("E_Pa", c.E_Pa, 1e6, 1e13, "Pa");
  v.Num("nu", c.nu, 0.0, 0.49, "");
  v.Int("tip_node_iy", c.tip_node_iy, 0, 40);
  v.Vec3("length_axis_T", c.length_axis_T, -1.0, 1.0, true);
  v.Vec3("width_axis_T", c.width_axis_T, -1.0, 1.0, true);
  v.Num("k_c_Npm", c.k_c_Npm, 0.0, 1e7, "N/m");
  v.Num("b_c_Nspm", c.b_c_Nspm, 0.0, 1e5, "Ns/m");
  v.Vec3("object_point_W", c.object_point_W, -10.0, 10.0, false);
  v.Vec3("object_normal_W", c.object_normal_W, -1.0, 1.0, true);
  v.Bool("use_contact_info", c.use_contact_info);
}

SawBladeConfig ParseSawBladeConfig(const nlohmann::json& j, const std::string& source) {
  const std::string ctx = internal::SceneContext("saw", source);
  SawBladeConfig c = internal::ReadConfig<SawBladeConfig>(j, ctx);
  if (c.tip_node_iy > c.elements_width) {
    internal::FailField(
        ctx, "tip_node_iy",
        "must be <= field 'elements_width' (" + std::to_string(c.elements_width) + ")");
  }
  if (std::abs(c.length_axis_T.dot(c.width_axis_T)) > 1e-6) {
    internal::FailField(ctx, "width_axis_T", "must be perpendicular to field 'length_axis_T'");
  }
  return c;
}
nlohmann::json ToJson(const SawBladeConfig& c) { return internal::WriteConfig(c); }

std::shared_ptr<const SawBladeModel> BuildSawBladeModel(const SawBladeConfig& c) {
  auto m = std::make_shared<SawBladeModel>();
  const int nx = c.elements_length, ny = c.elements_width;
  fem::QuadMesh mesh = fem::MakeRectangleMesh(c.length_m, c.width_m, nx, ny);
  std::vector<int> fixed;
  for (int iy = 0; iy <= ny; ++iy) {  // clamped root: u_x = u_y = 0 at x = 0
    const int node = fem::RectangleNode(0, iy, ny);
    fixed.push_back(2 * node);
    fixed.push_back(2 * node + 1);
  }
  m->fem = std::make_unique<fem::FemModel>(
      std::move(mesh), fem::PlaneStressMaterial{c.E_Pa, c.nu, c.thickness_m}, std::move(fixed));
  m->tip_node = fem::RectangleNode(nx, std::min(c.tip_node_iy, ny), ny);
  const int n = m->fem->num_dofs();
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n), u(n), s(m->fem->num_free_dofs());
  for (int k = 0; k < 2; ++k) {  // tip compliance: unit loads at the tip node
    f.setZero();
    f[2 * m->tip_node + k] = 1.0;
    m->fem->Solve(f, u, s);
    m->tip_compliance(0, k) = u[2 * m->tip_node];
    m->tip_compliance(1, k) = u[2 * m->tip_node + 1];
  }
  return m;
}

SawBladeScene::SawBladeScene(const SawBladeConfig& config, const DeviceLimits& device,
                             const std::string& source, std::shared_ptr<const SawBladeModel> model)
    : config_(config), device_(device), model_(std::move(model)) {
  ValidateDeviceLimits(device);
  CheckColgate(config.k_c_Npm, "k_c_Npm", config.b_c_Nspm, "b_c_Nspm", device,
               internal::SceneContext("saw", source));
  if (!model_) model_ = BuildSawBladeModel(config_);
  const int n = model_->fem->num_dofs();
  f_ = Eigen::VectorXd::Zero(n);
  u_ = Eigen::VectorXd::Zero(n);
  scratch_ = Eigen::VectorXd::Zero(model_->fem->num_free_dofs());
  const Eigen::Vector2d tip = model_->fem->mesh().nodes[static_cast<size_t>(model_->tip_node)];
  tip_T_ = tip.x() * config_.length_axis_T + tip.y() * config_.width_axis_T;
  Reset();
}

void SawBladeScene::Reset() noexcept {
  f_.setZero();
  u_.setZero();
  in_contact_ = false;
}

Eigen::Vector2d SawBladeScene::tip_deflection() const noexcept {
  return Eigen::Vector2d(u_[2 * model_->tip_node], u_[2 * model_->tip_node + 1]);
}

void SawBladeScene::Update(const SceneInput& in, SceneOutput& out) noexcept {
  out = SceneOutput{};
  const Eigen::Matrix3d R = in.self.q_WT.toRotationMatrix();
  const Eigen::Vector3d arm_W = R * tip_T_;
  const Eigen::Vector3d tip_W = in.self.p_W + arm_W;  // undeformed tip
  Eigen::Vector3d p0 = config_.object_point_W, n = config_.object_normal_W;
  bool have_object = true;
  if (config_.use_contact_info) {
    have_object = in.contact_valid && in.contact.in_contact;
    p0 = in.contact.entry_point_W;
    const double nn = in.contact.normal_W.norm();
    n = nn > 1e-9 ? Eigen::Vector3d(in.contact.normal_W / nn) : Eigen::Vector3d::UnitZ();
  }
  const double x0 = have_object ? -(tip_W - p0).dot(n) : 0.0;  // undeformed penetration

  double f_n = 0.0;
  if (x0 > 0.0) {
    const Eigen::Vector3d n_T = R.transpose() * n;
    const Eigen::Vector2d n_b(n_T.dot(config_.length_axis_T), n_T.dot(config_.width_axis_T));
    const double c_nn = n_b.dot(model_->tip_compliance * n_b);
    const Eigen::Vector3d v_tip = in.self.v_W + in.self.w_W.cross(arm_W);
    const double v_pen = -v_tip.dot(n);
    const double b = v_pen > 0.0 ? config_.b_c_Nspm : 0.0;
    f_n = std::max(0.0, (config_.k_c_Npm * x0 + b * v_pen) / (1.0 + config_.k_c_Npm * c_nn));
    f_n = std::min(f_n, device_.max_force_N);
    // A contact from vr_server fades while vr_server is lost (the fixed object does not).
    if (config_.use_contact_info) f_n *= std::clamp(in.contact_gain, 0.0, 1.0);
  }
  const Eigen::Vector3d f_W = f_n * n;  // object on the tip, outward

  // In-plane load on the tip node, blade coordinates; full solve u = K_g⁻¹ f every tick.
  const Eigen::Vector3d f_T = R.transpose() * f_W;
  const int t = model_->tip_node;
  f_[2 * t] = f_T.dot(config_.length_axis_T);
  f_[2 * t + 1] = f_T.dot(config_.width_axis_T);
  model_->fem->Solve(f_, u_, scratch_);
  const Eigen::Vector3d defl_T =
      u_[2 * t] * config_.length_axis_T + u_[2 * t + 1] * config_.width_axis_T;

  out.causality = Causality::kImpedance;
  out.f_d_W = f_W;  // transmitted through the blade to the handle
  out.deflection_W = R * defl_T;
  const double x_eff = std::max(0.0, x0 - (R * defl_T).dot(n));  // deformed tip penetration
  out.stored_energy_J = 0.5 * (f_[2 * t] * u_[2 * t] + f_[2 * t + 1] * u_[2 * t + 1]) +
                        0.5 * config_.k_c_Npm * x_eff * x_eff;
  out.progress_m = x0;
  out.indicator_force_N = f_n;
  out.state = f_n > 0.0 ? 1u : 0u;
  if (f_n > 0.0 && !in_contact_) out.events |= kEventCollision;
  in_contact_ = f_n > 0.0;
}

}  // namespace hvt::scenes
