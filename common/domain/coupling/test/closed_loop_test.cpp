// Closed loop: two simulated displays and hands coupled by the spring scene over a shaped
// link (issue 10, part 4). Asserts physics, never wall time; fixed seeds.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "spring_harness.hpp"

namespace hvt::coupling::testing {
namespace {

// A stiff spring and a stiff but lightly damped grip: the coupling the delay destabilises.
// (At the scene's default k = 200 N/m and a 60 Ns/m grip the plain coupling is stable at every
// delay up to 50 ms on these displays; see the README.)
SpringRun Stressed(double delay_ms, double loss, bool tdpa) {
  SpringRun run;
  run.k_Npm = 1000.0;
  run.grip_stiffness_Npm = 800.0;
  run.grip_damping_Nspm = 10.0;
  run.delay_ms = delay_ms;
  run.loss = loss;
  run.tdpa = tdpa;
  return run;
}

TEST(ClosedLoop, WithTdpaTheStepResponseStaysBoundedAtEveryDelayAndLoss) {
  for (double d : {0.0, 10.0, 25.0, 50.0}) {
    for (double loss : {0.0, 0.1}) {
      const SpringResult r = RunSpring(Stressed(d, loss, true));
      std::printf("tdpa  %2.0f ms %2.0f %%: energy_J_max %.3f ratio %.3f W_min %.4f diss %.3f\n", d,
                  100 * loss, r.energy_J_max, r.amplitude_ratio, r.w_min_J, r.dissipated_J);
      EXPECT_LE(r.amplitude_ratio, 1.0) << d << " ms, loss " << loss;
      // Stored + dissipated stays near what the step put into the spring (≈ 0.5 J).
      EXPECT_LT(r.energy_J_max, 2.0) << d << " ms, loss " << loss;
      EXPECT_GT(r.w_min_J, -0.05) << d << " ms, loss " << loss;  // the coupling created ~nothing
      EXPECT_NEAR(r.elongation_end_m, 0.0286, 0.005) << d << " ms, loss " << loss;  // k ∥ grip
    }
  }
}

TEST(ClosedLoop, WithoutTdpaTheCouplingBecomesUnstableAt50ms) {
  for (double loss : {0.0, 0.1}) {
    for (double d : {0.0, 10.0, 25.0}) {
      const SpringResult r = RunSpring(Stressed(d, loss, false));
      EXPECT_LE(r.amplitude_ratio, 1.0) << d << " ms, loss " << loss;
      EXPECT_LT(r.energy_J_max, 2.0) << d << " ms, loss " << loss;
    }
    const SpringResult r = RunSpring(Stressed(50.0, loss, false));
    std::printf("plain 50 ms %2.0f %%: energy_J_max %.3f ratio %.3f W_min %.3f\n", 100 * loss,
                r.energy_J_max, r.amplitude_ratio, r.w_min_J);
    EXPECT_GT(r.energy_J_max, 20.0) << "loss " << loss;  // the coupling pumps energy
    EXPECT_LT(r.w_min_J, -20.0) << "loss " << loss;
    EXPECT_GT(r.amplitude_last_m, 0.1) << "loss " << loss;  // a saturated limit cycle
  }
}

// The limit of a coupling controller: at k = 2000 N/m, 50 ms the displays saturate (170 N,
// 1.5 m/s) and their inner loops lag the minimum admittance; the terminations are no longer
// passive and drive a limit cycle through the device motors. The coupling itself stays
// passive (W ≥ 0) while its PC dissipates hundreds of joules — documented, not fixed here.
TEST(ClosedLoop, TdpaKeepsTheCouplingPassiveButCannotFixNonPassiveTerminations) {
  SpringRun run = Stressed(50.0, 0.0, true);
  run.k_Npm = 2000.0;
  const SpringResult r = RunSpring(run);
  EXPECT_GT(r.w_min_J, -0.05);
  EXPECT_GT(r.dissipated_J, 100.0);
  EXPECT_GT(r.amplitude_last_m, 0.1);
}

TEST(ClosedLoop, ScanForTheReport) {
  if (!std::getenv("HVT_COUPLING_SCAN")) GTEST_SKIP() << "set HVT_COUPLING_SCAN=1";
  for (double k : {200.0, 1000.0, 2000.0, 5000.0}) {
    for (double gk : {800.0, 200.0, 0.0}) {
      for (double gd : {60.0, 10.0, 2.0}) {
        for (double d : {0.0, 10.0, 25.0, 50.0}) {
          for (bool tdpa : {false, true}) {
            SpringRun run;
            run.k_Npm = k;
            run.grip_stiffness_Npm = gk;
            run.grip_damping_Nspm = gd;
            run.delay_ms = d;
            run.tdpa = tdpa;
            const SpringResult r = RunSpring(run);
            std::printf(
                "k %6.0f grip %4.0f/%3.0f delay %2.0f tdpa %d: E %8.3f ratio %8.3f "
                "first %.4f last %.4f W_min %8.3f diss %8.3f e_end %.4f\n",
                k, gk, gd, d, tdpa, r.energy_J_max, r.amplitude_ratio, r.amplitude_first_m,
                r.amplitude_last_m, r.w_min_J, r.dissipated_J, r.elongation_end_m);
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace hvt::coupling::testing
