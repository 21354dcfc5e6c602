#include "console_web.hpp"

#include <dirent.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

#include "hvt/core/clock.hpp"
#include "hvt/scenes/factory.hpp"
#include "hvt/training/strategy.hpp"
#include "hvt/web/frames.hpp"

extern const char kDashboardHtml[];

namespace hvt::console {
namespace {

using nlohmann::json;

using web::RoleName;

std::vector<std::string> Pictures(const std::string& dir) {
  std::vector<std::string> r;
  if (dir.empty()) return r;
  if (DIR* d = opendir(dir.c_str())) {
    while (const dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n.size() > 4 &&
          (n.compare(n.size() - 4, 4, ".svg") == 0 || n.compare(n.size() - 4, 4, ".png") == 0)) {
        r.push_back(n);
      }
    }
    closedir(d);
  }
  std::sort(r.begin(), r.end());
  return r;
}

}  // namespace

json UsersJson(const std::map<std::string, UserSeen>& seen) {
  json users = json::array();
  for (const auto& [name, u] : seen) {
    users.push_back(
        {{"name", web::ShownName(name)},
         {"name_valid", web::ValidName(name)},
         {"role", RoleName(u.role)},
         {"vendor", transport::WireVendorName(u.vendor)},
         {"samples", u.samples},
         {"lost", u.lost},
         {"loss_percent", u.samples + u.lost > 0 ? 100.0 * static_cast<double>(u.lost) /
                                                       static_cast<double>(u.samples + u.lost)
                                                 : 0.0},
         {"latency_us", std::isfinite(u.latency_us) ? json(u.latency_us) : json()}});
  }
  return users;
}

json ResultsJson(const std::vector<core::TrialResultMsg>& seen) {
  json results = json::array();
  for (const auto& r : seen) {
    const std::string user(core::TextView(r.user_name));
    results.push_back({{"user", web::ShownName(user)},
                       {"user_valid", web::ValidName(user)},
                       {"trial", r.trial},
                       {"L", std::isfinite(r.skill_level) ? json(r.skill_level) : json()},
                       {"D_ts", std::isfinite(r.distance) ? json(r.distance) : json()},
                       {"success", r.success}});
  }
  return results;
}

json EventsJson(const std::vector<core::TrialEventMsg>& seen) {
  json events = json::array();
  for (const auto& e : seen) {
    const std::string user(core::TextView(e.user_name));
    events.push_back({{"user", web::ShownName(user)},
                      {"user_valid", web::ValidName(user)},
                      {"trial", e.trial},
                      {"kind", EventName(e.kind)},
                      {"t", std::isfinite(e.trial_time) ? json(e.trial_time) : json()},
                      {"F", std::isfinite(e.force) ? json(e.force) : json()}});
  }
  return events;
}

std::string SampleFrame(const core::HapticStateMsg& m, uint32_t trial,
                        int64_t realtime_minus_monotonic_ns) {
  // t: the sample's send time on the wall clock [ms] (the browser compares it with its own);
  // x: depth / travel [m], v: velocity indicator [m/s], f: force indicator [N]. The name is
  // quoted by web::Quote (escaped, never raw bytes in the frame).
  char b[512];
  const int n = std::snprintf(
      b, sizeof b,
      "\"r\":\"%s\",\"t\":%.3f,\"trial\":%u,\"s\":%u,\"x\":%.6f,\"v\":%.6f,\"a\":%.4f,"
      "\"f\":%.3f,\"fi\":%u,\"w\":%s,\"p\":[%.5f,%.5f,%.5f],\"fm\":[%.3f,%.3f,%.3f]}",
      RoleName(m.role), static_cast<double>(m.send_time_ns + realtime_minus_monotonic_ns) * 1e-6,
      trial, m.scene_state, m.progress, m.indicator_velocity, m.indicator_acceleration,
      m.indicator_force, static_cast<unsigned>(m.force_indicator),
      m.end_position_warning ? "true" : "false", m.position[0], m.position[1], m.position[2],
      m.measured_force[0], m.measured_force[1], m.measured_force[2]);
  if (n <= 0 || n >= static_cast<int>(sizeof b)) return {};
  // A non-finite double prints as nan/inf, which is not JSON: such a frame is not sent.
  if (std::strstr(b, "nan") != nullptr || std::strstr(b, "inf") != nullptr) return {};
  std::string out = "{\"u\":";
  out += web::Quote(web::ShownName(std::string(core::TextView(m.user_name))));
  out += ',';
  out.append(b, static_cast<std::size_t>(n));
  return out;
}

