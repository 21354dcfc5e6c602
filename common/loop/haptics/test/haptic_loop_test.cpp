#include "hvt/haptics/haptic_loop.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <limits>
#include <thread>

#include "hvt/core/clock.hpp"
#include "hvt/core/error.hpp"
#include "hvt/device/simulated_display.hpp"
#include "hvt/rt/alloc_counter.hpp"
#include "hvt/scenes/free_space.hpp"
#include "hvt/scenes/wall.hpp"

namespace hvt::haptics {
namespace {

/// Free space that remembers what the loop handed it about the peer.
class PeerSpy final : public scenes::Scene {
 public:
  const char* Name() const noexcept override { return "spy"; }
  void Reset() noexcept override {}
  void Update(const scenes::SceneInput& in, scenes::SceneOutput& out) noexcept override {
    if (in.peer_valid) {
      last_peer_p = in.peer.p_W;
      last_peer_f = in.peer.f_meas_W;
      ++peer_updates;
    }
    out = scenes::SceneOutput{};
  }
  Eigen::Vector3d last_peer_p = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_peer_f = Eigen::Vector3d::Zero();
  int peer_updates = 0;
};

struct Pair {
  explicit Pair(int domain, bool inline_publish = true) {
    transport::TransportConfig c;
    c.vendor = transport::Vendor::kInProcess;
    c.domain_id = domain;
    part = transport::CreateParticipant(c);
    device::SimulatedDisplayConfig dc;
    dc.human = device::ParseOperator("sine:amplitude=3,frequency=0.5");
    dev_a = std::make_unique<device::SimulatedDisplay>(dc);
    dev_b = std::make_unique<device::SimulatedDisplay>(dc);
    HapticLoopConfig a;
    a.user = "trainer";
    a.peer = "student";
    a.role = core::WireRole::kTrainer;
    a.warmup_ticks = 10;
    a.publish =
        inline_publish ? HapticLoopConfig::Publish::kInline : HapticLoopConfig::Publish::kAuto;
    HapticLoopConfig b = a;
    b.user = "student";
    b.peer = "trainer";
    b.role = core::WireRole::kStudent;
    loop_a = std::make_unique<HapticLoop>(a, *part, *dev_a, scene_a);
    loop_b = std::make_unique<HapticLoop>(b, *part, *dev_b, spy_b);
    loop_a->StartPublisher();
    loop_b->StartPublisher();
  }
  void Run(int ticks) {
    int64_t t = core::MonotonicNs();
    for (int i = 0; i < ticks; ++i) {
      t += 1'000'000;
      loop_a->Tick(t);
      loop_b->Tick(t);
    }
  }
  std::unique_ptr<transport::Participant> part;
  std::unique_ptr<device::SimulatedDisplay> dev_a, dev_b;
  scenes::FreeSpaceScene scene_a;
  PeerSpy spy_b;
  std::unique_ptr<HapticLoop> loop_a, loop_b;
};

TEST(HapticLoop, PeersExchangeStateEveryTick) {
  Pair p(1);
  p.Run(500);
  EXPECT_EQ(p.loop_b->stats().received.load(), 500u);
  EXPECT_EQ(p.loop_b->stats().fresh, 500u);
  EXPECT_EQ(p.loop_a->stats().fresh, 499u);  // a ticks first: it sees b's sample one tick late
  EXPECT_EQ(p.loop_b->stats().lost.load(), 0u);
  EXPECT_EQ(p.loop_b->stats().TotalRejected(), 0u);
  EXPECT_GT(p.spy_b.peer_updates, 400);
}

TEST(HapticLoop, FreeSpaceDeviceFollowsTheOperator) {
  Pair p(2);
  p.Run(1000);  // 1 s of a 3 N, 0.5 Hz push through the minimum admittance
  core::ToolState s;
  p.dev_a->Read(s);
  EXPECT_GT(s.p_W.z(), 0.01);
}

TEST(HapticLoop, DefaultPublisherThreadDeliversState) {
  Pair p(5, /*inline_publish=*/false);
  for (int i = 0; i < 200 && p.loop_b->stats().received.load() < 50; ++i) {
    p.Run(1);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_GE(p.loop_b->stats().received.load(), 50u);
  EXPECT_EQ(p.loop_b->stats().TotalRejected(), 0u);
}

TEST(HapticLoop, LoopBodyNeverAllocatesAfterWarmup) {
  ASSERT_TRUE(rt::AllocCounter::Available());
  Pair p(3, /*inline_publish=*/false);
  p.Run(20);  // warm-up: first writes may size their buffers
  const uint64_t before = rt::AllocCounter::ArmedAllocations();
  rt::AllocCounter::ArmThisThread();
  p.Run(2000);
  rt::AllocCounter::DisarmThisThread();
  EXPECT_EQ(rt::AllocCounter::ArmedAllocations() - before, 0u);
}

TEST(HapticLoop, LoopBodyNeverAllocatesThroughAPeerLossAndReturn) {
  // The re-coupling path (link flush at the loss, budget re-base at the return) is loop code.
  ASSERT_TRUE(rt::AllocCounter::Available());
  Pair p(6);
  p.Run(20);
  const uint64_t before = rt::AllocCounter::ArmedAllocations();
  rt::AllocCounter::ArmThisThread();
  int64_t t = core::MonotonicNs();
  for (int i = 0; i < 1200; ++i) {
    t += 1'000'000;
    if (i < 500 || i >= 700) p.loop_a->Tick(t);  // the trainer stalls for 200 ticks
    p.loop_b->Tick(t);
  }
  rt::AllocCounter::DisarmThisThread();
  EXPECT_EQ(rt::AllocCounter::ArmedAllocations() - before, 0u);
  EXPECT_EQ(p.loop_b->StatsJson()["peer_losses"], 1u);
  EXPECT_EQ(p.loop_b->StatsJson()["tdpa"]["rebases"], 1u);
  // The stalled node itself counts its own stall (200 ms > the 20 ms peer timeout).
  EXPECT_EQ(p.loop_a->StatsJson()["self_stalls"], 1u);
  EXPECT_EQ(p.loop_b->StatsJson()["self_stalls"], 0u);
}

TEST(HapticLoop, AllocationGuardWouldCatchAnAllocation) {
  // The guard is live: an allocation inside the armed region is counted.
  const uint64_t before = rt::AllocCounter::ArmedAllocations();
  rt::AllocCounter::ArmThisThread();
  int* volatile leak = new int(1);
  rt::AllocCounter::DisarmThisThread();
  delete leak;
  EXPECT_EQ(rt::AllocCounter::ArmedAllocations() - before, 1u);
}

TEST(HapticLoop, InvalidPeerSamplesAreRejectedCountedAndNeverRendered) {
  Pair p(4);
  p.Run(10);
  const Eigen::Vector3d good_p = p.spy_b.last_peer_p;
  // An impostor publishes as "trainer" with poisoned values and sequence numbers.
  transport::Writer<core::HapticStateMsg> impostor(*p.part, transport::kHapticStateTopic);
  core::HapticStateMsg bad;
  bad.user_id = core::UserId("trainer");
  bad.user_name = core::MakeName("trainer");
  bad.incarnation = p.loop_a->incarnation();  // corrupted samples of the real peer
  bad.sequence_number = 1'000'000;
  bad.position = {std::numeric_limits<double>::quiet_NaN(), 0, 0};
  ASSERT_TRUE(impostor.Write(bad));
  bad.position = {0, 0, 0};
  bad.measured_force = {0, 0, 1e4};
  ASSERT_TRUE(impostor.Write(bad));
  bad.measured_force = {0, 0, 0};
  bad.position = {5, 0, 0};
  ASSERT_TRUE(impostor.Write(bad));
  bad.position = {0, 0, 0};
  bad.sequence_number = 1;  // backwards
  ASSERT_TRUE(impostor.Write(bad));
  const auto& st = p.loop_b->stats();
  EXPECT_EQ(st.rejected[static_cast<std::size_t>(Rejection::kNonFinite)].load(), 1u);
  EXPECT_EQ(st.rejected[static_cast<std::size_t>(Rejection::kForceLimit)].load(), 1u);
  EXPECT_EQ(st.rejected[static_cast<std::size_t>(Rejection::kWorkspace)].load(), 1u);
  EXPECT_EQ(st.rejected[static_cast<std::size_t>(Rejection::kSequenceBackwards)].load(), 1u);
  // A second node under the trainer's name (another incarnation) is a duplicate user.
  bad.incarnation = p.loop_a->incarnation() + 1;
  bad.sequence_number = 2'000'000;
  ASSERT_TRUE(impostor.Write(bad));
  EXPECT_EQ(st.rejected[static_cast<std::size_t>(Rejection::kDuplicateUser)].load(), 1u);
  // Tick b alone: no poisoned value reaches its scene or its device.
  int64_t t = core::MonotonicNs();
  for (int i = 0; i < 5; ++i) p.loop_b->Tick(t += 1'000'000);
  EXPECT_TRUE(p.spy_b.last_peer_p.allFinite());
  EXPECT_LT(p.spy_b.last_peer_f.norm(), 170.0);
  EXPECT_EQ(p.spy_b.last_peer_p, good_p);
  core::ToolState s;
  p.dev_b->Read(s);
  EXPECT_TRUE(s.p_W.allFinite());
}

TEST(HapticLoop, RejectsBadNames) {
  transport::TransportConfig c;
  c.vendor = transport::Vendor::kInProcess;
  auto part = transport::CreateParticipant(c);
  device::SimulatedDisplay dev(device::SimulatedDisplayConfig{});
  scenes::FreeSpaceScene scene;
  HapticLoopConfig cfg;
  cfg.user = "a";
  cfg.peer = "a";
  EXPECT_THROW(HapticLoop(cfg, *part, dev, scene), core::InputError);
  cfg.user = "a-name-that-is-far-too-long";
  cfg.peer = "";
  EXPECT_THROW(HapticLoop(cfg, *part, dev, scene), core::InputError);
}

// A state writer that, at its write number `at`, allocates (as Cyclone does in the first
// write after a reader matched) and signals a match event at write `signal_at` (0 = never).
class MatchingWriter final : public transport::RawWriter {
 public:
  MatchingWriter(std::unique_ptr<transport::RawWriter> inner, int at, int signal_at)
      : inner_(std::move(inner)), at_(at), signal_at_(signal_at) {}
  bool Write(const void* sample) noexcept override {
    ++writes_;
    if (writes_ == signal_at_) events_.fetch_add(1);
    if (writes_ == at_) {
      int* volatile p = new int(writes_);
      delete p;
    }
    return inner_->Write(sample);
  }
  bool RealtimeSafe() const noexcept override { return true; }
  int MatchedReaders() const override { return inner_->MatchedReaders(); }
  uint64_t MatchEvents() const noexcept override { return events_.load(); }

 private:
  std::unique_ptr<transport::RawWriter> inner_;
  int at_, signal_at_, writes_ = 0;
  std::atomic<uint64_t> events_{0};
};

class MatchingParticipant final : public transport::Participant {
 public:
  MatchingParticipant(int at, int signal_at) : at_(at), signal_at_(signal_at) {
    transport::TransportConfig c;
    c.vendor = transport::Vendor::kInProcess;
    c.domain_id = 40;
    inner_ = transport::CreateParticipant(c);
  }
  transport::Vendor vendor() const noexcept override { return inner_->vendor(); }
  std::unique_ptr<transport::RawWriter> CreateWriter(const transport::TopicSpec& topic,
                                                     const transport::EndpointOptions& o) override {
    auto w = inner_->CreateWriter(topic, o);
    if (std::string(topic.name) != transport::kHapticStateTopic.name) return w;
    return std::make_unique<MatchingWriter>(std::move(w), at_, signal_at_);
  }
  std::unique_ptr<transport::RawReader> CreateReader(const transport::TopicSpec& topic,
                                                     transport::SampleCallback cb,
                                                     const transport::EndpointOptions& o) override {
    return inner_->CreateReader(topic, std::move(cb), o);
  }

 private:
  std::unique_ptr<transport::Participant> inner_;
  int at_, signal_at_;
};

struct SoloAllocations {
  uint64_t loop_allocations, write_allocations, match_allocations;
  std::vector<std::string> sites;
};

/// Free space that allocates in its update number `at` (0 = never): the loop's own allocation.
class AllocatingScene final : public scenes::Scene {
 public:
  explicit AllocatingScene(int at) : at_(at) {}
  const char* Name() const noexcept override { return "allocating"; }
  void Reset() noexcept override {}
  void Update(const scenes::SceneInput&, scenes::SceneOutput& out) noexcept override {
    if (++updates_ == at_) {
      int* volatile p = new int(updates_);
      delete p;
    }
    out = scenes::SceneOutput{};
  }

 private:
  int at_, updates_ = 0;
};

SoloAllocations RunSolo(int write_allocates_at, int signal_at, int scene_allocates_at = 0) {
  MatchingParticipant part(write_allocates_at, signal_at);
  device::SimulatedDisplay dev(device::SimulatedDisplayConfig{});
  AllocatingScene scene(scene_allocates_at);
  HapticLoopConfig cfg;
  cfg.user = "solo";
  cfg.warmup_ticks = 10;
  cfg.duration_s = 0.4;
  cfg.publish = HapticLoopConfig::Publish::kInline;
  HapticLoop loop(cfg, part, dev, scene);
  loop.Start();
  loop.Join();
  const LoopStats& s = loop.stats();
  return {s.loop_allocations, s.write_allocations, s.match_allocations, s.loop_allocation_sites};
}

TEST(HapticLoop, AllocationsInsideTheVendorsWriteAreCountedApart) {
  ASSERT_TRUE(rt::AllocCounter::Available());
  // After a match event signalled before the write that allocates (the listener ran first)...
  SoloAllocations s = RunSolo(200, 200);
  EXPECT_EQ(s.write_allocations, 1u);
  EXPECT_EQ(s.match_allocations, 1u);
  EXPECT_EQ(s.loop_allocations, 0u);
  // ... or one write after it (the match was made before its listener ran).
  s = RunSolo(200, 201);
  EXPECT_EQ(s.match_allocations, 1u);
  EXPECT_EQ(s.loop_allocations, 0u);
  // Without a match (the vendor's pool grew): a write allocation, not a match one.
  s = RunSolo(200, 0);
  EXPECT_EQ(s.write_allocations, 1u);
  EXPECT_EQ(s.match_allocations, 0u);
  EXPECT_EQ(s.loop_allocations, 0u);
  EXPECT_FALSE(s.sites.empty());
  s = RunSolo(300, 200);  // long after the match's window (20 ticks)
  EXPECT_EQ(s.match_allocations, 0u);
  EXPECT_EQ(s.write_allocations, 1u);
}

TEST(HapticLoop, AnAllocationElsewhereInTheTickIsTheLoops) {
  ASSERT_TRUE(rt::AllocCounter::Available());
  SoloAllocations s = RunSolo(0, 200, 200);  // the scene allocates, next to a match event
  EXPECT_EQ(s.loop_allocations, 1u);
  EXPECT_EQ(s.write_allocations, 0u);
  EXPECT_EQ(s.match_allocations, 0u);
  ASSERT_FALSE(s.sites.empty());
}

// --virtual-coupling: a person pushing 10 N down onto a flat wall. Both ways the display
// comes to rest where the rendered force balances the hand's; with the coupling the wall is
// felt through the coupling spring in series, so the display sinks f/k_c deeper.
struct WallPush {
  double depth_m = 0, force_N = 0;
  uint64_t allocations = 0;
};
WallPush PushIntoAWall(bool virtual_coupling, int domain) {
  transport::TransportConfig tc;
  tc.vendor = transport::Vendor::kInProcess;
  tc.domain_id = domain;
  auto part = transport::CreateParticipant(tc);
  device::SimulatedDisplayConfig dc;
  dc.human = device::ParseOperator("force:force=10,axis=-z,ramp=0.2");
  device::SimulatedDisplay dev(dc);
  scenes::WallConfig wc;
  wc.step_heights_m = {0.0};
  wc.origin_W = {0, 0, -0.02};
  scenes::WallScene wall(wc, dc.limits);
  HapticLoopConfig c;
  c.user = "pusher";
  c.warmup_ticks = 10;
  c.publish = HapticLoopConfig::Publish::kInline;
  c.virtual_coupling = virtual_coupling;
  c.scene_device = dc.limits;
  HapticLoop loop(c, *part, dev, wall);
  rt::AllocCounter::ArmThisThread();
  const uint64_t before = rt::AllocCounter::ArmedAllocations();
  int64_t t = core::MonotonicNs();
  for (int i = 0; i < 4000; ++i) loop.Tick(t += 1'000'000);
  WallPush r;
  r.allocations = rt::AllocCounter::ArmedAllocations() - before;
  rt::AllocCounter::DisarmThisThread();
  core::ToolState s;
  dev.Read(s);
  r.depth_m = -0.01 - s.p_W.z();  // the sphere's (r = 1 cm) overlap with the wall at z = −2 cm
  TickRecord rec{}, last{};
  while (loop.record().TryPop(rec)) last = rec;
  r.force_N = last.f_d[2];  // the force rendered on the display (the coupling's, if on)
  return r;
}

TEST(HapticLoop, TheVirtualCouplingPutsItsSpringInSeriesWithAnImpedanceScene) {
  const WallPush plain = PushIntoAWall(false, 61);
  const WallPush coupled = PushIntoAWall(true, 62);
  const scenes::WallConfig wc;
  const scenes::CoupledProxyConfig pc;
  EXPECT_NEAR(plain.force_N, 10.0, 0.5);
  EXPECT_NEAR(coupled.force_N, 10.0, 0.5);
  EXPECT_NEAR(plain.depth_m, 10.0 / wc.k_s_Npm, 2e-4);
  EXPECT_NEAR(coupled.depth_m, 10.0 / wc.k_s_Npm + 10.0 / pc.coupling.k_Npm, 5e-4);
  EXPECT_EQ(plain.allocations, 0u);
  EXPECT_EQ(coupled.allocations, 0u);
}

TEST(HapticLoop, StopsAfterDuration) {
  transport::TransportConfig c;
  c.vendor = transport::Vendor::kInProcess;
  auto part = transport::CreateParticipant(c);
  device::SimulatedDisplay dev(device::SimulatedDisplayConfig{});
  scenes::FreeSpaceScene scene;
  HapticLoopConfig cfg;
  cfg.user = "solo";
  cfg.duration_s = 0.05;
  HapticLoop loop(cfg, *part, dev, scene);
  loop.Start();
  loop.Join();
  EXPECT_EQ(loop.stats().ticks, 50u);
}

}  // namespace
}  // namespace hvt::haptics

namespace hvt::haptics {
namespace {

/// Free space that raises a collision every tick (a scene whose tool never left the bone).
class AlwaysColliding final : public scenes::Scene {
 public:
  const char* Name() const noexcept override { return "colliding"; }
  void Reset() noexcept override {}
  void Update(const scenes::SceneInput&, scenes::SceneOutput& out) noexcept override {
    out = scenes::SceneOutput{};
    out.events = scenes::kEventCollision;
  }
};

TEST(HapticLoop, InASessionSceneEventsBelongToTheRunningTrialOnly) {
  transport::TransportConfig tc;
  tc.vendor = transport::Vendor::kInProcess;
  tc.domain_id = 731;
  auto part = transport::CreateParticipant(tc);
  device::SimulatedDisplayConfig dc;
  dc.human = device::ParseOperator("idle");
  device::SimulatedDisplay dev(dc);
  AlwaysColliding scene;
  HapticLoopConfig c;
  c.user = "student";
  c.warmup_ticks = 10;
  c.session = true;
  c.publish = HapticLoopConfig::Publish::kInline;
  HapticLoop loop(c, *part, dev, scene);
  int64_t t = core::MonotonicNs();
  auto run = [&](int n) {
    for (int i = 0; i < n; ++i) loop.Tick(t += 1'000'000);
  };
  auto scene_events = [&](uint32_t& trial) {
    int n = 0;
    LoopEvent e;
    while (loop.events().TryPop(e)) {
      if (e.kind != LoopEventKind::kSceneEvent) continue;
      ++n;
      trial = e.trial;
    }
    return n;
  };
  uint32_t trial = 0;
  run(100);
  EXPECT_EQ(scene_events(trial), 0) << "before the first trial";
  LoopControl start;
  start.kind = LoopControl::Kind::kStartTrial;
  start.trial = 1;
  ASSERT_TRUE(loop.control().TryPush(start));
  run(50);
  EXPECT_GE(scene_events(trial), 40);
  EXPECT_EQ(trial, 1u);
  LoopControl stop;
  stop.kind = LoopControl::Kind::kStopTrial;
  stop.trial = 1;
  ASSERT_TRUE(loop.control().TryPush(stop));
  run(2);
  scene_events(trial);  // the tick that applied the stop
  run(100);
  EXPECT_EQ(scene_events(trial), 0) << "between trials nothing is trial 1's";
}

}  // namespace
}  // namespace hvt::haptics
