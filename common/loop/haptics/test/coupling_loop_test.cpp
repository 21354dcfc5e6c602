// The loop's link shaper and coupling passivity controller (issue 10, part 4).
#include <gtest/gtest.h>

#include "hvt/core/error.hpp"
#include "hvt/device/simulated_display.hpp"
#include "hvt/haptics/haptic_loop.hpp"
#include "hvt/rt/alloc_counter.hpp"
#include "hvt/scenes/two_user.hpp"

namespace hvt::haptics {
namespace {

/// Remembers the first tick at which the loop handed it a peer state.
class FirstPeer final : public scenes::Scene {
 public:
  const char* Name() const noexcept override { return "first_peer"; }
  void Reset() noexcept override {}
  void Update(const scenes::SceneInput& in, scenes::SceneOutput& out) noexcept override {
    ++ticks;
    if (in.peer_valid && first_peer_tick < 0) first_peer_tick = ticks;
    out = scenes::SceneOutput{};
  }
  int ticks = 0;
  int first_peer_tick = -1;
};

struct Coupled {
  Coupled(int domain, const transport::LinkShaperConfig& link_b, scenes::Scene& scene_a,
          scenes::Scene& scene_b, bool tdpa = true,
          const char* op_a = "track:to=-0.1,speed=0.2,stiffness=800,damping=10,axis=x",
          const char* op_b = "track:to=0,stiffness=800,damping=10,axis=x") {
    transport::TransportConfig c;
    c.vendor = transport::Vendor::kInProcess;
    c.domain_id = domain;
    part = transport::CreateParticipant(c);
    device::SimulatedDisplayConfig dc;
    dc.human = device::ParseOperator(op_a);
    dev_a = std::make_unique<device::SimulatedDisplay>(dc);
    dc.human = device::ParseOperator(op_b);
    dev_b = std::make_unique<device::SimulatedDisplay>(dc);
    HapticLoopConfig a;
    a.user = "student";
    a.peer = "trainer";
    a.warmup_ticks = 50;
    a.publish = HapticLoopConfig::Publish::kInline;
    a.tdpa.enable = tdpa;
    HapticLoopConfig b = a;
    b.user = "trainer";
    b.peer = "student";
    b.role = core::WireRole::kTrainer;
    b.link = link_b;
    loop_a = std::make_unique<HapticLoop>(a, *part, *dev_a, scene_a);
    loop_b = std::make_unique<HapticLoop>(b, *part, *dev_b, scene_b);
  }
  void Run(int ticks) {
    for (int i = 0; i < ticks; ++i) {
      t += 1'000'000;
      loop_a->Tick(t);
      loop_b->Tick(t);
    }
  }
  int64_t t = 0;
  std::unique_ptr<transport::Participant> part;
  std::unique_ptr<device::SimulatedDisplay> dev_a, dev_b;
  std::unique_ptr<HapticLoop> loop_a, loop_b;
};

TEST(CouplingLoop, LinkDelayHoldsBackThePeerState) {
  FirstPeer a, b;
  transport::LinkShaperConfig link;
  link.delay_ms = 20.0;
  Coupled c(41, link, a, b);
  c.Run(100);
  EXPECT_EQ(a.first_peer_tick, 2);   // undelayed: b publishes first in tick 1, after a ran
  EXPECT_EQ(b.first_peer_tick, 21);  // 20 ms later
}

TEST(CouplingLoop, LinkLossIsCountedInTheStats) {
  FirstPeer a, b;
  transport::LinkShaperConfig link;
  link.loss = 0.1;
  Coupled c(42, link, a, b);
  c.Run(2000);
  const nlohmann::json j = c.loop_b->StatsJson();
  EXPECT_NEAR(j["link"]["dropped"].get<double>() / j["link"]["offered"].get<double>(), 0.1, 0.03);
}

TEST(CouplingLoop, SpringEnergiesArePublishedAndThePairStaysPassive) {
  scenes::PullSpringConfig s1, s2;
  s1.k_Npm = s2.k_Npm = 1000.0;
  s2.user = 2;
  scenes::PullSpringScene a(s1, scenes::DeviceLimits{}), b(s2, scenes::DeviceLimits{});
  transport::LinkShaperConfig link;
  link.delay_ms = 50.0;  // one way, on one side: round trip 50 ms
  Coupled c(43, link, a, b);
  double w_min = 0.0;
  for (int i = 0; i < 4000; ++i) {
    c.Run(1);
    const auto& ta = c.loop_a->tdpa();
    const auto& tb = c.loop_b->tdpa();
    w_min = std::min(w_min,
                     ta.energy_in_J() - ta.energy_out_J() + tb.energy_in_J() - tb.energy_out_J());
  }
  EXPECT_GT(c.loop_a->tdpa().energy_in_J(), 0.1);       // user 1 stretched the spring
  EXPECT_GT(c.loop_b->tdpa().peer_energy_in_J(), 0.1);  // … and user 2's node heard of it
  EXPECT_GT(w_min, -0.05);
}

TEST(CouplingLoop, CoupledLoopNeverAllocatesAfterWarmup) {
  ASSERT_TRUE(rt::AllocCounter::Available());
  scenes::PullSpringConfig s1, s2;
  s2.user = 2;
  scenes::PullSpringScene a(s1, scenes::DeviceLimits{}), b(s2, scenes::DeviceLimits{});
  transport::LinkShaperConfig link;
  link.delay_ms = 25.0;
  link.jitter_ms = 5.0;
  link.loss = 0.1;
  Coupled c(44, link, a, b);
  c.Run(100);
  const uint64_t before = rt::AllocCounter::ArmedAllocations();
  rt::AllocCounter::ArmThisThread();
  c.Run(1000);
  rt::AllocCounter::DisarmThisThread();
  EXPECT_EQ(rt::AllocCounter::ArmedAllocations() - before, 0u);
}

// Admittance port: both users let a 2 kg load down (5 N up each against 9.8 N of weight
// each). Lowering releases the load's potential energy, which the nodes hold as E_0 (half
// each), so the PC does not brake an ordinary lowering.
TEST(CouplingLoop, LoadIsLoweredFreelyWithinItsInitialEnergy) {
  double z_end[2] = {0.0, 0.0};
  double dissipated = 0.0;
  for (const bool tdpa : {false, true}) {
    scenes::LoadTransportConfig l1, l2;
    l2.user = 2;
    scenes::LoadTransportScene a(l1, scenes::DeviceLimits{}), b(l2, scenes::DeviceLimits{});
    const char* op = "force:force=5,ramp=0.1,axis=z";
    Coupled c(46 + (tdpa ? 1 : 0), transport::LinkShaperConfig{}, a, b, tdpa, op, op);
    c.Run(2000);
    core::ToolState st;
    c.dev_a->Read(st);
    z_end[tdpa ? 1 : 0] = st.p_W.z();
    if (tdpa) dissipated = c.loop_a->tdpa().dissipated_J() + c.loop_b->tdpa().dissipated_J();
  }
  EXPECT_LT(z_end[0], -0.05);              // it went down (≈ 4.8 cm/s)
  EXPECT_NEAR(z_end[1], z_end[0], 0.002);  // and TDPA did not brake it
  EXPECT_LT(dissipated, 0.01);
}

TEST(CouplingLoop, RejectsAnInvalidLinkNamingTheFlag) {
  FirstPeer a, b;
  transport::LinkShaperConfig link;
  link.loss = 2.0;
  try {
    Coupled c(45, link, a, b);
    ADD_FAILURE() << "accepted --link-loss 2";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--link-loss"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hvt::haptics
