#include "hvt/coupling/tdpa.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "hvt/core/error.hpp"
#include "hvt/rt/alloc_counter.hpp"

namespace hvt::coupling {
namespace {

constexpr double kDt = 1e-3;
const Eigen::Vector3d kX = Eigen::Vector3d::UnitX();

TdpaConfig Off() {
  TdpaConfig c;
  c.enable = false;
  c.mode = TdpaMode::kShared;
  return c;
}
TdpaConfig Shared() {
  TdpaConfig c;
  c.mode = TdpaMode::kShared;
  return c;
}

TEST(CouplingTdpa, EnergyBookkeepingIsExact) {
  CouplingTdpa po(Off());
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  double in = 0.0, out = 0.0;
  for (int k = 0; k < 10000; ++k) {
    const Eigen::Vector3d f(5 * n(rng), 5 * n(rng), 5 * n(rng)), v(n(rng), n(rng), n(rng));
    const Eigen::Vector3d f_r = po.FilterForce(f, v, kDt);
    EXPECT_EQ(f_r, f);           // observer only
    const double p = -f.dot(v);  // power into the coupling
    (p >= 0 ? in : out) += std::abs(p) * kDt;
  }
  EXPECT_NEAR(po.energy_in_J(), in, 1e-9);
  EXPECT_NEAR(po.energy_out_J(), out, 1e-9);
  po.OnPeerEnergy(2.0, 0.5);
  EXPECT_NEAR(po.observed_J(), in - out + 1.5, 1e-9);
  EXPECT_EQ(po.dissipated_J(), 0.0);
}

TEST(CouplingTdpa, AdmittancePortBooksForceTimesVelocity) {
  CouplingTdpa po(Off());
  // The user pushes +x at 10 N and the coupling moves +x at 0.1 m/s: 1 W into the coupling.
  for (int k = 0; k < 1000; ++k) po.FilterVelocity(0.1 * kX, 10.0 * kX, kDt);
  EXPECT_NEAR(po.energy_in_J(), 1.0, 1e-12);
  for (int k = 0; k < 500; ++k) po.FilterVelocity(-0.1 * kX, 10.0 * kX, kDt);
  EXPECT_NEAR(po.energy_out_J(), 0.5, 1e-12);
}

TEST(CouplingTdpa, ControllerActsOnlyWhenTheObservedEnergyIsNegative) {
  CouplingTdpa pc(Shared());
  // 1 J in: the user stretches the spring (coupling force opposes the motion).
  for (int k = 0; k < 1000; ++k) pc.FilterForce(-10.0 * kX, 0.1 * kX, kDt);
  EXPECT_NEAR(pc.observed_J(), 1.0, 1e-12);
  // The spring gives back 0.9 J: within the budget, rendered unchanged.
  for (int k = 0; k < 900; ++k) {
    const Eigen::Vector3d f = pc.FilterForce(10.0 * kX, 0.1 * kX, kDt);
    EXPECT_EQ(f, 10.0 * kX);
    EXPECT_EQ(pc.alpha(), 0.0);
  }
  EXPECT_NEAR(pc.observed_J(), 0.1, 1e-9);
  EXPECT_EQ(pc.dissipated_J(), 0.0);
  // The next 0.2 J would overdraw: the PC damps and W stays at 0.
  for (int k = 0; k < 200; ++k) pc.FilterForce(10.0 * kX, 0.1 * kX, kDt);
  EXPECT_GT(pc.dissipated_J(), 0.0);
  EXPECT_NEAR(pc.observed_J(), 0.0, 1e-12);
}

TEST(CouplingTdpa, DissipatedEnergyEqualsTheDeficit) {
  for (TdpaMode mode : {TdpaMode::kShared, TdpaMode::kSplit}) {
    TdpaConfig c;
    c.mode = mode;
    CouplingTdpa pc(c), ref(c);  // ref: the same observer with the PC off
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    double deficit = 0.0, peer_in = 0.0;
    for (int k = 0; k < 20000; ++k) {
      const Eigen::Vector3d f = 20.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      const Eigen::Vector3d v = 0.2 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      if (k % 100 == 0) pc.OnPeerEnergy(peer_in += 0.002, 0.0);
      // Tentative budget: this tick's energy booked without the PC.
      const double p = -f.dot(v) * kDt;
      const double w_before = pc.observed_J();
      const double w_tentative =
          mode == TdpaMode::kShared || p < 0.0 ? w_before + p : w_before + c.own_share * p;
      const Eigen::Vector3d f_r = pc.FilterForce(f, v, kDt);
      const double a = pc.alpha();
      if (w_tentative >= 0.0) {
        EXPECT_EQ(a, 0.0);
        EXPECT_EQ(f_r, f);
      } else {
        deficit += -w_tentative;
        EXPECT_GT(a, 0.0);
        EXPECT_LE(a, pc.config().max_damping_Nspm);
        EXPECT_TRUE(f_r.isApprox(f - a * v));
        EXPECT_NEAR(pc.observed_J(), 0.0, 1e-12);  // not clamped at these velocities
      }
      EXPECT_GE(pc.observed_J(), -1e-12);
    }
    EXPECT_GT(deficit, 0.0);
    EXPECT_NEAR(pc.dissipated_J(), deficit, 1e-9);
  }
}

TEST(CouplingTdpa, SplitGivesBackOnlyItsShareOfItsOwnInput) {
  CouplingTdpa pc;  // default: split, own share 0.5
  for (int k = 0; k < 1000; ++k) pc.FilterForce(-10.0 * kX, 0.1 * kX, kDt);  // 1 J in
  EXPECT_NEAR(pc.observed_J(), 0.5, 1e-12);
  for (int k = 0; k < 1000; ++k) pc.FilterForce(10.0 * kX, 0.1 * kX, kDt);  // 1 J back?
  EXPECT_NEAR(pc.energy_out_J(), 0.5, 1e-9);  // only its share; the PC absorbed the rest
  EXPECT_NEAR(pc.dissipated_J(), 0.5, 1e-9);
  EXPECT_NEAR(pc.observed_J(), 0.0, 1e-12);
  pc.OnPeerEnergy(2.0, 1.5);  // the peer's input counts with the peer's share, its output not
  EXPECT_NEAR(pc.observed_J(), 1.0, 1e-12);
}

TEST(CouplingTdpa, AdmittanceControllerAddsVelocityAlongTheUsersForce) {
  CouplingTdpa pc;
  // The coupling moves the hand against the user's 10 N push: output, W < 0 from the start.
  const Eigen::Vector3d v = pc.FilterVelocity(-0.01 * kX, 10.0 * kX, kDt);
  EXPECT_GT(pc.alpha(), 0.0);
  EXPECT_TRUE(v.isApprox(-0.01 * kX + pc.alpha() * 10.0 * kX));
  EXPECT_NEAR(pc.observed_J(), 0.0, 1e-15);  // β = 0.001 < max: deficit fully paid
  EXPECT_NEAR(pc.dissipated_J(), 0.01 * 10.0 * kDt, 1e-15);
}

TEST(CouplingTdpa, AtRestTheForceIsRenderedAndTheDeficitWaits) {
  CouplingTdpa pc(Shared());
  pc.OnPeerEnergy(0.0, 0.3);  // the peer output 0.3 J we never put in: W_i = −0.3 J
  EXPECT_NEAR(pc.observed_J(), -0.3, 1e-15);
  // v = 0: no power at this port, nothing to dissipate with; force unchanged, α = α_max.
  const Eigen::Vector3d f = pc.FilterForce(15.0 * kX, Eigen::Vector3d::Zero(), kDt);
  EXPECT_EQ(f, 15.0 * kX);
  EXPECT_EQ(pc.alpha(), pc.config().max_damping_Nspm);
  EXPECT_NEAR(pc.observed_J(), -0.3, 1e-15);
  // A tiny velocity: bounded damping, force changes by at most α_max·|v|.
  const Eigen::Vector3d v = 1e-4 * kX;
  const Eigen::Vector3d f2 = pc.FilterForce(15.0 * kX, v, kDt);
  EXPECT_EQ(pc.alpha(), pc.config().max_damping_Nspm);
  EXPECT_NEAR((f2 - 15.0 * kX).norm(), pc.config().max_damping_Nspm * 1e-4, 1e-12);
  EXPECT_LT(pc.observed_J(), 0.0);  // most of the deficit still waits
  // Moving, the deficit is paid back by damping and W returns to 0.
  for (int k = 0; k < 2000 && pc.observed_J() < 0.0; ++k) pc.FilterForce(15.0 * kX, 0.2 * kX, kDt);
  EXPECT_NEAR(pc.observed_J(), 0.0, 1e-12);
  EXPECT_NEAR(pc.energy_in_J() - pc.energy_out_J(), 0.3, 1e-12);  // exactly the deficit back
}

TEST(CouplingTdpa, DisabledControllerNeverActs) {
  CouplingTdpa po(Off());
  po.OnPeerEnergy(0.0, 5.0);
  EXPECT_EQ(po.FilterForce(10.0 * kX, 0.5 * kX, kDt), 10.0 * kX);
  EXPECT_EQ(po.FilterVelocity(-0.5 * kX, 10.0 * kX, kDt), -0.5 * kX);
  EXPECT_LT(po.observed_J(), -5.0);
  EXPECT_EQ(po.dissipated_J(), 0.0);
}

TEST(CouplingTdpa, InitialEnergyIsABudget) {
  CouplingTdpa pc(Shared());
  pc.Reset(0.5);
  for (int k = 0; k < 400; ++k) EXPECT_EQ(pc.FilterForce(10.0 * kX, 0.1 * kX, kDt), 10.0 * kX);
  EXPECT_NEAR(pc.observed_J(), 0.1, 1e-9);
  EXPECT_EQ(pc.energy_in_J(), 0.0);  // E_0 is local, never sent as input
}

TEST(CouplingTdpa, InvalidPeerEnergiesAreIgnoredAndARestartStartsANewSegment) {
  CouplingTdpa pc;
  pc.OnPeerEnergy(3.0, 1.0);
  pc.OnPeerEnergy(std::numeric_limits<double>::quiet_NaN(), 0.0);
  pc.OnPeerEnergy(1.0, std::numeric_limits<double>::infinity());
  pc.OnPeerEnergy(-1.0, 0.0);
  EXPECT_EQ(pc.peer_energy_in_J(), 3.0);
  EXPECT_EQ(pc.peer_energy_out_J(), 1.0);
  EXPECT_NEAR(pc.observed_J(), 1.5, 1e-12);  // (1 − ½)·3 J of the peer's input
  pc.OnPeerEnergy(0.1, 0.0);                 // restarted peer: its counters start again
  EXPECT_EQ(pc.peer_energy_in_J(), 0.1);
  EXPECT_EQ(pc.peer_counter_restarts(), 1u);
  // The budget keeps the old counters' credit (no drop, so no PC step) and adds the new
  // counters' increase from their first value on.
  EXPECT_NEAR(pc.observed_J(), 1.5, 1e-12);
  pc.OnPeerEnergy(0.5, 0.0);
  EXPECT_NEAR(pc.observed_J(), 1.7, 1e-12);
}

TEST(CouplingTdpa, RebaseStartsAFreshWindowAndKeepsThePublishedCountersMonotonic) {
  CouplingTdpa pc;
  // A held spring at v ≈ 0 (α_max·v = 1 N of 10 N): the clamp carries a deficit in W_i.
  for (int k = 0; k < 5000; ++k) pc.FilterForce(10.0 * kX, 0.001 * kX, kDt);
  ASSERT_LT(pc.observed_J(), -0.01) << "the clamp must carry a deficit for this test";
  pc.OnPeerEnergy(2.0, 0.0);
  pc.FilterForce(10.0 * kX, 0.001 * kX, kDt);
  const double in = pc.energy_in_J(), out = pc.energy_out_J();
  pc.Rebase(0.25);
  EXPECT_EQ(pc.energy_in_J(), in);  // what the peer sees never goes back
  EXPECT_EQ(pc.energy_out_J(), out);
  EXPECT_EQ(pc.alpha(), 0.0);
  EXPECT_NEAR(pc.observed_J(), 0.25, 1e-12);  // only the fresh share E_0,i
  // The peer's counters are credited from their value at the re-base on.
  pc.OnPeerEnergy(2.4, 0.0);
  EXPECT_NEAR(pc.observed_J(), 0.25 + 0.2, 1e-12);
  // The new window gives back its share at once, unfiltered (no step at the re-coupling).
  for (int k = 0; k < 400; ++k) EXPECT_EQ(pc.FilterForce(10.0 * kX, 0.1 * kX, kDt), 10.0 * kX);
  EXPECT_NEAR(pc.observed_J(), 0.05, 1e-9);
  EXPECT_EQ(pc.rebases(), 2u);  // the constructor's Reset and this one
}

TEST(CouplingTdpa, RejectsInvalidBounds) {
  TdpaConfig c;
  c.max_damping_Nspm = -1.0;
  EXPECT_THROW(CouplingTdpa{c}, core::InputError);
  c = {};
  c.max_admittance_mpsN = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(CouplingTdpa{c}, core::InputError);
}

TEST(CouplingTdpa, NeverAllocates) {
  CouplingTdpa pc;
  ASSERT_TRUE(rt::AllocCounter::Available());
  const uint64_t before = rt::AllocCounter::ArmedAllocations();
  rt::AllocCounter::ArmThisThread();
  for (int k = 0; k < 1000; ++k) {
    pc.OnPeerEnergy(0.001 * (k % 300), 0.002 * (k % 300));  // with counter restarts
    pc.FilterForce(kX, 0.1 * kX, kDt);
    pc.FilterVelocity(kX, kX, kDt);
    if (k % 250 == 0) pc.Rebase(0.1);
  }
  rt::AllocCounter::DisarmThisThread();
  EXPECT_EQ(rt::AllocCounter::ArmedAllocations() - before, 0u);
}

// ---------------------------------------------------------------------------------------------
// Two-port under delay and loss: two 1-DoF masses (hand + device, light and weakly damped)
// coupled by a stiff spring that each node computes from the peer's delayed position; the
// energies go with the positions over the same lossy link. The true two-port energy is
// W = Σ(E_in − E_out); the spring starts stretched with E_0, half credited to each node.
struct TwoPortRun {
  double e0 = 0.0;            // initial spring energy [J]
  double min_w = 0.0;         // min over t of W
  double min_w_node = 0.0;    // min over t of a node's own budget (a deficit the clamp carries)
  double worst_split = 1e9;   // min over t of W + E_0 − Σ min(W_i, 0)  (kSplit: ≥ 0)
  double worst_shared = 1e9;  // min over t of W + E_0/2 + ΔE_out_j(age) − min(W_i, 0) (kShared)
  double final_amplitude = 0.0;  // half peak-to-peak elongation in the last second [m]
};

TwoPortRun RunTwoPort(bool enable, int delay_ticks, double loss, uint64_t seed,
                      TdpaMode mode = TdpaMode::kSplit, double m = 5.0, double b = 5.0) {
  TdpaConfig c;
  c.enable = enable;
  c.mode = mode;
  CouplingTdpa node[2] = {CouplingTdpa(c), CouplingTdpa(c)};
  const double k = 2000.0;
  double x[2] = {0.05, 0.0}, v[2] = {0.0, 0.0};
  TwoPortRun r;
  r.e0 = 0.5 * k * x[0] * x[0];
  for (CouplingTdpa& t : node) t.Reset(0.5 * r.e0);
  double e_min = 1e9, e_max = -1e9;
  constexpr int kN = 6000;
  // History of what each node sent (position, E_in, E_out), indexed by tick.
  static double hx[2][kN], hin[2][kN], hout[2][kN];
  int latest[2] = {-1, -1};  // tick of the newest sample each node has received from its peer
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int n = 0; n < kN; ++n) {
    for (int i = 0; i < 2; ++i) {
      hx[i][n] = x[i];
      hin[i][n] = node[i].energy_in_J();
      hout[i][n] = node[i].energy_out_J();
    }
    for (int i = 0; i < 2; ++i) {
      const int j = 1 - i, sent = n - delay_ticks;
      if (sent >= 0 && u(rng) >= loss) latest[i] = sent;  // this tick's packet got through
      const double xj = latest[i] >= 0 ? hx[j][latest[i]] : 0.0;
      if (latest[i] >= 0) node[i].OnPeerEnergy(hin[j][latest[i]], hout[j][latest[i]]);
      const Eigen::Vector3d f = node[i].FilterForce(-k * (x[i] - xj) * kX, v[i] * kX, kDt);
      v[i] += kDt * (f.x() - b * v[i]) / m;
      x[i] += kDt * v[i];
    }
    const double w = node[0].energy_in_J() - node[0].energy_out_J() + node[1].energy_in_J() -
                     node[1].energy_out_J();
    r.min_w = std::min(r.min_w, w);
    double deficits = 0.0;
    for (int i = 0; i < 2; ++i) {
      const int j = 1 - i;
      const double w_i = std::min(0.0, node[i].observed_J());
      deficits += w_i;
      r.min_w_node = std::min(r.min_w_node, w_i);
      const double out_j_window =
          node[j].energy_out_J() - (latest[i] >= 0 ? hout[j][latest[i]] : 0.0);
      r.worst_shared = std::min(r.worst_shared, w + 0.5 * r.e0 + out_j_window - w_i);
    }
    r.worst_split = std::min(r.worst_split, w + r.e0 - deficits);
    if (n >= kN - 1000) {
      e_min = std::min(e_min, x[0] - x[1]);
      e_max = std::max(e_max, x[0] - x[1]);
    }
  }
  r.final_amplitude = 0.5 * (e_max - e_min);
  return r;
}

TEST(CouplingTdpa, DelayedSpringCreatesEnergyWithoutTheController) {
  const TwoPortRun plain = RunTwoPort(false, 20, 0.0, 1, TdpaMode::kSplit, 5.0, 5.0);
  EXPECT_LT(plain.min_w, -10.0);           // energy created: far more than the 2.5 J in the spring
  EXPECT_GT(plain.final_amplitude, 0.05);  // grew from 0.05
}

TEST(CouplingTdpa, SplitIsPassiveUnderAnyDelayAndLoss) {
  for (int delay : {0, 10, 25, 50}) {
    for (double loss : {0.0, 0.1, 0.5}) {
      // A very light, weakly damped pair: the bound holds at every instant.
      const TwoPortRun light = RunTwoPort(true, delay, loss, 5, TdpaMode::kSplit, 2.0, 2.0);
      EXPECT_GE(light.worst_split, -1e-9) << delay << " ticks, loss " << loss;
      EXPECT_GT(light.min_w, -light.e0 - 0.2) << delay << " ticks, loss " << loss;
      const TwoPortRun r = RunTwoPort(true, delay, loss, 5);
      // W(t) ≥ −E_0 up to what a clamped PC still carries, at every instant.
      EXPECT_GE(r.worst_split, -1e-9) << delay << " ticks, loss " << loss;
      EXPECT_GT(r.min_w_node, -0.1) << delay << " ticks, loss " << loss;
      EXPECT_GT(r.min_w, -r.e0 - 0.2) << delay << " ticks, loss " << loss;
      // The oscillation decays. (For the 2 kg pair it need not: there the masses' own Euler
      // step adds ½·dt²·f²/m per tick, which a port observer sampling v at the tick cannot see.)
      EXPECT_LT(r.final_amplitude, 0.015) << delay << " ticks, loss " << loss;
      std::printf("split  delay %2d loss %.1f: W_min %8.4f J, deficit %.4f J, amplitude %.4f m\n",
                  delay, loss, r.min_w, r.min_w_node, r.final_amplitude);
    }
  }
}

// The shared pool (one budget seen by both nodes) keeps only the weaker bound
// W ≥ −E_0/2 − ΔE_out_j(age): both nodes can spend the same joule before they hear of it, and
// on the light pair (2 kg, 2 Ns/m) that creates several times E_0 and the oscillation grows,
// where kSplit keeps W ≥ −E_0. This is why kSplit is the default.
TEST(CouplingTdpa, SharedPoolIsBoundedOnlyByOneWindowAndCanSustainAnOscillation) {
  double worst_amplitude = 0.0, worst_w = 0.0;
  for (int delay : {10, 25, 50}) {
    for (double loss : {0.0, 0.1}) {
      const TwoPortRun r = RunTwoPort(true, delay, loss, 5, TdpaMode::kShared, 2.0, 2.0);
      EXPECT_GE(r.worst_shared, -1e-9) << delay << " ticks, loss " << loss;
      worst_amplitude = std::max(worst_amplitude, r.final_amplitude);
      worst_w = std::min(worst_w, r.min_w);
      std::printf("shared delay %2d loss %.1f: W_min %8.4f J, amplitude %.4f m\n", delay, loss,
                  r.min_w, r.final_amplitude);
    }
  }
  EXPECT_GT(worst_amplitude, 0.05);  // grew from 0.05
  EXPECT_LT(worst_w, -2.0 * 2.5);    // created far more than the E_0 = 2.5 J it started with
}

// ---------------------------------------------------------------------------------------------
// Re-coupling. The same two-port couples, is lost (no samples, each node fades the spring out
// and observes nothing: the loop's in_.peer_gain = 0), the hand moves node 0 while it is
// decoupled, then the nodes see each other again `lag` ticks apart — each re-bases its budget
// with a fresh E_0,i (half the spring energy it sees) and couples again. `restart`: node 1 is a
// new process (a new CouplingTdpa whose counters start at 0) that node 0 may hear before or
// after node 0's own re-base. From the re-base on, the energy through the ports since each
// node's own re-base is W_r(t) ≥ −(E_0,0 + E_0,1) up to what a clamped PC carries.
struct RecoupleRun {
  double worst = 1e9;            // min over t ≥ first re-base of W_r + ΣE_0 − Σ min(W_i, 0)
  double min_w_r = 0.0;          // min over t of W_r
  double e0 = 0.0;               // ΣE_0 of the new window
  double final_amplitude = 0.0;  // half peak-to-peak elongation in the last second [m]
};

RecoupleRun RunRecouple(int delay_ticks, double loss, int lag, bool restart, uint64_t seed,
                        double m = 5.0, double b = 5.0) {
  CouplingTdpa node[2] = {CouplingTdpa(), CouplingTdpa()};
  const double k = 2000.0;
  double x[2] = {0.05, 0.0}, v[2] = {0.0, 0.0};
  for (CouplingTdpa& t : node) t.Reset(0.25 * k * x[0] * x[0]);
  constexpr int kN = 9000, kLost = 2500, kBack = 3000;
  const int back[2] = {kBack, kBack + lag};
  static double hx[2][kN], hin[2][kN], hout[2][kN];
  int latest[2] = {-1, -1};
  bool rebased[2] = {false, false};
  double base_in[2] = {0, 0}, base_out[2] = {0, 0};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  RecoupleRun r;
  double e_min = 1e9, e_max = -1e9;
  for (int n = 0; n < kN; ++n) {
    if (n == kLost + 200) x[0] += 0.03;  // the hand moves while decoupled
    for (int i = 0; i < 2; ++i) {
      hx[i][n] = x[i];
      hin[i][n] = node[i].energy_in_J();
      hout[i][n] = node[i].energy_out_J();
    }
    for (int i = 0; i < 2; ++i) {
      const int j = 1 - i, sent = n - delay_ticks;
      const bool link_up = n < kLost || sent >= kBack - 20;  // samples sent while lost never arrive
      if (sent >= 0 && link_up && u(rng) >= loss) latest[i] = sent;
      // As in the loop: back at the first sample sent after the loss, not before `back[i]`.
      const bool returned = n >= back[i] && latest[i] >= kBack - 20;
      const bool coupled = n < kLost || returned;
      double f = 0.0;
      if (coupled && latest[i] >= 0) {
        const double xj = hx[j][latest[i]];
        node[i].OnPeerEnergy(hin[j][latest[i]], hout[j][latest[i]]);
        if (returned && !rebased[i]) {
          rebased[i] = true;
          if (restart && i == 1) {
            node[1] = CouplingTdpa();  // the new process, which hears node 0's counters
            node[1].OnPeerEnergy(hin[j][latest[i]], hout[j][latest[i]]);
            node[1].Reset(0.25 * k * (x[1] - xj) * (x[1] - xj));
          } else {
            node[i].Rebase(0.25 * k * (x[i] - xj) * (x[i] - xj));
          }
          r.e0 += 0.25 * k * (x[i] - xj) * (x[i] - xj);
          base_in[i] = node[i].energy_in_J();
          base_out[i] = node[i].energy_out_J();
        }
        f = node[i].FilterForce(-k * (x[i] - xj) * kX, v[i] * kX, kDt).x();
      }
      v[i] += kDt * (f - b * v[i]) / m;
      x[i] += kDt * v[i];
    }
    if (!rebased[0] && !rebased[1]) continue;
    double w_r = 0.0, deficits = 0.0;
    for (int i = 0; i < 2; ++i) {
      if (!rebased[i]) continue;
      w_r += (node[i].energy_in_J() - base_in[i]) - (node[i].energy_out_J() - base_out[i]);
      deficits += std::min(0.0, node[i].observed_J());
    }
    r.min_w_r = std::min(r.min_w_r, w_r);
    r.worst = std::min(r.worst, w_r + r.e0 - deficits);
    if (n >= kN - 1000) {
      e_min = std::min(e_min, x[0] - x[1]);
      e_max = std::max(e_max, x[0] - x[1]);
    }
  }
  r.final_amplitude = 0.5 * (e_max - e_min);
  return r;
}

TEST(CouplingTdpa, RebaseKeepsThePassivityBoundFromTheRecouplingOn) {
  for (bool restart : {false, true}) {
    for (int delay : {0, 10, 25, 50}) {
      for (double loss : {0.0, 0.1}) {
        for (int lag : {0, 7, 60}) {
          for (double mass : {5.0, 2.0}) {
            const RecoupleRun r = RunRecouple(delay, loss, lag, restart, 11, mass, mass);
            SCOPED_TRACE(testing::Message()
                         << (restart ? "restart" : "return") << ", delay " << delay << ", loss "
                         << loss << ", lag " << lag << ", " << mass << " kg");
            ASSERT_GT(r.e0, 0.1) << "the spring must hold energy at the re-coupling";
            // W_r ≥ −E_0 of the new window (plus what a clamped PC still carries).
            EXPECT_GE(r.worst, -1e-9);
            EXPECT_GT(r.min_w_r, -r.e0 - 0.2);
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace hvt::coupling
