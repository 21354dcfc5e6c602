// Closed loop: two simulated displays and hands coupled by the spring scene over a shaped
// link (issue 10, part 4). Asserts physics, never wall time; fixed seeds.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "spring_harness.hpp"

namespace hvt::coupling::testing {
namespace {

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
