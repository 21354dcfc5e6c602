// Every strategy's Apply/Reset, StrategyRunner Select/Apply/Reset, SetParameter and the
// TrainerModelDevice Read/Write allocate nothing: the counting allocator (hvt::alloc_counter)
// is armed around thousands of ticks of each, on both roles and both causalities.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hvt/rt/alloc_counter.hpp"
#include "hvt/training/reference_models.hpp"
#include "hvt/training/strategy.hpp"
#include "hvt/training/trainer_model_device.hpp"
#include "strategy_fixture.hpp"

namespace hvt::training {
namespace {

using rt::AllocCounter;

/// A varied input: forces around the band and across it, the peer moving, contact on/off.
void Vary(testing::Tick& t, int k, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double time = 1e-3 * k;
  t.scene.t_s = time;
  t.Forces(40.0 + 10.0 * std::sin(time) + n(rng), 40.0 + 8.0 * std::cos(0.7 * time) + n(rng));
  t.scene.peer.p_W = Eigen::Vector3d(0.0, 0.02 * std::sin(0.3 * time), 0.0);
  t.scene.peer_gain = k % 3000 < 2900 ? 1.0 : 0.5;
  if (k % 2000 < 1000) {
    t.Admittance(5.67e-6 * 1600.0);
  } else {
    t.Impedance(-40.0);
  }
}

TEST(NoAlloc, CounterIsLinked) { ASSERT_TRUE(AllocCounter::Available()); }

TEST(NoAlloc, EveryStrategyApplyAndResetAllocateNothing) {
  std::mt19937 rng(11);
  StrategyParams p;
  p.haptic = true;
  p.visual = false;
  for (const auto& name : StrategyNames()) {
    auto s = MakeStrategy(name);
    for (Role role : {Role::kStudent, Role::kTrainer}) {
      testing::Tick t(role);
      const uint64_t before = AllocCounter::ArmedAllocations();
      AllocCounter::ArmThisThread();
      for (int k = 0; k < 5000; ++k) {
        if (k == 2500) s->Reset();
        Vary(t, k, rng);
        t.fx = StrategyEffects{};
        s->Apply(p, t.in, t.out, t.fx);
      }
      AllocCounter::DisarmThisThread();
      EXPECT_EQ(AllocCounter::ArmedAllocations() - before, 0u) << name;
    }
  }
}

TEST(NoAlloc, RunnerSelectApplyResetAndSetParameterAllocateNothing) {
  std::mt19937 rng(12);
  StrategyParams p;
  StrategyRunner r("control", p);
  testing::Tick t(Role::kStudent);
  const int n = static_cast<int>(StrategyNames().size());
  int selected = 0, set = 0, refused = 0;
  const uint64_t before = AllocCounter::ArmedAllocations();
  AllocCounter::ArmThisThread();
  for (int k = 0; k < 20000; ++k) {
    if (k % 150 == 0) selected += r.Select((k / 150) % n, p);  // switches, some during a blend
    if (k % 5000 == 0) r.Reset();
    if (k % 1000 == 0) {
      set += SetParameter(p, "f_tol_N", 2.0 + (k / 1000) % 3);
      refused += !SetParameter(p, "no_such_name", 1.0);
      r.SetParams(p);
    }
    Vary(t, k, rng);
    t.fx = StrategyEffects{};
    r.Apply(t.in, t.out, t.fx);
  }
  AllocCounter::DisarmThisThread();
  EXPECT_EQ(AllocCounter::ArmedAllocations() - before, 0u);
  EXPECT_EQ(selected, 134);  // every k % 150 == 0 in [0, 20000)
  EXPECT_EQ(set, 20);
  EXPECT_EQ(refused, 20);
}

TEST(NoAlloc, TrainerModelDeviceReadWriteAllocateNothing) {
  for (const auto& model : {PushButtonTrainerModel(), DrillingTrainerModel()}) {
    TrainerModelDeviceConfig c;
    c.accept_non_passive = true;
    c.reference.t_s = {0.0, 1.0, 5.0};
    c.reference.v_mps = {0.0, 0.02, 0.01};
    TrainerModelDevice d(model, c);
    device::DeviceCommand cmd;
    core::ToolState s;
    const uint64_t before = AllocCounter::ArmedAllocations();
    AllocCounter::ArmThisThread();
    for (int k = 0; k < 10000; ++k) {
      cmd.shown.trial = 1 + k / 4000;
      cmd.shown.pause = k % 700 < 100;
      d.Write(cmd);
      d.Read(s);
    }
    AllocCounter::DisarmThisThread();
    EXPECT_EQ(AllocCounter::ArmedAllocations() - before, 0u);
  }
}

}  // namespace
}  // namespace hvt::training
