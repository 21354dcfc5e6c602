// Mid-trial strategy switches on the product's loop objects (switch_harness.hpp): the
// simulated people survive every switch. Targets (docs/measurements/switches.md): at and after
// the switch the student's hand force changes by at most 2 N per 1 ms tick, no overshoot, the
// trainer's tool moves at most 3 cm across the task axis from where it was at the switch.
#include <gtest/gtest.h>

#include "switch_harness.hpp"

namespace hvt::session_runner::test {
namespace {

struct Pair {
  const char* from;
  const char* to;
};

class Switch : public ::testing::TestWithParam<Pair> {};

TEST_P(Switch, ThePeopleSurviveIt) {
  static int domain = 3600;
  const Pair p = GetParam();
  const SwitchResult r = RunSwitch(p.from, p.to, 4.0, domain++);
  ASSERT_TRUE(r.switched) << p.from << " → " << p.to;
  EXPECT_LE(r.max_df_after_N, 2.0) << "at trial time " << r.max_df_after_t_s << " s";
  EXPECT_GT(r.max_df_after_N, 0.0);  // the measurement sees the hand
  EXPECT_FALSE(r.overshoot);
  EXPECT_LE(r.trainer_cross_from_switch_m, 0.03);
  // The student's tool is not thrown back along the axis (control → fd1 retracted 9 cm). Not
  // for FD v2: its reference presses him back also when FD v2 runs from the trial start (his
  // haptic channel takes the pressing force for an error; common/domain/device/README.md).
  if (std::string(p.to) != "fd2") {
    EXPECT_LE(r.student_retract_m, 0.03);
  }
  // FD v2's f_s,ref ≥ 0: an impedance output of the student never pulls (−f_d·a ≥ 0).
  if (std::string(p.to) == "fd2") {
    EXPECT_GE(r.min_pressed_after_N, 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Pairs, Switch,
                         ::testing::Values(Pair{"control", "fd1"}, Pair{"fd1", "fvl"},
                                           Pair{"fvl", "control"}, Pair{"control", "fd2"},
                                           Pair{"hvo", "fvl"}),
                         [](const ::testing::TestParamInfo<Pair>& i) {
                           return std::string(i.param.from) + "_to_" + i.param.to;
                         });

}  // namespace
}  // namespace hvt::session_runner::test
