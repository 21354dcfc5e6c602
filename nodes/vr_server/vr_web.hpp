#pragma once
/// vr_server's 3D view (`--http PORT`): the scene as the users see it, served by the process
/// that owns it, through hvt::web (civetweb).
///
/// Every route but the page and three.js needs the token (the page passes the one in its own
/// URL).
///
///   GET /             the view (compiled in; three.js from Debian's libjs-three)
///   GET /api/meshes   the scene's meshes once: every object in its pose, the tool, the band
///   WS  /ws           every user's tool pose and screen state at `rate_hz` (60 Hz), small
///                     JSON frames
///
/// The student's screen elements of the drilling scene (force, velocity and acceleration
/// indicators with the correct band, the end-position warning, the drilling depth) come from
/// the student's own HapticState; the trainer's tool is drawn as a translucent avatar.

#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "hvt/vr/vr_server_app.hpp"
#include "hvt/web/server.hpp"

namespace hvt::vr {

struct ViewConfig {
  std::string scene = "drilling";  ///< for the indicators' band
  double rate_hz = 60.0;
  /// Each object is drawn with at most this many triangles (meshoptimizer's simplification;
  /// collision keeps the full mesh): software WebGL spends its frame on the vertices, 19 ms
  /// for the 48 752-triangle skull against 0.3 ms without it; 8 000 drew 4 frames/s more than
  /// 12 000 in the session on this machine's two cores. 0 = draw the full meshes.
  std::size_t max_view_triangles = 8000;
  /// The same for the tool, drawn once per user: the 4 288-triangle drill at 1 500 keeps its
  /// outline within a millimetre and gives the frame back 2–3 ms on software WebGL.
  std::size_t max_view_tool_triangles = 1500;
};

/// A mesh reduced to at most `max_triangles` for display: vertices welded, simplified
/// (meshopt_simplify, and meshopt_simplifySloppy when that cannot reach the target), unused
/// vertices dropped. The mesh as it is when it already has no more (or max_triangles is 0).
[[nodiscard]] collision::TriangleMesh DisplayMesh(const collision::TriangleMesh& m,
                                                  std::size_t max_triangles);

/// One WebSocket frame of every user's tool pose and screen state at `now_ns`. A user name
/// from DDS may hold any bytes: it is shown escaped (web::ShownName) inside a quoted string.
std::string PosesFrame(const std::vector<core::HapticStateMsg>& states, int64_t now_ns,
                       int64_t realtime_minus_monotonic_ns);

class VrWeb {
 public:
  VrWeb(const ViewConfig& c, const VrServer& server, web::Server& http);
  ~VrWeb();
  void Start();
  void Stop();
  uint64_t frames() const noexcept { return frames_.load(); }

 private:
  std::string MeshesJson() const;
  std::string Frame() const;
  ViewConfig c_;
  const VrServer& server_;
  web::Channel* poses_ = nullptr;
  double band_min_ = 0, band_max_ = 0;
  int64_t realtime_minus_monotonic_ns_ = 0;
  std::string meshes_;  // built once
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> frames_{0};
  std::thread thread_;
};

}  // namespace hvt::vr
