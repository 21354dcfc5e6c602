// Integration probe: publishes one sample of every message type with values derived from
// its own name, receives the peer's, and checks every field that crossed the wire.
// Two probes, one per vendor, prove that Fast DDS and Cyclone DDS interoperate over RTPS.
//   transport_probe --dds fastdds --name A --peer B [--timeout 20]
// Exit 0 when every type arrived intact from the peer and the peer confirmed the same.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "hvt/core/clock.hpp"
#include "hvt/core/error.hpp"
#include "hvt/core/messages.hpp"
#include "hvt/transport/typed.hpp"

using namespace hvt;
using namespace hvt::core;

namespace {

double Seed(std::string_view name) { return static_cast<double>(UserId(name) % 1000) / 7.0; }

HapticStateMsg MakeHapticState(std::string_view name, bool done = false) {
  HapticStateMsg m;
  const double s = Seed(name);
  m.user_id = UserId(name);
  m.user_name = MakeName(name);
  m.role = WireRole::kTrainer;
  m.device_mode = WireDeviceMode::kAdmittance;
  m.sequence_number = 42;
  m.send_time_ns = MonotonicNs();
  m.position = {s, s + 1, s + 2};
  m.orientation = {0.5, 0.5, 0.5, 0.5};
  m.linear_velocity = {-s, 0.25, 1e-9};
  m.measured_force = {1.5, -2.5, s * 3};
  m.commanded_force = {7, 8, 9};
  m.passivity_energy = s / 3;
  m.scene_state = done ? 1 : 0;
  m.peer_sequence = 7;
  m.padding_bytes = 100;
  m.progress = 0.0125;
  m.indicator_force = 41.5;
  m.force_indicator = 2;
  m.acoustic_cue = 3;
  m.end_position_warning = true;
  m.scene_events = 5;
  m.deflection = {1e-4, -2e-4, 3e-4};
  m.incarnation = 0x8badf00ddeadbeefull;
  m.coupling_energy_in = 1.25;
  m.coupling_energy_out = 0.75;
  m.vendor = 2;
  m.strategy = 7;
  return m;
}
bool CheckHapticStateFields(const HapticStateMsg& m, std::string_view peer) {
  const HapticStateMsg e = MakeHapticState(peer, false);
  return m.user_id == e.user_id && NameView(m.user_name) == peer && m.role == e.role &&
         m.device_mode == e.device_mode && m.sequence_number == 42 && m.position == e.position &&
         m.orientation == e.orientation && m.linear_velocity == e.linear_velocity &&
         m.measured_force == e.measured_force && m.commanded_force == e.commanded_force &&
         m.passivity_energy == e.passivity_energy && m.peer_sequence == 7 &&
         m.padding_bytes == 100 && m.progress == 0.0125 && m.indicator_force == 41.5 &&
         m.force_indicator == 2 && m.acoustic_cue == 3 && m.end_position_warning &&
         m.scene_events == 5 && m.deflection == e.deflection && m.incarnation == e.incarnation &&
         m.coupling_energy_in == 1.25 && m.coupling_energy_out == 0.75 && m.vendor == 2 &&
         m.strategy == 7;
}
bool CheckHapticState(const HapticStateMsg& m, std::string_view peer) {
  return NameView(m.user_name) == peer && CheckHapticStateFields(m, peer);
}
ContactMsg MakeContact(std::string_view name) {
  ContactMsg c;
  c.user_id = UserId(name);
  c.in_contact = true;
  c.object_id = 3;
  c.entry_point = {0.1, 0.2, Seed(name)};
  c.normal = {0, 1, 0};
  c.depth = 0.0125;
  c.pose_sequence = 99;
  return c;
}
bool CheckContact(const ContactMsg& c, std::string_view peer) {
  const ContactMsg e = MakeContact(peer);
  return c.user_id == e.user_id && c.in_contact && c.object_id == 3 &&
         c.entry_point == e.entry_point && c.normal == e.normal && c.depth == e.depth &&
         c.pose_sequence == 99;
}
SceneStateMsg MakeSceneState(std::string_view name) {
  SceneStateMsg s;
  s.sequence_number = 5;
  s.scene_name = MakeName(name);
  s.object_count = 2;
  s.objects[1].object_id = 11;
  s.objects[1].position = {1, 2, 3};
  s.user_count = 1;
  s.users[0] = MakeHapticState(name, false);
  s.users[0].padding_bytes = 0;
  return s;
}
bool CheckSceneState(const SceneStateMsg& s, std::string_view peer) {
  return NameView(s.scene_name) == peer && s.sequence_number == 5 && s.object_count == 2 &&
         s.objects[1].object_id == 11 && s.objects[1].position == Vec3{1, 2, 3} &&
         s.user_count == 1 && NameView(s.users[0].user_name) == peer &&
         s.users[0].position == MakeHapticState(peer, false).position;
}
TrainingCommandMsg MakeTrainingCommand(std::string_view name) {
  TrainingCommandMsg c;
  c.sequence_number = 8;
  c.kind = CommandKind::kSetStrategy;
  c.target_user = MakeName(name);
  c.scenario = MakeName("drilling");
  c.strategy = MakeName("fvl");
  SetText(c.parameter, "gamma");
  c.value = -0.75;
  c.trial = 12;
  SetText(c.text, std::string("model path for ") + std::string(name) + " with a long text");
  return c;
}
bool CheckTrainingCommand(const TrainingCommandMsg& c, std::string_view peer) {
  return c.sequence_number == 8 && c.kind == CommandKind::kSetStrategy &&
         NameView(c.target_user) == peer && NameView(c.scenario) == "drilling" &&
         NameView(c.strategy) == "fvl" && TextView(c.parameter) == "gamma" && c.value == -0.75 &&
         c.trial == 12 &&
         TextView(c.text) ==
             std::string("model path for ") + std::string(peer) + " with a long text";
}
CueMsg MakeCue(std::string_view name) {
  CueMsg c;
  c.target_user = MakeName(name);
  c.kind = CueKind::kAcoustic;
  c.code = 3;
  c.intensity = 0.5;
  SetText(c.text, "apply less force");
  return c;
}
bool CheckCue(const CueMsg& c, std::string_view peer) {
  return NameView(c.target_user) == peer && c.kind == CueKind::kAcoustic && c.code == 3 &&
         c.intensity == 0.5 && TextView(c.text) == "apply less force";
}
TrialEventMsg MakeTrialEvent(std::string_view name) {
  TrialEventMsg e;
  e.user_name = MakeName(name);
  e.trial = 4;
  e.kind = TrialEventKind::kDrillStart;
  e.trial_time = 3.25;
  e.position = {0, 0, 0.153};
  e.force = 37.5;
  return e;
}
bool CheckTrialEvent(const TrialEventMsg& e, std::string_view peer) {
  return NameView(e.user_name) == peer && e.trial == 4 && e.kind == TrialEventKind::kDrillStart &&
         e.trial_time == 3.25 && e.position == Vec3{0, 0, 0.153} && e.force == 37.5;
}
TrialResultMsg MakeTrialResult(std::string_view name) {
  TrialResultMsg r;
  r.user_name = MakeName(name);
  r.trial = 9;
  r.success = true;
  r.skill_level = 91.5;
  r.features = {1, 2, 3, 4, 5, 6, 7};
  r.distance = 0.125;
  return r;
}
bool CheckTrialResult(const TrialResultMsg& r, std::string_view peer) {
  return NameView(r.user_name) == peer && r.trial == 9 && r.success && r.skill_level == 91.5 &&
         r.features == std::array<double, 7>{1, 2, 3, 4, 5, 6, 7} && r.distance == 0.125;
}

template <class T>
struct Probe {
  Probe(transport::Participant& p, const transport::TopicSpec& t,
        bool (*check)(const T&, std::string_view), std::string peer)
      : writer(p, t), peer_name(std::move(peer)) {
    reader = std::make_unique<transport::LatestReader<T>>(p, t, [this, check](const T& s, int64_t) {
      if (check(s, peer_name)) ok.store(true);
      return true;
    });
  }
  transport::Writer<T> writer;
  std::string peer_name;
  std::atomic<bool> ok{false};
  std::unique_ptr<transport::LatestReader<T>> reader;
};

// One probe per row of the message-type table (transport/topics.hpp): a new type is probed
// once it has its Make<Name> and Check<Name>.
struct Probes {
  Probes(transport::Participant& p, const std::string& peer)
      :
#define HVT_PROBE_INIT(N, T_, Q_) N(p, transport::k##N##Topic, Check##N, peer),
        HVT_MESSAGE_TYPES(HVT_PROBE_INIT)
#undef HVT_PROBE_INIT
            peer_name(peer) {
  }
#define HVT_PROBE_MEMBER(N, T_, Q_) Probe<N##Msg> N;
  HVT_MESSAGE_TYPES(HVT_PROBE_MEMBER)
#undef HVT_PROBE_MEMBER
  std::string peer_name;
  uint64_t writes_failed = 0;  // writes a writer did not take (printed with the summary)

