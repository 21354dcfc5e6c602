#include "hvt/haptics/recorder.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <sstream>

#include "hvt/core/error.hpp"

namespace hvt::haptics {

const char* TrialRecorder::Header() {
  return "t_ns,seq,x,y,z,vx,vy,vz,fx,fy,fz,fdx,fdy,fdz,vdx,vdy,vdz,peer_x,peer_y,peer_z,"
         "peer_fx,peer_fy,peer_fz,scene_state,events,causality,peer_fresh,in_contact,depth,"
         "passivity_J,cue,peer_valid,peer_gain,f_peer_x,f_peer_y,f_peer_z,contact_fresh,"
         "t_s,trial,trial_running,strategy,paused,cue_heard,cue_sent,corr_x,corr_y,corr_z,"
         "force_error,progress,task_axis,kp_estimate,gain_scale,f_render_x,f_render_y,f_render_z";
}

TrialRecorder::TrialRecorder(const std::string& path, rt::SpscRing<TickRecord>& ring,
                             std::unique_ptr<CueStream> cues)
    : path_(path), ring_(ring), cues_(std::move(cues)) {
  if (path.empty()) return;
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) {
    throw core::InputError("--record: cannot write '" + path + "': " + std::strerror(errno));
  }
  std::fprintf(file_, "%s\n", Header());
}

TrialRecorder::~TrialRecorder() { Stop(); }

void TrialRecorder::Start() {
  thread_ = std::thread([this] {
    while (!stop_.load()) {
      Drain();
      if (file_) std::fflush(file_);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
}

void TrialRecorder::Stop() {
  if (stopped_) return;  // idempotent: the ring may be gone after the first Stop()
  stopped_ = true;
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  Drain();
  if (file_) {
    std::fclose(file_);
    file_ = nullptr;
  }
  if (cues_) cues_->Close();
}

void TrialRecorder::Drain() {
  TickRecord r;
  while (ring_.TryPop(r)) {
    if (cues_) cues_->Push(static_cast<scenes::AcousticCue>(r.cue));
    rows_.fetch_add(1);
    if (!file_) continue;
    std::fprintf(file_,
                 "%lld,%llu,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.9g,"
                 "%.9g,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g,%u,%u,%u,%u,%u,%.9g,%.9g,%u,%u,%.6g,"
                 "%.9g,%.9g,%.9g,%u,%.6f,%u,%u,%u,%u,%u,%u,%.6g,%.6g,%.6g,%.6g,%.9g,%u,%.6g,%.6g,%."
                 "9g,%.9g,%.9g\n",
                 static_cast<long long>(r.t_ns), static_cast<unsigned long long>(r.sequence),
                 r.p[0], r.p[1], r.p[2], r.v[0], r.v[1], r.v[2], r.f_meas[0], r.f_meas[1],
                 r.f_meas[2], r.f_d[0], r.f_d[1], r.f_d[2], r.v_d[0], r.v_d[1], r.v_d[2],
                 r.peer_p[0], r.peer_p[1], r.peer_p[2], r.peer_f[0], r.peer_f[1], r.peer_f[2],
                 r.scene_state, r.events, r.causality, r.peer_fresh, r.in_contact, r.contact_depth,
                 r.passivity_J, static_cast<unsigned>(r.cue), static_cast<unsigned>(r.peer_valid),
                 r.peer_gain, r.f_peer[0], r.f_peer[1], r.f_peer[2],
                 static_cast<unsigned>(r.contact_fresh), r.t_trial_s, r.trial,
                 static_cast<unsigned>(r.trial_running), static_cast<unsigned>(r.strategy),
                 static_cast<unsigned>(r.paused), static_cast<unsigned>(r.cue_heard),
                 static_cast<unsigned>(r.cue_sent), r.correction[0], r.correction[1],
                 r.correction[2], r.force_error_N, r.progress, static_cast<unsigned>(r.task_axis),
                 r.kp_estimate, r.gain_scale, r.f_render[0], r.f_render[1], r.f_render[2]);
  }
}

std::string FormatSummary(const nlohmann::json& s) {
  std::ostringstream o;
  auto us = [](const nlohmann::json& j, const char* k) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%8.1f", j.value(k, 0.0));
    return std::string(buf);
  };
  o << "haptic loop '" << s.value("user", "") << "' ↔ '" << s.value("peer", "")
    << "': " << s.value("ticks", 0) << " ticks at " << s.value("rate_hz", 0.0) << " Hz, "
    << s.value("realtime", "") << "\n";
  o << "                      p50      p99      max   [µs]\n";
  o << "  one-way latency  " << us(s["oneway_us"], "p50") << " " << us(s["oneway_us"], "p99") << " "
    << us(s["oneway_us"], "max") << "\n";
  o << "  age at use       " << us(s["age_at_use_us"], "p50") << " "
    << us(s["age_at_use_us"], "p99") << " " << us(s["age_at_use_us"], "max") << "\n";
  o << "  period jitter    " << us(s["period_jitter_us"], "p50") << " "
    << us(s["period_jitter_us"], "p99") << " " << us(s["period_jitter_us"], "max") << "\n";
  if (s.value("contacts", 0) > 0) {
    o << "  contact (vr)     " << us(s["contact_latency_us"], "p50") << " "
      << us(s["contact_latency_us"], "p99") << " " << us(s["contact_latency_us"], "max")
      << "   (own pose sent -> its Contact back)\n";
  }
  o << "  tick work        " << us(s["tick_work_us"], "p50") << " " << us(s["tick_work_us"], "p99")
    << " " << us(s["tick_work_us"], "max") << "\n";
  o << "  peer samples: received " << s.value("received", 0) << ", lost " << s.value("lost", 0)
    << ", stale ticks " << s.value("stale", 0) << ", rejected " << s.value("rejected_total", 0)
    << "; missed deadlines (>2 periods) " << s.value("missed_deadlines", 0)
    << "; loop allocations after start-up "
    << (s["loop_allocations"].is_null() ? std::string("not counted")
                                        : std::to_string(s["loop_allocations"].get<uint64_t>()))
    << "\n";
  if (s.value("peer_losses", 0) + s.value("peer_restarts", 0) + s.value("peer_duplicates", 0) +
          s.value("contact_losses", 0) >
      0) {
    o << "  faults: peer lost " << s.value("peer_losses", 0) << "×, restarted "
      << s.value("peer_restarts", 0) << "×, duplicate user " << s.value("peer_duplicates", 0)
      << "×; vr_server lost " << s.value("contact_losses", 0) << "×\n";
  }
  return o.str();
}

}  // namespace hvt::haptics
