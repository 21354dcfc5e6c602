// trainer_console — the trainer's console: the browser dashboard (ConsoleWeb over ConsoleApp)
// or terminal mode (ConsoleApp on stdin). This file composes the two; neither knows the other
// beyond console_web depending on console_app.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>

#include "console_app.hpp"
#include "console_web.hpp"
#include "hvt/cli/cli.hpp"
#include "hvt/cli/transport_options.hpp"
#include "hvt/scenes/factory.hpp"
#include "hvt/training/strategy.hpp"
#include "hvt/web/server.hpp"

namespace hvt::console {
namespace {

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

struct Flags {
  cli::TransportOptions net;
  ConsoleConfig c;
  WebConfig w;
  web::ServerConfig sc;
  bool no_http = false;
  double duration = 0;
  std::string url_file;
};

void AddFlags(CLI::App& app, Flags& f) {
  f.sc.port = 8081;
  app.add_flag("--no-http", f.no_http, "terminal mode: line commands on stdin");
  app.add_option("--http", f.sc.port, "dashboard port (0 = a free one, printed)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  app.add_option("--http-bind", f.sc.bind,
                 "address to listen on (0.0.0.0 opens it to the network; commands still "
                 "need the token)")
      ->check(cli::Ipv4Address())
      ->capture_default_str();
  app.add_option("--url-file", f.url_file, "also write the dashboard's URL (with token) here");
  app.add_option("--feedback", f.w.feedback_dir, "eval_logger's --feedback DIR, shown per trial")
      ->check(CLI::ExistingDirectory);
  app.add_option("--vr-url", f.w.vr_url, "vr_server's 3D view, linked from the dashboard");
  app.add_option("--scene", f.w.scene, "the session's scene (force band on the plots)")
      ->capture_default_str();
  app.add_option("--student", f.c.student, "the student's user name (target of cues)")
      ->check(cli::UserName())
      ->capture_default_str();
  app.add_option("--settle", f.c.settle_s, "protocol: pause between trials [s]")
      ->check(cli::FiniteRange(0.0, 60.0, "s"))
      ->capture_default_str();
  app.add_option("--users", f.c.users,
                 "the users a `start` naming none waits for (default: any one user)")
      ->delimiter(',')
      ->check(cli::UserName());
  app.add_option("--start-wait", f.c.start_wait_s,
                 "a `start` waits this long for its users' HapticState, then is refused [s]")
      ->check(cli::FiniteRange(0.0, 600.0, "s"))
      ->capture_default_str();
  app.add_option("--rest-wait", f.c.gate.timeout_s,
                 "then this long for every present user's tool to be out of contact and at "
                 "rest (|v| < 5 mm/s for 0.2 s), then is refused [s]")
      ->check(cli::FiniteRange(0.0, 600.0, "s"))
      ->capture_default_str();
  app.add_option("--duration", f.duration, "browser mode: run time [s]; 0 = until SIGINT/SIGTERM")
      ->check(cli::DurationSeconds(0.01))
      ->capture_default_str();
  f.net.AddTo(app);
}

/// Serves the dashboard until SIGINT/SIGTERM or --duration; prints what it sent and refused.
int RunBrowser(const Flags& f, const transport::TransportConfig& tc) {
  const WebConfig& w = f.w;
  const web::ServerConfig& sc = f.sc;
  const ConsoleConfig& c = f.c;
  const std::string& url_file = f.url_file;
  const double duration = f.duration;
  scenes::TraitsOf(w.scene);  // an unknown scene is named before anything starts
  cli::CheckWritable(url_file, "--url-file");
  web::CheckCanListen(sc.bind, sc.port);  // a busy port: one line, before DDS prints any
  auto participant = transport::CreateParticipant(tc);
  ConsoleApp console(c, *participant, std::cout);
  web::Server server(sc);
  ConsoleWeb page(w, console, server);
  server.Start();
  std::cout << "trainer_console: dashboard at " << server.Url("/") << std::endl;
  if (!url_file.empty()) {
    std::ofstream(url_file) << server.Url("/") << "\n";
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration);
  while (!g_stop && (duration == 0 || std::chrono::steady_clock::now() < end)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  server.Stop();
  std::cout << "trainer_console: " << console.sent() << " commands sent, " << server.refused()
            << " refused without the token, " << page.frames() << " live frames" << std::endl;
  return 0;
}

int Main(int argc, char** argv) {
  CLI::App app{
      "trainer_console: the trainer's console.\n"
      "  Browser (default): serves the dashboard on --http PORT (127.0.0.1 unless --http-bind):\n"
      "  users present with one-way latency and loss, live force/depth/velocity plots with the\n"
      "  force band, strategy and parameters, cue buttons, trial start/stop, the session\n"
      "  protocol's progress, the TrialResults and eval_logger's feedback pictures. Commands\n"
      "  need the token printed in the URL at start-up.\n"
      "  Terminal (--no-http): line commands on stdin (start [N] [USER...], stop, strategy NAME "
      "[USER],\n"
      "  param NAME VALUE [USER], cue WHAT [USER], protocol NAME [STRATEGY], end_protocol,\n"
      "  wait S, wait_event KIND [S [USER]], shutdown [USER], status, quit).\n"
      "Both send TrainingCommand / Cue (reliable) and show every TrialEvent and TrialResult.\n"
      "Strategies (strategy NAME, protocol NAME STRATEGY):" +
          training::StrategyHelp(),
      "trainer_console"};
  Flags f;
  AddFlags(app, f);
  if (const int rc = cli::Parse(app, argc, argv); rc >= 0) return rc;
  return cli::Guarded("trainer_console", [&]() -> int {
    const transport::TransportConfig tc = f.net.ToConfig("trainer_console", "console");
    if (f.no_http) {
      auto participant = transport::CreateParticipant(tc);
      ConsoleApp console(f.c, *participant, std::cout);
      return console.Run(std::cin, isatty(0) != 0);
    }
    return RunBrowser(f, tc);
  });
}

}  // namespace
}  // namespace hvt::console

int main(int argc, char** argv) { return hvt::console::Main(argc, argv); }
