#include "vr_web.hpp"

#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "hvt/core/clock.hpp"
#include "hvt/scenes/factory.hpp"
#include "hvt/web/frames.hpp"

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
    json j = MeshJson(w.ObjectMesh(i));
    j["name"] = o.name;
    j["X_WO"] = m;
    objects.push_back(j);
  }
  json tool = MeshJson(w.ToolMesh());
  return json{
      {"objects", objects}, {"tool", tool}, {"scene", c_.scene}, {"band", {band_min_, band_max_}}}
      .dump();
}

std::string VrWeb::Frame() const {
  std::string out = "{\"t\":";
  char b[640];
  std::snprintf(b, sizeof b, "%.3f,\"users\":[",
                static_cast<double>(core::MonotonicNs() + realtime_minus_monotonic_ns_) * 1e-6);
  out += b;
  bool first = true;
  for (const core::HapticStateMsg& m : server_.LatestStates()) {
    const int n = std::snprintf(
        b, sizeof b,
        "%s{\"u\":\"%s\",\"r\":\"%s\",\"st\":%.3f,\"p\":[%.5f,%.5f,%.5f],"
        "\"q\":[%.5f,%.5f,%.5f,%.5f],\"s\":%u,\"depth\":%.5f,\"f\":%.3f,\"v\":%.5f,\"a\":%.4f,"
        "\"fi\":%u,\"w\":%s}",
        first ? "" : ",", std::string(core::TextView(m.user_name)).c_str(), RoleName(m.role),
        static_cast<double>(m.send_time_ns + realtime_minus_monotonic_ns_) * 1e-6, m.position[0],
        m.position[1], m.position[2], m.orientation[0], m.orientation[1], m.orientation[2],
        m.orientation[3], m.scene_state, m.progress, m.indicator_force, m.indicator_velocity,
        m.indicator_acceleration, static_cast<unsigned>(m.force_indicator),
        m.end_position_warning ? "true" : "false");
    if (n > 0 && n < static_cast<int>(sizeof b)) out.append(b, static_cast<std::size_t>(n));
    first = false;
  }
  out += "]}";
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
