// Strategy parameters by name: ranges, booleans, errors; cue phrases.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hvt/core/error.hpp"
#include "hvt/training/strategy.hpp"

namespace hvt::training {
namespace {

TEST(Params, SetsAKnownParameterInRange) {
  StrategyParams p;
  EXPECT_TRUE(SetParameter(p, "f_tol_N", 5.0));
  EXPECT_DOUBLE_EQ(p.f_tol_N, 5.0);
  EXPECT_TRUE(SetParameter(p, "gamma2_mps_per_N", 1e-3));
  EXPECT_DOUBLE_EQ(p.gamma2_mps_per_N, 1e-3);
}

TEST(Params, RejectsNonFiniteAndOutOfRangeAndKeepsTheOldValue) {
  StrategyParams p;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(SetParameter(p, "f_tol_N", nan));
  EXPECT_FALSE(SetParameter(p, "f_tol_N", inf));
  EXPECT_FALSE(SetParameter(p, "f_tol_N", -1.0));
  EXPECT_FALSE(SetParameter(p, "blend_ms", 1e9));
  EXPECT_DOUBLE_EQ(p.f_tol_N, 3.0);
  EXPECT_DOUBLE_EQ(p.blend_ms, 200.0);
}

TEST(Params, BooleansTakeOnlyZeroOrOne) {
  StrategyParams p;
  EXPECT_TRUE(SetParameter(p, "visual", 0.0));
  EXPECT_FALSE(p.visual);
  EXPECT_TRUE(SetParameter(p, "haptic", 1.0));
  EXPECT_TRUE(p.haptic);
  EXPECT_FALSE(SetParameter(p, "acoustic", 0.5));
  EXPECT_FALSE(SetParameter(p, "acoustic", 2.0));
  EXPECT_TRUE(p.acoustic);
}

TEST(Params, RejectsAnUnknownName) {
  StrategyParams p;
  EXPECT_FALSE(SetParameter(p, "gamma", 1.0));
}

TEST(Params, EveryDefaultIsAccepted) {
  // Each name of ParameterNames() accepts the value StrategyParams{} holds.
  const StrategyParams d;
  const std::pair<const char*, double> defaults[] = {
      {"visual", d.visual},
      {"acoustic", d.acoustic},
      {"haptic", d.haptic},
      {"v_prime_mps", d.v_prime_mps},
      {"f0_N", d.f0_N},
      {"beta_N_per_m", d.beta_N_per_m},
      {"gamma_per_s", d.gamma_per_s},
      {"gamma_f_N_per_m", d.gamma_f_N_per_m},
      {"trainer_feels_student", d.trainer_feels_student},
      {"hvo_cues", d.hvo_cues},
      {"cue_repeat_ms", d.cue_repeat_ms},
      {"fd_force_gain", d.fd_force_gain},
      {"cue_threshold_N", d.cue_threshold_N},
      {"cue_min_interval_ms", d.cue_min_interval_ms},
      {"cue_spec_sign", d.cue_spec_sign},
      {"f_tol_N", d.f_tol_N},
      {"play_hysteresis_N", d.play_hysteresis_N},
      {"pause_dwell_ms", d.pause_dwell_ms},
      {"f_engage_N", d.f_engage_N},
      {"max_pause_s", d.max_pause_s},
      {"resume_s", d.resume_s},
      {"gamma1", d.gamma1},
      {"gamma2_mps_per_N", d.gamma2_mps_per_N},
      {"kp_ref", d.kp_ref},
      {"much_factor", d.much_factor},
      {"recovery_ref_s", d.recovery_ref_s},
      {"adapt_max", d.adapt_max},
      {"blend_ms", d.blend_ms},
  };
  ASSERT_EQ(ParameterNames().size(), std::size(defaults));
  for (const auto& [name, value] : defaults) {
    StrategyParams p;
    EXPECT_TRUE(SetParameter(p, name, value)) << name;
    EXPECT_NO_THROW(ValidateParameter(name, value)) << name;
    bool listed = false;
    for (const auto& n : ParameterNames()) listed |= n.rfind(std::string(name) + " ", 0) == 0;
    EXPECT_TRUE(listed) << name;
  }
}

TEST(Params, ValidateNamesTheParameterAndItsRange) {
  try {
    ValidateParameter("f_tol_N", -2.0);
    FAIL() << "no throw";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("f_tol_N"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("[0.1, 100]"), std::string::npos) << e.what();
  }
  try {
    ValidateParameter("nope", 1.0);
    FAIL() << "no throw";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("gamma1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ValidateParameter("visual", 0.5), core::InputError);
  EXPECT_THROW(ValidateParameter("gamma1", std::nan("")), core::InputError);
}

TEST(Params, CueTextGivesThePhrase) {
  EXPECT_STREQ(CueText(kCueApplyLarger), "apply larger force");
  EXPECT_STREQ(CueText(kCueApplyLess), "apply less force");
  EXPECT_STREQ(CueText(kCueApplyMuchLarger), "apply much larger force");
  EXPECT_STREQ(CueText(kCueApplyMuchLess), "apply much less force");
  EXPECT_STREQ(CueText(kCueCorrect), "correct, keep it");
  EXPECT_STREQ(CueText(kCueNone), "");
  EXPECT_STREQ(CueText(99), "");
}

}  // namespace
}  // namespace hvt::training