ConsoleWeb::ConsoleWeb(const WebConfig& c, ConsoleApp& app, web::Server& server)
    : c_(c), app_(app), server_(server) {
  const scenes::SceneTraits t = scenes::TraitsOf(c_.scene);
  band_min_ = t.band_min_N;
  band_max_ = t.band_max_N;
  min_gap_ns_ = static_cast<int64_t>(1e9 / c_.rate_hz) - 500'000;  // ½ ms of jitter allowance
  realtime_minus_monotonic_ns_ = web::RealtimeMinusMonotonicNs();
  server.Asset("/", "text/html; charset=utf-8", kDashboardHtml);
  server.Directory("/js/chart.js/", "/usr/share/javascript/chart.js");
  server.Get("/api/state",
             [this](const web::Request&) { return web::Response::Json(StateJson()); });
  server.Post("/api/command", [this](const web::Request& q) { return Command(q); });
  // eval_logger's pictures are data: the token, as for the API.
  if (!c_.feedback_dir.empty()) server.Directory("/feedback/", c_.feedback_dir, true);
  live_ = &server.WebSocket("/ws", 32);  // ≈ ½ s of frames: plots want the newest
  app_.SetSampleSink(
      [this](const core::HapticStateMsg& m, int64_t arrival_ns) { OnSample(m, arrival_ns); });
}

ConsoleWeb::~ConsoleWeb() { app_.SetSampleSink({}); }

void ConsoleWeb::OnSample(const core::HapticStateMsg& m, int64_t arrival_ns) {
  if (live_->clients() == 0) return;
  {
    std::lock_guard<std::mutex> lock(mu_);
    int64_t& last = last_sent_[m.user_id];
    if (m.send_time_ns - last < min_gap_ns_) return;
    last = m.send_time_ns;
  }
  std::string frame = SampleFrame(m, app_.trial(), realtime_minus_monotonic_ns_);
  if (!frame.empty()) {
    live_->Push(std::move(frame));
    frames_.fetch_add(1, std::memory_order_relaxed);
  }
  (void)arrival_ns;
}

web::Response ConsoleWeb::Command(const web::Request& q) {
  std::string error;
  const auto c = ParseLine(q.body, error);
  if (!c) {
    refused_.fetch_add(1, std::memory_order_relaxed);
    return web::Response::Error(400, error);
  }
  switch (c->kind) {
    case ConsoleCommand::Kind::kNone:
    case ConsoleCommand::Kind::kWait:
    case ConsoleCommand::Kind::kWaitEvent:
    case ConsoleCommand::Kind::kShutdown:
    case ConsoleCommand::Kind::kQuit:
      refused_.fetch_add(1, std::memory_order_relaxed);
      return web::Response::Error(400, "'" + q.body +
                                           "' is a terminal command; the page sends start, "
                                           "stop, strategy, param, cue and protocol");
    default:
      break;
  }
  if (const std::string why = app_.Execute(*c); !why.empty()) {
    refused_.fetch_add(1, std::memory_order_relaxed);
    return web::Response::Error(409, why);
  }
  return web::Response::Json(web::Dump(json{{"ok", true}, {"trial", app_.trial()}}));
}

std::string ConsoleWeb::StateJson() const {
  json j;
  j["trial"] = app_.trial();
  j["sent"] = app_.sent();
  j["refused"] = app_.refused() + refused_.load() + server_.rejected();
  j["refused_without_token"] = server_.refused();
  j["users"] = UsersJson(app_.Users());
  j["results"] = ResultsJson(app_.Results());
  j["events"] = EventsJson(app_.Events(30));
  j["strategies"] = training::StrategyNames();
  j["parameters"] = training::ParameterNames();
  json cues = json::array();
  for (uint32_t code = training::kCueApplyLarger; code <= training::kCueCorrect; ++code) {
    cues.push_back({{"code", code}, {"text", training::CueText(code)}});
  }
  j["cues"] = cues;
  j["band"] = {band_min_, band_max_};
  j["scene"] = c_.scene;
  j["feedback"] = Pictures(c_.feedback_dir);
  j["vr_url"] = c_.vr_url;
  j["frames"] = frames_.load();
  const ProtocolProgress pp = app_.Protocol();
  if (pp.active) {
    j["protocol"] = {{"name", pp.name},
                     {"strategy", pp.strategy},
                     {"trial", pp.trial},
                     {"max_trials", pp.max_trials},
                     {"phase", pp.phase},
                     {"check_average", pp.check_average},
                     {"L", pp.L},
                     {"phases", pp.phases},
                     {"running", pp.running},
                     {"done", !pp.running},
                     {"reason", pp.reason}};
  }
  return web::Dump(j);
}

}  // namespace hvt::console
