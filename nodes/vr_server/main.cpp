// vr_server — the common virtual scene (thesis Computer I): loads or generates the skull and
// drill meshes, builds FCL hierarchies, answers every user's pose with a Contact, and
// publishes the SceneState for viewers at 60 Hz.
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <optional>
#include <thread>

#include "hvt/cli/cli.hpp"
#include "hvt/cli/transport_options.hpp"
#include "hvt/collision/generated_meshes.hpp"
#include "hvt/collision/triangle_mesh.hpp"
#include "hvt/core/clock.hpp"
#include "hvt/rt/realtime.hpp"
#include "hvt/transport/transport.hpp"
#include "hvt/vr/vr_server_app.hpp"
#include "vr_web.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

}  // namespace

int main(int argc, char** argv) {
  using namespace hvt;
  CLI::App app{
      "vr_server: the common virtual scene. For every user's HapticState it casts the drill\n"
      "axis against the scene (FCL bounding-volume hierarchies + exact segment-triangle test,\n"
      "never mesh-mesh distance) and publishes that user's Contact; it publishes SceneState\n"
      "for viewers at 60 Hz. Meshes come from STL/OBJ/PLY files or are generated with the\n"
      "triangle counts and sizes of the thesis (Table 2.3).",
      "vr_server"};
  std::string skull_path, drill_path, bv = "obbrss", stats_json;
  std::vector<double> offset;
  double scale = 1.0, gap = 0.02, duration = 0, scene_rate = 60;
  bool quiet = false, realtime = false;
  int http_port = -1, priority = 70;
  std::string http_bind = "127.0.0.1", url_file;
  cli::TransportOptions net;
  net.AddTo(app);
  app.add_option("--skull", skull_path,
                 "skull mesh (STL, OBJ or PLY); default: generated, Table 2.3");
  app.add_option("--drill", drill_path,
                 "drill mesh, tip at the origin, axis +z; default: generated");
  app.add_option("--mesh-scale", scale, "file units to metres (0.001 for mm)")
      ->check(cli::FiniteRange(1e-9, 1e9))
      ->capture_default_str();
  app.add_option(
         "--skull-offset", offset,
         "skull position X Y Z [m] (default: surface --gap ahead of the tool at the origin)")
      ->expected(3);
  app.add_option("--gap", gap, "distance from the tool tip at the origin to the skull [m]")
      ->check(cli::FiniteRange(0.0, 0.5, "m"))
      ->capture_default_str();
  app.add_option("--bv", bv, "bounding volume: obbrss | obb | rss")
      ->check(CLI::IsMember({"obbrss", "obb", "rss"}))
      ->capture_default_str();
  app.add_option("--scene-rate", scene_rate, "SceneState rate [Hz]")
      ->check(cli::FiniteRange(1.0, 1000.0, "Hz"))
      ->capture_default_str();
  app.add_option("--duration", duration, "run time [s]; 0 = until SIGINT/SIGTERM")
      ->check(cli::DurationSeconds(0.01))
      ->capture_default_str();
  app.add_option("--stats-json", stats_json, "write per-user figures to this JSON file on exit");
  app.add_flag("--quiet", quiet, "print nothing but errors");
  app.add_flag("--rt", realtime,
               "the DDS threads that answer poses SCHED_FIFO (--priority) + mlockall; the HTTP "
               "threads stay under CFS (warns and continues if not permitted)");
  app.add_option("--priority", priority,
                 "SCHED_FIFO priority with --rt (the nodes' loops run at 80, their DDS threads "
                 "at 70)")
      ->check(CLI::Range(1, 99))
      ->capture_default_str();
  app.add_option("--http", http_port,
                 "serve the 3D view on this port (0 = a free one; the URL is printed)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--http-bind", http_bind, "address of the 3D view (0.0.0.0 opens it)")
      ->check(cli::Ipv4Address())
      ->capture_default_str();
  app.add_option("--url-file", url_file, "also write the 3D view's URL here");
  vr::ViewConfig view_config;
  app.add_option("--view-triangles", view_config.max_view_triangles,
                 "draw each object with at most this many triangles in the 3D view (collision "
                 "keeps the full mesh; 0 = full meshes)")
      ->check(CLI::Range(std::size_t{0}, std::size_t{10'000'000}))
      ->capture_default_str();
  app.add_option("--view-tool-triangles", view_config.max_view_tool_triangles,
                 "draw the tool with at most this many triangles in the 3D view (0 = full mesh)")
      ->check(CLI::Range(std::size_t{0}, std::size_t{10'000'000}))
      ->capture_default_str();
  if (const int rc = cli::Parse(app, argc, argv); rc >= 0) return rc;

  return cli::Guarded("vr_server", [&]() -> int {
    const transport::TransportConfig tc = net.ToConfig("vr_server");  // --secure checked here
    cli::CheckWritable(stats_json, "--stats-json");                   // fail now, not after the run
    cli::CheckWritable(url_file, "--url-file");
    collision::MeshLoadOptions lo;
    lo.unit_scale = scale;
    collision::TriangleMesh skull =
        skull_path.empty() ? collision::MakeSkullMesh() : collision::LoadMesh(skull_path, lo);
    collision::TriangleMesh drill =
        drill_path.empty() ? collision::MakeDrillMesh() : collision::LoadMesh(drill_path, lo);
    std::optional<Eigen::Vector3d> at;
    if (offset.size() == 3) at = Eigen::Vector3d(offset[0], offset[1], offset[2]);
    const auto t0 = std::chrono::steady_clock::now();
    auto world = vr::MakeDrillingWorld(std::move(skull), std::move(drill), gap,
                                       collision::ParseBoundingVolume(bv), at);
    const double build_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

    if (http_port > 0) web::CheckCanListen(http_bind, http_port);  // busy: one line, exit 2
    auto participant = transport::CreateParticipant(tc);
    vr::VrServerConfig vc;
    vc.scene_rate_hz = scene_rate;
    auto server = std::make_unique<vr::VrServer>(vc, *participant, world);
    if (!quiet) {
      const auto& o = world->Object(0);
      std::fprintf(stderr,
                   "vr_server: skull %zu triangles / %zu vertices at z = %.4f m, drill %zu "
                   "triangles, %s BVH built in %.0f ms; over %s\n",
                   o.num_triangles, o.num_vertices, o.X_WO.translation().z(),
                   world->ToolMesh().triangles.size(), bv.c_str(), build_ms, net.dds.c_str());
    }
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    server->Start();
    if (realtime) {
      // After Start(), so the vendor's receive threads and the scene thread exist; before the
      // HTTP server, whose threads the main thread (left under CFS) creates.
      rt::LockMemory("vr_server");
      const int raised = rt::RaiseOtherThreads(priority, "vr_server", /*skip_caller=*/true);
      if (!quiet && raised > 0) {
        std::fprintf(stderr, "vr_server: rt: %d threads SCHED_FIFO %d, memory locked\n", raised,
                     priority);
      }
    }
    std::unique_ptr<web::Server> http;
    std::unique_ptr<vr::VrWeb> view;
    if (http_port >= 0) {
      web::ServerConfig hc;
      hc.port = http_port;
      hc.bind = http_bind;
      http = std::make_unique<web::Server>(hc);
      view = std::make_unique<vr::VrWeb>(view_config, *server, *http);
      http->Start();
      view->Start();
      // The view's data (/api/meshes, /ws) needs the token its URL carries.
      std::printf("vr_server: 3D view at %s\n", http->Url("/").c_str());
      std::fflush(stdout);
      if (!url_file.empty()) std::ofstream(url_file) << http->Url("/") << "\n";
    } else if (!url_file.empty()) {
      throw core::InputError("--url-file needs --http PORT");
    }
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration);
    while (!g_stop && (duration == 0 || std::chrono::steady_clock::now() < end)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (view) view->Stop();
    if (http) http->Stop();
    server->Stop();
    const nlohmann::json stats = server->StatsJson();
    if (!quiet) std::printf("vr_server: %s\n", stats.dump().c_str());
    if (!stats_json.empty()) {
      std::ofstream f(stats_json);
      if (!f) throw core::InputError("--stats-json: cannot write '" + stats_json + "'");
      f << stats.dump(2) << "\n";
    }
    server.reset();
    return 0;
  });
}
