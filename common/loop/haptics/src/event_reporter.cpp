#include "hvt/haptics/event_reporter.hpp"

#include <chrono>

#include "hvt/core/clock.hpp"
#include "hvt/scenes/scene.hpp"
#include "hvt/training/strategy.hpp"

namespace hvt::haptics {

std::optional<core::TrialEventKind> TrialEventKindOf(const LoopEvent& e) noexcept {
  using K = core::TrialEventKind;
  switch (e.kind) {
    case LoopEventKind::kPeerLost:
      return K::kPeerLost;
    case LoopEventKind::kPeerBack:
      return e.detail > 0 ? std::optional<K>(K::kPeerBack) : std::nullopt;  // not the first
    case LoopEventKind::kPeerNeverSeen:
      return K::kPeerLost;
    case LoopEventKind::kPeerRestarted:
      return K::kPeerBack;
    case LoopEventKind::kPeerDuplicate:
      return K::kDuplicateUser;
    case LoopEventKind::kNameClash:
      return K::kDuplicateUser;
    case LoopEventKind::kContactLost:
      return K::kContactLost;
    case LoopEventKind::kContactBack:
      return e.detail > 0 ? std::optional<K>(K::kContactBack) : std::nullopt;
    case LoopEventKind::kContactNeverSeen:
      return K::kContactLost;
    case LoopEventKind::kSceneEvent:
      switch (e.detail) {
        case scenes::kEventCollision:
          return K::kSimStart;
        case scenes::kEventDrillStart:
          return K::kDrillStart;
        case scenes::kEventEndPoint:
          return K::kSimStop;  // T_simstop: the task is done (kEndPoint is published too)
        case scenes::kEventOvershoot:
          return K::kOvershoot;
        case scenes::kEventTimeLimit:
          return K::kTimeLimit;
        case scenes::kEventLayerChange:
          return K::kLayerChange;
        default:
          return std::nullopt;
      }
    case LoopEventKind::kTrialStart:
      return K::kTrialStart;
    case LoopEventKind::kTrialStop:
      return K::kTrialStop;
    case LoopEventKind::kStrategySwitch:
      return K::kStrategySwitch;
    case LoopEventKind::kModelPause:
      return K::kModelPause;
    case LoopEventKind::kModelPlay:
      return K::kModelPlay;
    case LoopEventKind::kCueSent:
      return std::nullopt;  // published as a Cue
  }
  return std::nullopt;
}

std::string DescribeEvent(const LoopEvent& e, const HapticLoopConfig& c) {
  char b[320];
  const char* u = c.user.c_str();
  const char* p = c.peer.c_str();
  switch (e.kind) {
    case LoopEventKind::kPeerLost:
      std::snprintf(b, sizeof b,
                    "%s: t=%.3f s: peer '%s' lost (no valid sample for %.0f ms): coupling "
                    "forces ramp to zero in %.0f ms; own scene continues",
                    u, e.t_s, p, c.peer_timeout_ms, c.peer_ramp_down_ms);
      return b;
    case LoopEventKind::kPeerBack:
      if (e.detail == 0) {
        std::snprintf(b, sizeof b,
                      "%s: t=%.3f s: peer '%s' connected; coupling ramps in over %.0f ms", u, e.t_s,
                      p, c.peer_ramp_up_ms);
      } else {
        std::snprintf(b, sizeof b, "%s: t=%.3f s: peer '%s' back; coupling ramps in over %.0f ms",
                      u, e.t_s, p, c.peer_ramp_up_ms);
      }
      return b;
    case LoopEventKind::kPeerNeverSeen:
      std::snprintf(b, sizeof b,
                    "%s: warning: no valid sample from peer '%s' after %.1f s (%llu received and "
                    "refused): is it running, with --user %s, on the same --domain, reachable?",
                    u, p, c.absent_warning_s, static_cast<unsigned long long>(e.detail), p);
      return b;
    case LoopEventKind::kPeerRestarted:
      std::snprintf(b, sizeof b,
                    "%s: t=%.3f s: peer '%s' restarted (incarnation %016llx), accepted", u, e.t_s,
                    p, static_cast<unsigned long long>(e.detail));
      return b;
    case LoopEventKind::kPeerDuplicate:
      std::snprintf(b, sizeof b,
                    "%s: t=%.3f s: error: two nodes are live under the peer's name '%s'; neither "
                    "is rendered until one stops",
                    u, e.t_s, p);
      return b;
    case LoopEventKind::kNameClash:
      std::snprintf(b, sizeof b,
                    "%s: t=%.3f s: error: another node is live as user '%s'; this node stops "
                    "coupling and the peer refuses both until one of them stops",
                    u, e.t_s, u);
      return b;
    case LoopEventKind::kContactLost:
      std::snprintf(b, sizeof b,
                    "%s: t=%.3f s: vr_server lost (no Contact for %.0f ms): contact forces fade; "
                    "drilling continues on its own depth integration",
                    u, e.t_s, c.contact_timeout_ms);
      return b;
    case LoopEventKind::kContactBack:
      if (e.detail == 0) return "";
      std::snprintf(b, sizeof b, "%s: t=%.3f s: vr_server back: contacts fresh again", u, e.t_s);
      return b;
    case LoopEventKind::kContactNeverSeen:
      std::snprintf(b, sizeof b,
                    "%s: warning: no Contact from vr_server after %.1f s: is vr_server running "
                    "on the same --domain?",
                    u, c.absent_warning_s);
      return b;
    case LoopEventKind::kSceneEvent:
      return "";
    case LoopEventKind::kTrialStart:
      std::snprintf(b, sizeof b, "%s: trial %u started", u, e.trial);
      return b;
    case LoopEventKind::kStrategySwitch: {
      const auto& names = training::StrategyNames();
      std::snprintf(b, sizeof b, "%s: t=%.3f s: strategy %s", u, e.t_s,
                    e.detail < names.size() ? names[e.detail].c_str() : "?");
      return b;
    }
    case LoopEventKind::kTrialStop:
    case LoopEventKind::kModelPause:
    case LoopEventKind::kModelPlay:
    case LoopEventKind::kCueSent:
      return "";
  }
  return "";
}

EventReporter::EventReporter(HapticLoop& loop, transport::Participant* participant, std::FILE* out)
    : loop_(loop), out_(out) {
  if (participant) {
    writer_ = std::make_unique<transport::Writer<core::TrialEventMsg>>(*participant,
                                                                       transport::kTrialEventTopic);
    if (!loop.config().peer.empty()) {
      cue_writer_ =
          std::make_unique<transport::Writer<core::CueMsg>>(*participant, transport::kCueTopic);
    }
  }
  msg_.user_name = core::MakeName(loop.config().user);
  cue_.target_user = core::MakeName(loop.config().peer);
  cue_.kind = core::CueKind::kVerbal;
}

EventReporter::~EventReporter() { Stop(); }

void EventReporter::Start() {
  thread_ = std::thread([this] {
    while (!stop_.load()) {
      Drain();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
}

void EventReporter::Stop() {
  if (stopped_) return;
  stopped_ = true;
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  Drain();
}

void EventReporter::Drain() {
  LoopEvent e;
  while (loop_.events().TryPop(e)) {
    if (out_) {
      const std::string line = DescribeEvent(e, loop_.config());
      if (!line.empty()) {
        std::fprintf(out_, "haptic_node: %s\n", line.c_str());
        std::fflush(out_);
        printed_.fetch_add(1);
      }
    }
    if (e.kind == LoopEventKind::kCueSent && cue_writer_) {
      ++cue_.sequence_number;
      cue_.send_time_ns = core::MonotonicNs();
      cue_.code = static_cast<uint32_t>(e.detail);
      cue_.intensity = 1.0;
      core::SetText(cue_.text, training::CueText(cue_.code));
      if (cue_writer_->Write(cue_)) cues_sent_.fetch_add(1);
      continue;
    }
    const auto kind = TrialEventKindOf(e);
    if (!writer_ || !kind) continue;
    Publish(*kind, e);
    // The end point is both T_simstop and its own event kind.
    if (*kind == core::TrialEventKind::kSimStop) Publish(core::TrialEventKind::kEndPoint, e);
  }
}

void EventReporter::Publish(core::TrialEventKind kind, const LoopEvent& e) {
  ++msg_.sequence_number;
  msg_.send_time_ns = core::MonotonicNs();
  msg_.kind = kind;
  msg_.trial = e.trial;
  msg_.trial_time = e.t_s;
  msg_.position = {e.position[0], e.position[1], e.position[2]};
  msg_.force = e.force_N;
  msg_.sample_sequence = e.sequence;
  if (writer_->Write(msg_)) published_.fetch_add(1);
}

}  // namespace hvt::haptics
