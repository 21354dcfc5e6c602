#pragma once
/// trainer_console's browser dashboard (`--http PORT`): the trainer's page, served by the
/// console itself through hvt::web (civetweb).
///
/// Every route but the page and chart.js needs the token (the page passes the one in its own
/// URL); every string from DDS reaches the JSON through web::Dump, a user name outside
/// [A-Za-z0-9_-] shown escaped (web::ShownName) and flagged "name_valid": false.
///
///   GET  /                 the dashboard (compiled in; chart.js from Debian's libjs-chart.js)
///   GET  /api/state        users present (name, role, one-way latency, loss), trial, the
///                          TrialResults and recent TrialEvents, strategies, parameters, cues,
///                          force band, feedback pictures, the 3D view's URL
///   POST /api/command      one console line (console_commands.hpp) — token required; it leaves
///                          as TrainingCommand / Cue (reliable), exactly as from the terminal
///   GET  /feedback/NAME    eval_logger's between-trial pictures (`--feedback DIR`)
///   WS   /ws               live samples of every user, ≤ 30 Hz per user, drop-oldest
///
/// The DDS receive thread only formats a small frame and appends it to the channel's bounded
/// queue; commands are never dropped (each POST is executed before it is answered).

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "console_app.hpp"
#include "hvt/web/json.hpp"
#include "hvt/web/server.hpp"

namespace hvt::console {

/// The dashboard's JSON of what arrived over DDS (any bytes in any string field): the users
/// present, the results, the events; and one live frame of a sample.
[[nodiscard]] nlohmann::json UsersJson(const std::map<std::string, UserSeen>& users);
[[nodiscard]] nlohmann::json ResultsJson(const std::vector<core::TrialResultMsg>& results);
[[nodiscard]] nlohmann::json EventsJson(const std::vector<core::TrialEventMsg>& events);
/// `{"u":…,"r":…,…}`: the sample's send time on the wall clock by `realtime_minus_monotonic_ns`.
std::string SampleFrame(const core::HapticStateMsg& m, uint32_t trial,
                        int64_t realtime_minus_monotonic_ns);

struct WebConfig {
  std::string scene = "drilling";  ///< for the force band on the plots
  std::string feedback_dir;        ///< eval_logger's --feedback DIR ("" = none)
  std::string vr_url;              ///< vr_server's 3D view ("" = not linked)
  double rate_hz = 30.0;           ///< live frames per user and second (the plots' rate)
};

class ConsoleWeb {
 public:
  ConsoleWeb(const WebConfig& c, ConsoleApp& app, web::Server& server);
  ~ConsoleWeb();
  std::string StateJson() const;
  uint64_t frames() const noexcept { return frames_.load(); }

 private:
  void OnSample(const core::HapticStateMsg& m, int64_t arrival_ns);
  web::Response Command(const web::Request& q);
  WebConfig c_;
  ConsoleApp& app_;
  const web::Server& server_;
  web::Channel* live_ = nullptr;
  std::atomic<uint64_t> refused_{0};  // commands from the page refused with a reason
  double band_min_ = 0, band_max_ = 0;
  int64_t min_gap_ns_ = 20'000'000;
  int64_t realtime_minus_monotonic_ns_ = 0;
  std::mutex mu_;  // last_sent_ (one receive thread, but the reader may call from several)
  std::map<uint32_t, int64_t> last_sent_;
  std::atomic<uint64_t> frames_{0};
};

}  // namespace hvt::console
