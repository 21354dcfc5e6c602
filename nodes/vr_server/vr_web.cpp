#include "vr_web.hpp"

#include <meshoptimizer.h>
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "hvt/core/clock.hpp"
#include "hvt/scenes/factory.hpp"
#include "hvt/training/strategy.hpp"
#include "hvt/web/frames.hpp"
#include "hvt/web/json.hpp"

extern const char kVrViewHtml[];

namespace hvt::vr {
namespace {

using nlohmann::json;

using web::RoleName;

// A mesh as flat arrays (positions in metres to 0.1 mm, 0-based indices).
json MeshJson(const collision::TriangleMesh& m) {
  std::vector<double> p;
  p.reserve(m.vertices_m.size() * 3);
  for (const auto& v : m.vertices_m) {
    for (int k = 0; k < 3; ++k) p.push_back(std::round(v[k] * 1e5) / 1e5);
  }
  std::vector<int> t;
  t.reserve(m.triangles.size() * 3);
  for (const auto& f : m.triangles) {
    for (int k = 0; k < 3; ++k) t.push_back(f[k]);
  }
  return {{"positions", p}, {"indices", t}};
}

}  // namespace

collision::TriangleMesh DisplayMesh(const collision::TriangleMesh& m, std::size_t max_triangles) {
  if (max_triangles == 0 || m.triangles.size() <= max_triangles || m.vertices_m.empty()) return m;
  // meshoptimizer works on float positions relative to the mesh (so the error is relative).
  const Eigen::AlignedBox3d box = m.Bounds();
  const Eigen::Vector3d o = box.min();
  std::vector<float> pos;
  pos.reserve(m.vertices_m.size() * 3);
  for (const auto& v : m.vertices_m) {
    for (int k = 0; k < 3; ++k) pos.push_back(static_cast<float>(v[k] - o[k]));
  }
  std::vector<unsigned> idx;
  idx.reserve(m.triangles.size() * 3);
  for (const auto& f : m.triangles) {
    for (int k = 0; k < 3; ++k) idx.push_back(static_cast<unsigned>(f[k]));
  }
  // Weld (an STL has three vertices of its own per triangle).
  std::vector<unsigned> remap(m.vertices_m.size());
  const std::size_t n = meshopt_generateVertexRemap(
      remap.data(), idx.data(), idx.size(), pos.data(), m.vertices_m.size(), 3 * sizeof(float));
  std::vector<float> welded(n * 3);
  meshopt_remapIndexBuffer(idx.data(), idx.data(), idx.size(), remap.data());
  meshopt_remapVertexBuffer(welded.data(), pos.data(), m.vertices_m.size(), 3 * sizeof(float),
                            remap.data());
  const std::size_t target = max_triangles * 3;
  std::vector<unsigned> out(idx.size());
  float error = 0.0f;
  std::size_t count = meshopt_simplify(out.data(), idx.data(), idx.size(), welded.data(), n,
                                       3 * sizeof(float), target, 0.05f, 0, &error);
  if (count > target) {
    count = meshopt_simplifySloppy(out.data(), idx.data(), idx.size(), welded.data(), n,
                                   3 * sizeof(float), target, 0.05f, &error);
  }
  out.resize(count);
  std::vector<float> kept(n * 3);
  const std::size_t used = meshopt_optimizeVertexFetch(kept.data(), out.data(), out.size(),
                                                       welded.data(), n, 3 * sizeof(float));
  collision::TriangleMesh r;
  r.vertices_m.reserve(used);
  for (std::size_t i = 0; i < used; ++i) {
    r.vertices_m.emplace_back(kept[3 * i] + o.x(), kept[3 * i + 1] + o.y(),
                              kept[3 * i + 2] + o.z());
  }
  r.triangles.reserve(count / 3);
  for (std::size_t i = 0; i + 2 < count; i += 3) {
    r.triangles.emplace_back(static_cast<int>(out[i]), static_cast<int>(out[i + 1]),
                             static_cast<int>(out[i + 2]));
  }
  return r;
}

VrWeb::VrWeb(const ViewConfig& c, const VrServer& server, web::Server& http)
    : c_(c), server_(server) {
  const scenes::SceneTraits t = scenes::TraitsOf(c_.scene);
  band_min_ = t.band_min_N;
  band_max_ = t.band_max_N;
  realtime_minus_monotonic_ns_ = web::RealtimeMinusMonotonicNs();
  meshes_ = MeshesJson();
  http.Asset("/", "text/html; charset=utf-8", kVrViewHtml);
  http.Directory("/js/three/", "/usr/share/javascript/three");
  http.Get("/api/meshes", [this](const web::Request&) { return web::Response::Json(meshes_); });
  poses_ = &http.WebSocket("/ws", 8);  // a view wants the newest pose, not a backlog
}

VrWeb::~VrWeb() { Stop(); }

std::string VrWeb::MeshesJson() const {
  const collision::CollisionWorld& w = server_.world();
  json objects = json::array();
  for (std::size_t i = 0; i < w.NumObjects(); ++i) {
    const auto& o = w.Object(i);
    const Eigen::Matrix4d X = o.X_WO.matrix();
    std::vector<double> m(X.data(), X.data() + 16);  // column-major, as three.js fromArray
    json j = MeshJson(DisplayMesh(w.ObjectMesh(i), c_.max_view_triangles));
    j["name"] = o.name;
    j["full_triangles"] = w.ObjectMesh(i).triangles.size();
    j["X_WO"] = m;
    objects.push_back(j);
  }
  json tool = MeshJson(DisplayMesh(w.ToolMesh(), c_.max_view_tool_triangles));
  tool["full_triangles"] = w.ToolMesh().triangles.size();
  return web::Dump(json{
      {"objects", objects}, {"tool", tool}, {"scene", c_.scene}, {"band", {band_min_, band_max_}}});
}

std::string VrWeb::Frame() const {
  return PosesFrame(server_.LatestStates(), core::MonotonicNs(), realtime_minus_monotonic_ns_);
}

std::string PosesFrame(const std::vector<core::HapticStateMsg>& states, int64_t now_ns,
                       int64_t realtime_minus_monotonic_ns) {
  std::string out = "{\"t\":";
  char b[640];
  std::snprintf(b, sizeof b, "%.3f,\"users\":[",
                static_cast<double>(now_ns + realtime_minus_monotonic_ns) * 1e-6);
  out += b;
  bool first = true;
  const auto& strategies = training::StrategyNames();
  // The trainer's avatar is part of the student's screen under FD only.
  bool avatar = false;
  for (const core::HapticStateMsg& m : states) {
    avatar =
        avatar || (m.role == core::WireRole::kStudent && training::ShowsTrainerAvatar(m.strategy));
  }
  for (const core::HapticStateMsg& m : states) {
    const char* strategy = m.strategy < strategies.size() ? strategies[m.strategy].c_str() : "";
    // The name is quoted by web::Quote (escaped, never raw bytes in the frame).
    const std::string name = web::Quote(web::ShownName(std::string(core::TextView(m.user_name))));
    const int n = std::snprintf(
        b, sizeof b,
        "%s{\"u\":%s,\"r\":\"%s\",\"sg\":\"%s\",\"st\":%.3f,\"p\":[%.5f,%.5f,%.5f],"
        "\"q\":[%.5f,%.5f,%.5f,%.5f],\"s\":%u,\"depth\":%.5f,\"f\":%.3f,\"v\":%.5f,\"a\":%.4f,"
        "\"fi\":%u,\"w\":%s}",
        first ? "" : ",", name.c_str(), RoleName(m.role), strategy,
        static_cast<double>(m.send_time_ns + realtime_minus_monotonic_ns) * 1e-6, m.position[0],
        m.position[1], m.position[2], m.orientation[0], m.orientation[1], m.orientation[2],
        m.orientation[3], m.scene_state, m.progress, m.indicator_force, m.indicator_velocity,
        m.indicator_acceleration, static_cast<unsigned>(m.force_indicator),
        m.end_position_warning ? "true" : "false");
    // A non-finite double prints as nan/inf, which is not JSON: that user is left out.
    bool finite = std::isfinite(m.progress) && std::isfinite(m.indicator_force) &&
                  std::isfinite(m.indicator_velocity) && std::isfinite(m.indicator_acceleration);
    for (int k = 0; k < 3; ++k) finite = finite && std::isfinite(m.position[k]);
    for (int k = 0; k < 4; ++k) finite = finite && std::isfinite(m.orientation[k]);
    if (n <= 0 || n >= static_cast<int>(sizeof b) || !finite) continue;
    out.append(b, static_cast<std::size_t>(n));
    first = false;
  }
  out += avatar ? "],\"avatar\":true}" : "],\"avatar\":false}";
  return out;
}

void VrWeb::Start() {
  thread_ = std::thread([this] {
    const auto period = std::chrono::duration<double>(1.0 / c_.rate_hz);
    auto next = std::chrono::steady_clock::now();
    while (!stop_.load()) {
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      if (poses_->clients() > 0) {
        poses_->Push(Frame());
        frames_.fetch_add(1, std::memory_order_relaxed);
      }
      std::this_thread::sleep_until(next);
    }
  });
}

void VrWeb::Stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

}  // namespace hvt::vr
