// Faults in the loop (safety issue): a lost, restarted or duplicated peer and a lost vr_server,
// on the in-process transport with the loops driven tick by tick (1 tick = 1 ms of loop time).
#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <vector>

#include "hvt/core/clock.hpp"
#include "hvt/device/simulated_display.hpp"
#include "hvt/haptics/event_reporter.hpp"
#include "hvt/haptics/haptic_loop.hpp"
#include "hvt/scenes/factory.hpp"

namespace hvt::haptics {
namespace {

constexpr int64_t kTick = 1'000'000;

scenes::DeviceLimits SceneDevice(const device::SimulatedDisplayConfig& dc) {
  scenes::DeviceLimits sd;
  sd.b_md_Nspm = dc.kd_Ns_per_m;
  sd.max_force_N = dc.limits.max_force_N;
  sd.max_velocity_mps = dc.limits.max_velocity_mps;
  sd.moving_mass_kg = dc.mass_kg;
  return sd;
}

/// One user's node: device, scene and loop on a shared in-process participant.
struct Node {
  Node(transport::Participant& part, const std::string& user, const std::string& peer,
       const std::string& scene, const std::string& op, int scene_user) {
    dc.human = device::ParseOperator(op);
    dev = std::make_unique<device::SimulatedDisplay>(dc);
    nlohmann::json cfg = scenes::DefaultSceneConfig(scene);
    if (scenes::IsTwoUserScene(scene)) cfg["user"] = scene_user;
    this->scene = scenes::MakeScene(scene, cfg, SceneDevice(dc));
    HapticLoopConfig c;
    c.user = user;
    c.peer = peer;
    c.warmup_ticks = 10;
    c.publish = HapticLoopConfig::Publish::kInline;
    c.absent_warning_s = 0.5;
    c.scene_device = SceneDevice(dc);
    loop = std::make_unique<HapticLoop>(c, part, *dev, *this->scene);
  }
  /// Pops the records and events of the last ticks.
  void Collect() {
    TickRecord r;
    while (loop->record().TryPop(r)) records.push_back(r);
    LoopEvent e;
    while (loop->events().TryPop(e)) events.push_back(e);
  }
  bool Saw(LoopEventKind k) const {
    for (const auto& e : events) {
      if (e.kind == k) return true;
    }
    return false;
  }
  device::SimulatedDisplayConfig dc;
  std::unique_ptr<device::SimulatedDisplay> dev;
  std::unique_ptr<scenes::Scene> scene;
  std::unique_ptr<HapticLoop> loop;
  std::vector<TickRecord> records;
  std::vector<LoopEvent> events;
};

double Norm3(const double (&v)[3]) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

struct SpringPair {
  explicit SpringPair(int domain, const std::string& scene = "spring",
                      const std::string& trainer_op = "track:to=0.05,speed=0.05,axis=x",
                      const std::string& student_op = "track:to=0,speed=0.01,axis=x") {
    transport::TransportConfig c;
    c.vendor = transport::Vendor::kInProcess;
    c.domain_id = domain;
    part = transport::CreateParticipant(c);
    student = std::make_unique<Node>(*part, "student", "trainer", scene, student_op, 1);
    trainer = std::make_unique<Node>(*part, "trainer", "student", scene, trainer_op, 2);
    t = core::MonotonicNs();
  }
  void Run(int ticks, bool trainer_alive = true) {
    for (int i = 0; i < ticks; ++i) {
      t += kTick;
      if (trainer_alive && trainer) trainer->loop->Tick(t);
      student->loop->Tick(t);
    }
    student->Collect();
    if (trainer) trainer->Collect();
  }
  std::unique_ptr<transport::Participant> part;
  std::unique_ptr<Node> student, trainer;
  int64_t t = 0;
};

TEST(Faults, LostPeerIsDetectedWithinTheTimeoutAndItsForceRampsToZeroWithin50ms) {
  SpringPair p(301);
  p.Run(1500);
  ASSERT_FALSE(p.student->records.empty());
  const TickRecord before = p.student->records.back();
  ASSERT_EQ(before.peer_valid, 1);
  ASSERT_GT(Norm3(before.f_peer), 1.0) << "the trainer's pull must be felt before the fault";
  const size_t kill_at = p.student->records.size();  // the trainer's node dies here
  p.Run(200, /*trainer_alive=*/false);

  size_t detect = 0, zero = 0;
  double prev = Norm3(before.f_peer);
  for (size_t i = kill_at; i < p.student->records.size(); ++i) {
    const TickRecord& r = p.student->records[i];
    if (!detect && r.peer_valid == 0) detect = i - kill_at + 1;
    const double f = Norm3(r.f_peer);
    if (detect) {
      EXPECT_LE(f, prev + 0.5) << "force grew after detection, tick " << i - kill_at;
    }
    if (detect && !zero && f == 0.0) zero = i - kill_at + 1;
    prev = f;
  }
  ASSERT_GT(detect, 0u);
  EXPECT_LE(detect, 21u) << "loss detected after the 20 ms peer timeout";
  ASSERT_GT(zero, 0u);
  EXPECT_LE(zero - detect, 50u) << "peer-dependent force must reach zero ≤ 50 ms after detection";
  EXPECT_TRUE(p.student->Saw(LoopEventKind::kPeerLost));
  EXPECT_EQ(p.student->records.back().peer_gain, 0.0);
}

TEST(Faults, ReturningPeerIsRampedBackInWithoutAStep) {
  SpringPair p(302);
  p.Run(1000);
  p.Run(200, false);
  ASSERT_EQ(p.student->records.back().peer_gain, 0.0);
  const size_t back_at = p.student->records.size();
  p.Run(600);
  double max_step = 0.0;
  for (size_t i = back_at + 1; i < p.student->records.size(); ++i) {
    max_step =
        std::max(max_step, p.student->records[i].peer_gain - p.student->records[i - 1].peer_gain);
  }
  EXPECT_LE(max_step, 1.0 / 250.0 + 1e-9) << "gain rises at most 1/250 per tick (250 ms ramp)";
  EXPECT_EQ(p.student->records.back().peer_gain, 1.0);
  EXPECT_TRUE(p.student->Saw(LoopEventKind::kPeerBack));
}

TEST(Faults, RestartedPeerIsAcceptedWithin100ms) {
  SpringPair p(303);
  p.Run(1000);
  p.Run(100, false);
  p.trainer.reset();  // the old process is gone
  // A restart takes real time; the tracker needs the old incarnation's samples to be old.
  std::this_thread::sleep_for(std::chrono::milliseconds(80));
  p.trainer = std::make_unique<Node>(*p.part, "trainer", "student", "spring",
                                     "track:to=0.05,speed=0.05,axis=x", 2);
  const size_t restart_at = p.student->records.size();
  p.Run(300);
  size_t resumed = 0;
  for (size_t i = restart_at; i < p.student->records.size(); ++i) {
    if (p.student->records[i].peer_valid) {
      resumed = i - restart_at + 1;
      break;
    }
  }
  ASSERT_GT(resumed, 0u);
  EXPECT_LE(resumed, 100u);
  const auto& rej = p.student->loop->stats().rejected;
  EXPECT_EQ(rej[static_cast<size_t>(Rejection::kSequenceBackwards)].load(), 0u);
  EXPECT_EQ(p.student->loop->StatsJson()["peer_restarts"], 1u);
  EXPECT_TRUE(p.student->Saw(LoopEventKind::kPeerRestarted));
}

/// Largest change of the commanded display force between two consecutive ticks from `from`
/// on, within `ticks` records [N].
double MaxStep(const std::vector<TickRecord>& rec, size_t from, size_t ticks) {
  double m = 0.0;
  for (size_t i = std::max<size_t>(from, 1); i < rec.size() && i < from + ticks; ++i) {
    double sq = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double d = rec[i].f_render[k] - rec[i - 1].f_render[k];
      sq += d * d;
    }
    m = std::max(m, std::sqrt(sq));
  }
  return m;
}

size_t FirstValidFrom(const std::vector<TickRecord>& rec, size_t from) {
  for (size_t i = from; i < rec.size(); ++i) {
    if (rec[i].peer_valid) return i;
  }
  return rec.size();
}

// A stalled trainer (its loop and its samples stop for 200 ms, as under SIGSTOP) comes back
// with its energy counters where they were: the student re-bases its passivity budget and the
// force comes back without a step.
TEST(Faults, StalledPeerReturnsWithARebasedBudgetAndNoForceStep) {
  SpringPair p(309);
  p.Run(2500);
  ASSERT_GT(Norm3(p.student->records.back().f_render), 1.0) << "no pull before the stall";
  p.Run(200, /*trainer_alive=*/false);
  ASSERT_EQ(p.student->records.back().peer_gain, 0.0);
  const size_t stall_end = p.student->records.size();
  p.Run(3000);
  const size_t back = FirstValidFrom(p.student->records, stall_end);
  ASSERT_LT(back, p.student->records.size());
  EXPECT_EQ(p.student->loop->StatsJson()["tdpa"]["rebases"], 1u);
  EXPECT_LE(MaxStep(p.student->records, back, 3000), 1.0);
  EXPECT_GT(Norm3(p.student->records.back().f_render), 1.0) << "coupled again";
}

// A restarted trainer (a new incarnation whose energy counters start again at 0): the student
// re-bases on the new incarnation instead of losing the old one's credit at once.
TEST(Faults, RestartedPeerIsCoupledWithARebasedBudgetAndNoForceStep) {
  SpringPair p(310);
  p.Run(2500);
  ASSERT_GT(p.student->loop->tdpa().peer_energy_in_J(), 0.01) << "the trainer put energy in";
  p.Run(100, false);
  p.trainer.reset();
  std::this_thread::sleep_for(std::chrono::milliseconds(80));
  p.trainer = std::make_unique<Node>(*p.part, "trainer", "student", "spring",
                                     "track:to=0.05,speed=0.05,axis=x", 2);
  const size_t restart_at = p.student->records.size();
  p.Run(3000);
  const size_t back = FirstValidFrom(p.student->records, restart_at);
  ASSERT_LT(back, p.student->records.size());
  EXPECT_EQ(p.student->loop->StatsJson()["tdpa"]["rebases"], 1u);
  EXPECT_LE(MaxStep(p.student->records, back, 3000), 1.0);
  EXPECT_GT(Norm3(p.student->records.back().f_render), 1.0) << "coupled again";
}

// The end of a duplicate: the trainer pulled 5 cm while the student refused both twins, so
// the spring is stretched when the student couples again; the force must ramp back in without
// a step. (The half-share variant of the re-base, 2.6 N in one tick with Fast DDS processes,
// passes here too: the process test Faults.FastDdsPair… is the one that caught it.)
TEST(Faults, PeerBackAfterADuplicateIsCoupledWithoutAForceStep) {
  SpringPair p(311);
  p.Run(300);
  {
    Node twin(*p.part, "trainer", "student", "spring", "idle", 2);
    for (int i = 0; i < 1500; ++i) {
      p.t += kTick;
      p.trainer->loop->Tick(p.t);
      twin.loop->Tick(p.t);
      p.student->loop->Tick(p.t);
    }
  }
  p.student->Collect();
  ASSERT_TRUE(p.student->Saw(LoopEventKind::kPeerDuplicate));
  ASSERT_EQ(p.student->records.back().peer_gain, 0.0);
  // The duplicate hold runs on the samples' arrival clock (real time).
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  const size_t end_at = p.student->records.size();
  p.Run(3500);
  const size_t back = FirstValidFrom(p.student->records, end_at);
  ASSERT_LT(back, p.student->records.size());
  EXPECT_GE(p.student->loop->StatsJson()["tdpa"]["rebases"], 1u);
  EXPECT_GT(p.student->records[back].peer_p[0], 0.02) << "the trainer pulled meanwhile";
  EXPECT_LE(MaxStep(p.student->records, back, 3000), 1.0);
}

TEST(Faults, TwoNodesUnderThePeersNameAreRefusedAndReported) {
  SpringPair p(304);
  p.Run(500);
  Node twin(*p.part, "trainer", "student", "spring", "idle", 2);
  for (int i = 0; i < 300; ++i) {
    p.t += kTick;
    p.trainer->loop->Tick(p.t);
    twin.loop->Tick(p.t);
    p.student->loop->Tick(p.t);
  }
  p.student->Collect();
  EXPECT_TRUE(p.student->Saw(LoopEventKind::kPeerDuplicate));
  EXPECT_GT(
      p.student->loop->stats().rejected[static_cast<size_t>(Rejection::kDuplicateUser)].load(), 0u);
  EXPECT_EQ(p.student->records.back().peer_valid, 0);
  EXPECT_EQ(p.student->records.back().peer_gain, 0.0);
  // Each twin also sees the other under its own name.
  twin.Collect();
  p.trainer->Collect();
  EXPECT_TRUE(twin.Saw(LoopEventKind::kNameClash) || p.trainer->Saw(LoopEventKind::kNameClash));
}

TEST(Faults, APeerThatNeverAppearsIsReported) {
  transport::TransportConfig c;
  c.vendor = transport::Vendor::kInProcess;
  c.domain_id = 305;
  auto part = transport::CreateParticipant(c);
  Node n(*part, "student", "nobody", "spring", "idle", 1);
  int64_t t = core::MonotonicNs();
  for (int i = 0; i < 600; ++i) n.loop->Tick(t += kTick);
  n.Collect();
  EXPECT_TRUE(n.Saw(LoopEventKind::kPeerNeverSeen));
  EXPECT_EQ(n.records.back().peer_gain, 0.0);
}

TEST(Faults, LoadSceneWithALostPeerStaysBounded) {
  // The trainer pushes the load sideways; then its node dies with that force frozen.
  SpringPair p(306, "load", "force:force=20,ramp=0.2,axis=y", "idle");
  p.Run(1000);
  const size_t kill_at = p.student->records.size();
  p.Run(3000, false);
  const TickRecord& at_kill = p.student->records[kill_at];
  double max_move = 0.0;
  for (size_t i = kill_at + 80; i < p.student->records.size(); ++i) {
    const auto& r = p.student->records[i];
    EXPECT_EQ(Norm3(r.f_peer), 0.0) << "tick " << i - kill_at;
    max_move = std::max(max_move, std::abs(r.p[1] - at_kill.p[1]));
  }
  EXPECT_LT(max_move, 0.02) << "the student's device kept moving after the trainer died";
}

TEST(Faults, StaleContactIsNotFreshAndVrServerLossIsReported) {
  transport::TransportConfig c;
  c.vendor = transport::Vendor::kInProcess;
  c.domain_id = 307;
  auto part = transport::CreateParticipant(c);
  Node n(*part, "student", "", "drilling", "idle", 1);
  transport::Writer<core::ContactMsg> vr(*part, transport::kContactTopic);
  core::ContactMsg contact;
  contact.user_id = core::UserId("student");
  int64_t t = core::MonotonicNs();
  for (int i = 0; i < 200; ++i) {
    contact.send_time_ns = core::MonotonicNs();
    ASSERT_TRUE(vr.Write(contact));
    n.loop->Tick(t += kTick);
  }
  for (int i = 0; i < 100; ++i) n.loop->Tick(t += kTick);  // vr_server died
  n.Collect();
  EXPECT_TRUE(n.Saw(LoopEventKind::kContactLost));
  EXPECT_EQ(n.records[150].contact_fresh, 1);
  EXPECT_EQ(n.records.back().contact_fresh, 0);
  for (int i = 0; i < 50; ++i) {  // vr_server restarted
    ASSERT_TRUE(vr.Write(contact));
    n.loop->Tick(t += kTick);
  }
  n.Collect();
  EXPECT_TRUE(n.Saw(LoopEventKind::kContactBack));
  EXPECT_EQ(n.records.back().contact_fresh, 1);
}

TEST(Faults, EventReporterPublishesFaultsAsTrialEvents) {
  SpringPair p(308);
  transport::QueueReader<core::TrialEventMsg> events(*p.part, transport::kTrialEventTopic);
  EventReporter reporter(*p.student->loop, p.part.get(), nullptr);
  for (int i = 0; i < 600; ++i) {  // ticks only: the reporter is the events' one consumer
    p.t += kTick;
    if (i < 500) p.trainer->loop->Tick(p.t);
    p.student->loop->Tick(p.t);
  }
  reporter.Stop();
  EXPECT_GE(reporter.published(), 1u);
  bool lost = false;
  while (auto e = events.TryPop()) {
    if (e->kind == core::TrialEventKind::kPeerLost && core::NameView(e->user_name) == "student")
      lost = true;
  }
  EXPECT_TRUE(lost);
}

}  // namespace
}  // namespace hvt::haptics