  void WriteAll(std::string_view name, bool done) {
    writes_failed += !HapticState.writer.Write(MakeHapticState(name, done));
#define HVT_PROBE_WRITE(N, T_, Q_)                                          \
  if (transport::MessageType::k##N != transport::MessageType::kHapticState) \
    writes_failed += !N.writer.Write(Make##N(name));
    HVT_MESSAGE_TYPES(HVT_PROBE_WRITE)
#undef HVT_PROBE_WRITE
  }
  bool AllOk() const {
    return true
#define HVT_PROBE_OK(N, T_, Q_) &&N.ok.load()
        HVT_MESSAGE_TYPES(HVT_PROBE_OK)
#undef HVT_PROBE_OK
            ;
  }
  std::string Summary() const {
    std::string out;
#define HVT_PROBE_SUMMARY(N, T_, Q_) out += std::string(#N "=") + (N.ok.load() ? "1 " : "0 ");
    HVT_MESSAGE_TYPES(HVT_PROBE_SUMMARY)
#undef HVT_PROBE_SUMMARY
    return out;
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"transport_probe: exchange every message type with a peer probe"};
  std::string dds = "cyclonedds", name, peer;
  double timeout_s = 20;
  int domain = 0;
  app.add_option("--dds", dds, "fastdds|cyclonedds");
  app.add_option("--name", name, "own name")->required();
  app.add_option("--peer", peer, "peer's name")->required();
  app.add_option("--timeout", timeout_s, "seconds");
  app.add_option("--domain", domain, "DDS domain id");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return e.get_exit_code() == 0 ? app.exit(e) : (std::fprintf(stderr, "%s\n", e.what()), 2);
  }
  try {
    transport::TransportConfig cfg;
    cfg.vendor = transport::ParseVendor(dds);
    cfg.domain_id = domain;
    cfg.participant_name = "probe_" + name;
    auto part = transport::CreateParticipant(cfg);

    Probes probes(*part, peer);
    std::atomic<bool> peer_done{false};
    transport::LatestReader<HapticStateMsg> done_reader(
        *part, transport::kHapticStateTopic, [&](const HapticStateMsg& m, int64_t) {
          if (NameView(m.user_name) == peer && m.scene_state == 1) peer_done.store(true);
          return false;
        });

    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    bool self_done = false;
    auto linger_until = std::chrono::steady_clock::time_point::max();
    while (std::chrono::steady_clock::now() < deadline) {
      probes.WriteAll(name, self_done);
      self_done = probes.AllOk();
      if (self_done && peer_done && linger_until == std::chrono::steady_clock::time_point::max()) {
        linger_until = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
      }
      if (std::chrono::steady_clock::now() > linger_until) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::printf("%s(%s): %speer_done=%d writes_failed=%llu\n", name.c_str(), dds.c_str(),
                probes.Summary().c_str(), peer_done.load(),
                static_cast<unsigned long long>(probes.writes_failed));
    return self_done && peer_done ? 0 : 1;
  } catch (const InputError& e) {
    std::fprintf(stderr, "transport_probe: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "transport_probe: %s\n", e.what());
    return 1;
  }
}
