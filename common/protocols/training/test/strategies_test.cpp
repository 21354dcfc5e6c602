// Each strategy against its thesis equation (Ch. 4) and role behaviour (thesis Ch. 4).
#include <gtest/gtest.h>

#include <cmath>

#include "hvt/core/error.hpp"
#include "hvt/training/strategy.hpp"
#include "strategy_fixture.hpp"

namespace hvt::training {
namespace {

using scenes::Causality;
using testing::Tick;

TEST(Registry, NamesInTheDocumentedOrderAndEveryNameBuilds) {
  const std::vector<std::string> expected = {"control",   "enhanced",     "hvo",         "fd1",
                                             "fd2",       "fvl",          "hvo_model",   "fd_model",
                                             "fvl_model", "hvo_adaptive", "fvl_adaptive"};
  EXPECT_EQ(StrategyNames(), expected);
  for (const auto& n : expected) {
    auto s = MakeStrategy(n);
    ASSERT_TRUE(s);
    EXPECT_EQ(n, s->Name());
    EXPECT_EQ(s->NeedsPeer(), n != "control" && n != "enhanced") << n;
  }
}

TEST(Registry, UnknownNameThrowsListingTheAcceptedOnes) {
  try {
    const auto never = MakeStrategy("fvl2");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fvl2"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("fvl_adaptive"), std::string::npos);
  }
}

TEST(Control, LeavesTheSceneOutputAlone) {
  auto s = MakeStrategy("control");
  Tick t;
  t.Forces(40, 30).Admittance(0.01).Run(*s);
  EXPECT_EQ(t.out.v_d_W, Eigen::Vector3d(0, 0, 0.01));
  EXPECT_EQ(t.fx.cue_out, kCueNone);
  EXPECT_FALSE(t.fx.pause_model);
}

TEST(Enhanced, VisualAndAcousticOffSwitchTheIndicatorsOff) {
  auto s = MakeStrategy("enhanced");
  StrategyParams p;
  Tick t;
  t.out.force_indicator = scenes::ForceIndicator::kTooSmall;
  t.out.end_position_warning = true;
  t.out.cue = scenes::AcousticCue::kDrilling;
  t.Run(*s, p);
  EXPECT_EQ(t.out.force_indicator, scenes::ForceIndicator::kTooSmall);
  EXPECT_EQ(t.out.cue, scenes::AcousticCue::kDrilling);
  EXPECT_TRUE(t.fx.visual);
  EXPECT_TRUE(t.fx.acoustic);
  p.visual = false;
  p.acoustic = false;
  t.Run(*s, p);
  EXPECT_EQ(t.out.force_indicator, scenes::ForceIndicator::kOff);
  EXPECT_FALSE(t.out.end_position_warning);
  EXPECT_EQ(t.out.cue, scenes::AcousticCue::kNone);
  EXPECT_FALSE(t.fx.visual);
  EXPECT_FALSE(t.fx.acoustic);
}

TEST(Enhanced, HapticEq41MovesOnlyInsideTheBand) {
  auto s = MakeStrategy("enhanced");
  StrategyParams p;
  p.haptic = true;
  Tick t;
  t.in.band_min_N = 37.0;
  t.in.band_max_N = 44.0;
  t.Forces(40.0, 0).Admittance(0.009).Run(*s, p);  // inside: v = f(f) kept
  EXPECT_DOUBLE_EQ(t.out.v_d_W.z(), 0.009);
  t.Forces(30.0, 0).Admittance(0.005).Run(*s, p);  // too small: 0
  EXPECT_DOUBLE_EQ(t.out.v_d_W.z(), 0.0);
  t.Forces(50.0, 0).Admittance(0.014).Run(*s, p);  // too large: 0
  EXPECT_DOUBLE_EQ(t.out.v_d_W.z(), 0.0);
  t.Forces(37.0, 0).Admittance(0.008).Run(*s, p);  // the band is closed
  EXPECT_DOUBLE_EQ(t.out.v_d_W.z(), 0.008);
  p.v_prime_mps = 0.004;  // constant v′ inside the band
  t.Forces(42.0, 0).Admittance(0.010).Run(*s, p);
  EXPECT_DOUBLE_EQ(t.out.v_d_W.z(), 0.004);
  t.Forces(45.0, 0).Admittance(0.011).Run(*s, p);
  EXPECT_DOUBLE_EQ(t.out.v_d_W.z(), 0.0);
  // Other directions are the scene's business (velocity fixing blocks them anyway).
  t.Forces(30.0, 0).Admittance(0.005);
  t.out.v_d_W.x() = 0.001;
  t.Run(*s, p);
  EXPECT_DOUBLE_EQ(t.out.v_d_W.x(), 0.001);
  EXPECT_DOUBLE_EQ(t.out.v_d_W.z(), 0.0);
}

TEST(Enhanced, HapticLeavesAnImpedanceSceneAlone) {
  auto s = MakeStrategy("enhanced");
  StrategyParams p;
  p.haptic = true;
  Tick t;
  t.Forces(10.0, 0).Impedance(-12.0).Run(*s, p);
  EXPECT_DOUBLE_EQ(t.out.f_d_W.z(), -12.0);
  EXPECT_EQ(t.out.causality, Causality::kImpedance);
}

TEST(Enhanced, HapticFollowsATiltedTaskAxis) {
  auto s = MakeStrategy("enhanced");
  StrategyParams p;
  p.haptic = true;
  Tick t;
  const Eigen::Vector3d a = Eigen::Vector3d(1, 0, 1).normalized();
  t.in.task_axis_W = a;
  t.scene.self.f_meas_W = 30.0 * a;  // below the band
  t.out.causality = Causality::kAdmittance;
  t.out.v_d_W = 0.006 * a;
  t.Run(*s, p);
  EXPECT_LT(t.out.v_d_W.norm(), 1e-15);
}

TEST(Hvo, TrainerFeelsTheStudentsForceStudentUnchanged) {
  auto s = MakeStrategy("hvo");
  Tick tr(Role::kTrainer);
  tr.Forces(2.0, 41.0).Admittance(0.003).Run(*s);
  EXPECT_EQ(tr.out.causality, Causality::kImpedance);
  EXPECT_DOUBLE_EQ(tr.out.f_d_W.z(), -41.0);  // f_e = f_s, balanced by pushing along +z
  EXPECT_EQ(tr.out.v_d_W, Eigen::Vector3d::Zero());
  EXPECT_EQ(tr.out.f_peer_W, tr.out.f_d_W);
  tr.scene.peer_gain = 0.5;
  tr.Run(*s);
  EXPECT_DOUBLE_EQ(tr.out.f_d_W.z(), -20.5);
  tr.scene.peer_valid = false;
  tr.Run(*s);
  EXPECT_DOUBLE_EQ(tr.out.f_d_W.z(), 0.0);

  Tick st(Role::kStudent);
  st.Forces(41.0, 2.0).Admittance(0.01).Run(*s);
  EXPECT_EQ(st.out.causality, Causality::kAdmittance);
  EXPECT_DOUBLE_EQ(st.out.v_d_W.z(), 0.01);
  EXPECT_EQ(st.fx.cue_out, kCueNone);  // cues come from the trainer
}

TEST(Hvo, ANonFinitePeerForceRendersNothing) {
  auto s = MakeStrategy("hvo");
  Tick tr(Role::kTrainer);
  tr.Forces(0.0, std::nan("")).Run(*s);
  EXPECT_TRUE(tr.out.f_d_W.allFinite());
  EXPECT_DOUBLE_EQ(tr.out.f_d_W.norm(), 0.0);
}

TEST(Hvo, TrainerWarnsBeyondThreeNewtonsOfTheBandCentre) {
  // §4.3.5: band 37–44 N, centre 40.5 N; a student at 35 N is told "apply larger force", at
  // 45 N "apply less force", back inside "correct, keep it" (sent by the trainer's node).
  auto s = MakeStrategy("hvo");
  StrategyParams p;
  Tick tr(Role::kTrainer);
  tr.scene.dt_s = 1e-3;
  tr.Forces(35.0, 35.0).Run(*s, p);
  EXPECT_EQ(tr.fx.cue_out, kCueApplyLarger);
  EXPECT_DOUBLE_EQ(tr.fx.force_error_N, 5.5);
  uint32_t first = kCueNone;
  for (int i = 0; i < 600 && first == kCueNone; ++i)
    first = tr.Forces(45, 45).Run(*s, p).fx.cue_out;
  EXPECT_EQ(first, kCueApplyLess);  // after the 500 ms hold-off
  uint32_t last = kCueNone;
  for (int i = 0; i < 600; ++i) {
    tr.Forces(41.0, 41.0).Run(*s, p);
    if (tr.fx.cue_out != kCueNone) last = tr.fx.cue_out;
  }
  EXPECT_EQ(last, kCueCorrect);
  // Within ±3 N of the centre from the start nothing is said; nor before the student pushes.
  s->Reset();
  int n = 0;
  for (int i = 0; i < 3000; ++i) n += tr.Forces(43.4, 43.4).Run(*s, p).fx.cue_out != kCueNone;
  for (int i = 0; i < 3000; ++i) n += tr.Forces(2.0, 2.0).Run(*s, p).fx.cue_out != kCueNone;
  EXPECT_EQ(n, 0);
}

TEST(Hvo, RepeatsAStandingWarningAndIsSilentWithoutCues) {
  auto s = MakeStrategy("hvo");
  StrategyParams p;
  Tick tr(Role::kTrainer);
  tr.scene.dt_s = 1e-3;
  std::vector<int> at;
  for (int i = 0; i < 5000; ++i) {
    if (tr.Forces(30.0, 30.0).Run(*s, p).fx.cue_out == kCueApplyLarger) at.push_back(i);
  }
  ASSERT_EQ(at.size(), 3u);  // at 0, 2 s and 4 s (cue_repeat_ms = 2000)
  EXPECT_EQ(at[1] - at[0], 2000);
  EXPECT_EQ(at[2] - at[1], 2000);
  p.hvo_cues = false;  // the ablation: he observes (and still feels the student) silently
  s->Reset();
  int n = 0;
  for (int i = 0; i < 5000; ++i) n += tr.Forces(30.0, 30.0).Run(*s, p).fx.cue_out != kCueNone;
  EXPECT_EQ(n, 0);
  EXPECT_DOUBLE_EQ(tr.out.f_d_W.z(), -30.0);
}

TEST(Fd1, NoForceAblationRendersNothingButShowsTheAvatar) {
  auto s = MakeStrategy("fd1");
  StrategyParams p;
  p.fd_force_gain = 0.0;
  Tick st(Role::kStudent);
  st.Forces(35.0, 40.0).Admittance(0.01).Run(*s, p);
  EXPECT_DOUBLE_EQ(st.out.f_d_W.norm(), 0.0);
  EXPECT_TRUE(st.fx.show_avatar);
}

TEST(Fd1, StudentFeelsTheTrainersForceAndSeesTheAvatar) {
  for (const char* name : {"fd1", "fd_model"}) {
    auto s = MakeStrategy(name);
    Tick st(Role::kStudent);
    st.Forces(35.0, 40.0).Admittance(0.01).Run(*s);
    EXPECT_EQ(st.out.causality, Causality::kImpedance) << name;
    EXPECT_DOUBLE_EQ(st.out.f_d_W.z(), -40.0) << name;
    EXPECT_EQ(st.out.v_d_W, Eigen::Vector3d::Zero()) << name;
    EXPECT_TRUE(st.fx.show_avatar) << name;
    st.scene.peer_gain = 0.25;
    st.Run(*s);
    EXPECT_DOUBLE_EQ(st.out.f_d_W.z(), -10.0) << name;

    Tick tr(Role::kTrainer);  // the trainer (person or model) performs
    tr.Forces(40.0, 35.0).Admittance(0.01).Run(*s);
    EXPECT_EQ(tr.out.causality, Causality::kAdmittance) << name;
    EXPECT_DOUBLE_EQ(tr.out.v_d_W.z(), 0.01) << name;
    EXPECT_FALSE(tr.fx.show_avatar) << name;
  }
}

TEST(Fd2, ReferenceForceIsF0PlusBetaTimesTrainersPerpendicularDisplacement) {
  auto s = MakeStrategy("fd2");
  StrategyParams p;
  p.f0_N = 40.5;
  p.beta_N_per_m = 500.0;
  Tick st(Role::kStudent);
  st.in.peer_origin_W = Eigen::Vector3d(0.1, 0.2, 0.3);
  st.scene.peer.p_W = Eigen::Vector3d(0.1, 0.2, 0.3);
  st.Forces(40.0, 0).Admittance(0.01).Run(*s, p);
  EXPECT_EQ(st.out.causality, Causality::kImpedance);
  EXPECT_DOUBLE_EQ(st.out.f_d_W.z(), -40.5);              // f_s,ref = f0
  st.scene.peer.p_W = Eigen::Vector3d(0.15, 0.21, 0.35);  // Δy = +1 cm (x, z ignored)
  st.Run(*s, p);
  EXPECT_NEAR(st.out.f_d_W.z(), -(40.5 + 500.0 * 0.01), 1e-12);
  EXPECT_NEAR(st.out.f_d_W.x(), 0.0, 1e-15);
  st.scene.peer_gain = 0.5;
  st.Run(*s, p);
  EXPECT_NEAR(st.out.f_d_W.z(), -0.5 * 45.5, 1e-12);

  Tick tr(Role::kTrainer);
  tr.Forces(45.0, 40.0).Impedance(-3.0).Run(*s, p);
  EXPECT_DOUBLE_EQ(tr.out.f_d_W.z(), -40.0);  // default: the trainer feels f_e = f_s
  p.trainer_feels_student = false;
  tr.Forces(45.0, 40.0).Impedance(-3.0).Run(*s, p);
  EXPECT_DOUBLE_EQ(tr.out.f_d_W.z(), -3.0);  // off: his scene unchanged
}

TEST(Fd2, ReferenceForceNeverReverses) {
  // f_s,ref = f0 + β·Δy ≥ 0: a trainer displaced far to the negative side (Δy = −15 cm would
  // give 40.5 − 75 = −34.5 N) presses with 0 N, never pulls the student's tool out.
  auto s = MakeStrategy("fd2");
  StrategyParams p;
  Tick st(Role::kStudent);
  st.scene.peer.p_W = Eigen::Vector3d(0.0, -0.15, 0.0);
  st.Forces(40.0, 0).Impedance(-40.0).Run(*s, p);
  EXPECT_EQ(st.out.f_d_W.z(), 0.0);
  st.scene.peer.p_W = Eigen::Vector3d(0.0, -0.081, 0.0);  // f0 + β·Δy = 0 at −8.1 cm
  st.Run(*s, p);
  EXPECT_EQ(st.out.f_d_W.z(), 0.0);
  st.scene.peer.p_W = Eigen::Vector3d(0.0, -0.06, 0.0);
  st.Run(*s, p);
  EXPECT_NEAR(st.out.f_d_W.z(), -(40.5 - 30.0), 1e-12);
}

TEST(Fd2AndFvl, TrainerFeelsTheStudentWhenAsked) {
  for (const char* name : {"fd2", "fvl"}) {
    auto s = MakeStrategy(name);
    StrategyParams p;
    p.trainer_feels_student = false;
    Tick tr(Role::kTrainer);
    tr.Forces(1.0, 38.0).Admittance(0.002).Run(*s, p);
    EXPECT_EQ(tr.out.causality, Causality::kAdmittance) << name;  // off: unchanged
    p.trainer_feels_student = true;                               // the default
    tr.Run(*s, p);
    EXPECT_EQ(tr.out.causality, Causality::kImpedance) << name;
    EXPECT_DOUBLE_EQ(tr.out.f_d_W.z(), -38.0) << name;  // f_e = f_s
  }
}

TEST(Fvl, AdmittanceAddsGammaDyToTheVelocityReference) {
  auto s = MakeStrategy("fvl");
  StrategyParams p;
  p.gamma_per_s = 0.2;
  Tick st(Role::kStudent);
  st.scene.peer.p_W = Eigen::Vector3d(0.0, 0.02, 0.0);  // Δy = 2 cm
  st.Forces(40.0, 0).Admittance(0.009).Run(*s, p);
  EXPECT_NEAR(st.out.v_d_W.z(), 0.009 + 0.2 * 0.02, 1e-15);  // v_s,ref = v_c + f(f_s)
  EXPECT_NEAR(st.fx.correction_W.z(), 0.004, 1e-15);
  p.gamma_per_s = -0.2;  // γ < 0 slows the student down
  st.Admittance(0.009).Run(*s, p);
  EXPECT_NEAR(st.out.v_d_W.z(), 0.005, 1e-15);
  st.scene.peer_gain = 0.0;
  st.Admittance(0.009).Run(*s, p);
  EXPECT_DOUBLE_EQ(st.out.v_d_W.z(), 0.009);
}

TEST(Fvl, ImpedanceAddsGammaFDyToTheForce) {
  auto s = MakeStrategy("fvl");
  StrategyParams p;
  p.gamma_f_N_per_m = 500.0;
  Tick st(Role::kStudent);
  st.scene.peer.p_W = Eigen::Vector3d(0.0, -0.01, 0.0);
  st.Forces(20.0, 0).Impedance(-20.0).Run(*s, p);
  EXPECT_NEAR(st.out.f_d_W.z(), -25.0, 1e-12);
  EXPECT_NEAR(st.out.f_peer_W.z(), -5.0, 1e-12);
  Tick tr(Role::kTrainer);
  tr.scene.peer.p_W = Eigen::Vector3d(0.0, -0.01, 0.0);
  p.trainer_feels_student = false;  // his own scene unchanged (default: he feels f_s)
  tr.Forces(20.0, 0).Impedance(-20.0).Run(*s, p);
  EXPECT_DOUBLE_EQ(tr.out.f_d_W.z(), -20.0);
}

// ---- trainer model ------------------------------------------------------------------------

/// Runs `s` on the trainer node for `ticks` with f_t = own, f_s = peer; returns the cues sent.
std::vector<uint32_t> RunTrainer(Strategy& s, const StrategyParams& p, Tick& t, double f_t,
                                 double f_s, int ticks) {
  std::vector<uint32_t> cues;
  t.Forces(f_t, f_s);
  for (int i = 0; i < ticks; ++i) {
    t.Run(s, p);
    if (t.fx.cue_out != kCueNone) cues.push_back(t.fx.cue_out);
  }
  return cues;
}

TEST(HvoModel, CueBySignOfTrainerMinusStudentForce) {
  auto s = MakeStrategy("hvo_model");
  StrategyParams p;
  Tick tr(Role::kTrainer);
  // f_t − f_s = +5 N: the student applies too little ⇒ "apply larger force" (thesis Fig. 4.16).
  EXPECT_EQ(RunTrainer(*s, p, tr, 40.0, 35.0, 10), std::vector<uint32_t>{kCueApplyLarger});
  EXPECT_DOUBLE_EQ(tr.fx.force_error_N, 5.0);
  // −5 N after the hold-off ⇒ "apply less force"; then back inside ⇒ "correct".
  EXPECT_EQ(RunTrainer(*s, p, tr, 40.0, 45.0, 600), std::vector<uint32_t>{kCueApplyLess});
  EXPECT_EQ(RunTrainer(*s, p, tr, 40.0, 41.0, 600), std::vector<uint32_t>{kCueCorrect});
  // Within ±threshold from the start nothing is said.
  s->Reset();
  EXPECT_TRUE(RunTrainer(*s, p, tr, 40.0, 42.9, 1000).empty());
}

TEST(HvoModel, SpecLiteralSignFlipsTheCue) {
  auto s = MakeStrategy("hvo_model");
  StrategyParams p;
  p.cue_spec_sign = true;  // the literal reading: f_t − f_s > +3 N ⇒ "apply less force"
  Tick tr(Role::kTrainer);
  EXPECT_EQ(RunTrainer(*s, p, tr, 40.0, 35.0, 10), std::vector<uint32_t>{kCueApplyLess});
  s->Reset();
  EXPECT_EQ(RunTrainer(*s, p, tr, 35.0, 40.0, 10), std::vector<uint32_t>{kCueApplyLarger});
}

TEST(HvoModel, EmitsOnlyOnChangeAndAtMostEvery500ms) {
  auto s = MakeStrategy("hvo_model");
  StrategyParams p;
  Tick tr(Role::kTrainer);
  std::vector<uint32_t> cues;
  std::vector<int> at;
  // The error flips sign every 100 ms for 2 s: a cue at most every 500 ms.
  for (int i = 0; i < 2000; ++i) {
    tr.Forces(40.0, (i / 100) % 2 ? 45.0 : 35.0).Run(*s, p);
    if (tr.fx.cue_out != kCueNone) {
      cues.push_back(tr.fx.cue_out);
      at.push_back(i);
    }
  }
  ASSERT_GE(cues.size(), 3u);
  for (std::size_t k = 1; k < at.size(); ++k) {
    EXPECT_GE(at[k] - at[k - 1], 500) << k;
    EXPECT_NE(cues[k], cues[k - 1]) << k;
  }
  EXPECT_EQ(at[0], 0);
}

TEST(HvoModel, StudentNodeSendsNoCueButRecordsTheError) {
  auto s = MakeStrategy("hvo_model");
  Tick st(Role::kStudent);
  st.Forces(30.0, 40.0).Admittance(0.005).Run(*s);  // own = f_s, peer = f_t
  EXPECT_EQ(st.fx.cue_out, kCueNone);
  EXPECT_DOUBLE_EQ(st.fx.force_error_N, 10.0);
  EXPECT_DOUBLE_EQ(st.out.v_d_W.z(), 0.005);
}

TEST(HvoModel, NoCueWithoutAValidPeer) {
  auto s = MakeStrategy("hvo_model");
  Tick tr(Role::kTrainer);
  tr.scene.peer_valid = false;
  EXPECT_TRUE(RunTrainer(*s, {}, tr, 40.0, 0.0, 100).empty());
}

TEST(FvlModel, Eq42PausesBothNodesBeyondTolerance) {
  auto s = MakeStrategy("fvl_model");
  StrategyParams p;
  p.f_tol_N = 3.0;
  p.pause_dwell_ms = 0.0;
  for (Role role : {Role::kStudent, Role::kTrainer}) {
    Tick t(role);
    const bool student = role == Role::kStudent;
    t.Forces(student ? 37.0 : 40.0, student ? 40.0 : 37.0).Admittance(0.008).Run(*s, p);
    EXPECT_TRUE(t.fx.pause_model);  // |f_t − f_s| = 3 ≥ f_tol
    EXPECT_DOUBLE_EQ(t.fx.force_error_N, 3.0);
    t.Forces(student ? 38.0 : 40.0, student ? 40.0 : 38.0).Run(*s, p);
    EXPECT_FALSE(t.fx.pause_model);
    EXPECT_EQ(t.fx.correction_W, Eigen::Vector3d::Zero());  // play: T_c = 0
  }
}

TEST(FvlModel, PlaysAgainOnlyBelowToleranceMinusHysteresis) {
  auto s = MakeStrategy("fvl_model");
  StrategyParams p;  // f_tol 3 N, hysteresis 0.5 N
  p.pause_dwell_ms = 0.0;
  Tick st(Role::kStudent);
  st.Admittance(0.008);
  auto paused_at = [&](double e) {
    st.Forces(40.0 - e, 40.0).Run(*s, p);
    return st.fx.pause_model;
  };
  EXPECT_FALSE(paused_at(2.9));
  EXPECT_TRUE(paused_at(3.0));
  EXPECT_TRUE(paused_at(2.7));   // inside the band: still paused
  EXPECT_TRUE(paused_at(-2.6));  // either sign
  EXPECT_FALSE(paused_at(2.4));  // below f_tol − 0.5 N: play
  EXPECT_FALSE(paused_at(2.9));  // and no pause again until f_tol
  p.play_hysteresis_N = 0.0;     // the thesis's rule read literally
  EXPECT_TRUE(paused_at(3.0));
  EXPECT_FALSE(paused_at(2.9));
}

TEST(FvlModel, ADecisionHoldsForTheDwellTimeWhileInTheTask) {
  auto s = MakeStrategy("fvl_model");
  StrategyParams p;  // dwell 100 ms
  Tick st(Role::kStudent);
  st.Admittance(0.008);
  auto paused_at = [&](double e) {
    st.Forces(40.0 - e, 40.0).Run(*s, p);
    return st.fx.pause_model;
  };
  EXPECT_TRUE(paused_at(5.0));  // a switch is free at first
  int held = 0;
  while (held < 1000 && paused_at(0.0)) ++held;
  EXPECT_EQ(held, 100);  // 100 ticks of 1 ms still paused, then play
  int played = 0;
  while (played < 1000 && !paused_at(5.0)) ++played;
  EXPECT_EQ(played, 100);  // and 100 ticks of play before the next pause
  // Out of the task (f_t below f_engage) or without a valid peer nothing is held.
  st.Forces(40.0, 1.0).Run(*s, p);
  EXPECT_FALSE(st.fx.pause_model);
}

TEST(FvlModel, ComparesForcesOnlyOnceTheTrainerIsInTheTask) {
  auto s = MakeStrategy("fvl_model");
  StrategyParams p;  // f_engage_N = 5
  Tick st(Role::kStudent);
  // The model still in free space (f_t = 1 N) while a faster student already drills at 40 N:
  // no pause (the model must reach the bone), no correction.
  st.Forces(40.0, 1.0).Admittance(0.009).Run(*s, p);
  EXPECT_FALSE(st.fx.pause_model);
  EXPECT_DOUBLE_EQ(st.out.v_d_W.z(), 0.009);
  // The model in contact and the student still in free space: pause and pull him in.
  st.Forces(0.5, 30.0).Impedance(0.0).Run(*s, p);
  EXPECT_TRUE(st.fx.pause_model);
  EXPECT_GT(st.out.f_d_W.z(), 0.0);
  Tick tr(Role::kTrainer);
  tr.Forces(1.0, 40.0).Admittance(0.01).Run(*s, p);
  EXPECT_FALSE(tr.fx.pause_model);
}

TEST(FvlModel, Eq43CorrectionIsGammaTimesForceError) {
  auto s = MakeStrategy("fvl_model");
  StrategyParams p;
  p.gamma1 = 0.5;
  p.gamma2_mps_per_N = 2e-4;
  Tick st(Role::kStudent);
  st.Forces(33.0, 40.0).Admittance(0.006).Run(*s, p);  // e = +7 N
  EXPECT_NEAR(st.fx.correction_W.z(), 2e-4 * 7.0, 1e-15);
  EXPECT_NEAR(st.out.v_d_W.z(), 0.006 + 1.4e-3, 1e-15);
  st.Forces(45.0, 40.0).Impedance(-45.0).Run(*s, p);  // e = −5 N
  EXPECT_NEAR(st.fx.correction_W.z(), -2.5, 1e-12);
  EXPECT_NEAR(st.out.f_d_W.z(), -47.5, 1e-12);
  st.scene.peer_gain = 0.5;
  st.Forces(45.0, 40.0).Impedance(-45.0).Run(*s, p);
  EXPECT_NEAR(st.out.f_d_W.z(), -46.25, 1e-12);
  // The trainer node pauses but never corrects its own hand.
  Tick tr(Role::kTrainer);
  tr.Forces(40.0, 33.0).Admittance(0.01).Run(*s, p);
  EXPECT_TRUE(tr.fx.pause_model);
  EXPECT_DOUBLE_EQ(tr.out.v_d_W.z(), 0.01);
}

TEST(FvlModel, Eq43CorrectsWheneverTheErrorIsBeyondTolInTheTask) {
  // T_c follows eq. 4.3 whenever |e| ≥ f_tol while the trainer is in the task, also where the
  // pause decision (eq. 4.2) is held by its dwell, its hysteresis or the resume after
  // max_pause_s; below f_tol T_c = 0 even while the pause holds.
  auto s = MakeStrategy("fvl_model");
  StrategyParams p;  // f_tol 3 N, hysteresis 0.5 N, dwell 100 ms, max_pause 2 s, resume 0.5 s
  Tick st(Role::kStudent);
  auto tc = [&](double e) {
    st.Forces(40.0 - e, 40.0).Admittance(0.0).Run(*s, p);
    return st.fx.correction_W.z();
  };
  EXPECT_NEAR(tc(5.0), 2e-4 * 5.0, 1e-15);
  EXPECT_TRUE(st.fx.pause_model);
  EXPECT_EQ(tc(2.8), 0.0);  // still paused (hysteresis, dwell), but |e| < f_tol: no T_c
  EXPECT_TRUE(st.fx.pause_model);
  // Run into the resume after max_pause_s: the model plays, the correction stays on.
  int ticks = 0;
  while (st.fx.pause_model && ticks < 5000) {
    tc(5.0);
    ++ticks;
  }
  ASSERT_LT(ticks, 5000);
  EXPECT_FALSE(st.fx.pause_model);
  EXPECT_NEAR(tc(5.0), 2e-4 * 5.0, 1e-15);
  EXPECT_FALSE(st.fx.pause_model);  // playing (resume), corrected all the same
  EXPECT_NEAR(tc(-4.0), -2e-4 * 4.0, 1e-15);
  // Out of the task (f_t below f_engage): no correction.
  st.Forces(40.0, 1.0).Admittance(0.0).Run(*s, p);
  EXPECT_EQ(st.fx.correction_W.z(), 0.0);
}

TEST(FvlModel, AccumulatesPausedTimePerTrial) {
  auto s = MakeStrategy("fvl_model");
  Tick st(Role::kStudent);
  st.Forces(30.0, 40.0);
  for (int i = 0; i < 250; ++i) st.Run(*s);
  st.Forces(40.0, 40.0);
  for (int i = 0; i < 100; ++i) st.Run(*s);
  EXPECT_NEAR(s->paused_s(), 0.25, 1e-9);
  EXPECT_NEAR(st.fx.paused_s, 0.25, 1e-9);
  s->Reset();
  EXPECT_DOUBLE_EQ(s->paused_s(), 0.0);
}

TEST(FvlModel, NoPauseWithoutAValidPeer) {
  auto s = MakeStrategy("fvl_model");
  Tick st(Role::kStudent);
  st.scene.peer_valid = false;
  st.Forces(10.0, 40.0).Admittance(0.001).Run(*s);
  EXPECT_FALSE(st.fx.pause_model);
  EXPECT_DOUBLE_EQ(st.out.v_d_W.z(), 0.001);
}

// ---- adaptive ------------------------------------------------------------------------------

TEST(HvoAdaptive, EscalatesForALargeError) {
  auto s = MakeStrategy("hvo_adaptive");
  StrategyParams p;  // threshold 3 N, much_factor 2 ⇒ "much" beyond 6 N
  Tick tr(Role::kTrainer);
  EXPECT_EQ(RunTrainer(*s, p, tr, 40.0, 30.0, 10), std::vector<uint32_t>{kCueApplyMuchLarger});
  s->Reset();
  EXPECT_EQ(RunTrainer(*s, p, tr, 40.0, 35.0, 10), std::vector<uint32_t>{kCueApplyLarger});
  s->Reset();
  EXPECT_EQ(RunTrainer(*s, p, tr, 40.0, 47.0, 10), std::vector<uint32_t>{kCueApplyMuchLess});
}

TEST(HvoAdaptive, EscalatesWhenTheStudentRecoversSlowly) {
  auto s = MakeStrategy("hvo_adaptive");
  StrategyParams p;  // reference recovery 1 s; K_p < K_p,ref/2 ⇒ slow
  Tick tr(Role::kTrainer);
  auto cues = RunTrainer(*s, p, tr, 40.0, 35.0, 1500);  // still −5 N after 1.5 s
  ASSERT_EQ(cues.size(), 1u);
  EXPECT_EQ(cues[0], kCueApplyLarger);
  cues = RunTrainer(*s, p, tr, 40.0, 35.0, 1000);  // 2.5 s: K_p = 0.4 K_p,ref
  ASSERT_EQ(cues.size(), 1u);
  EXPECT_EQ(cues[0], kCueApplyMuchLarger);
  EXPECT_NEAR(tr.fx.kp_estimate, 1.0 / 2.5, 1e-2);
}

TEST(FvlAdaptive, Eq45ScalesGammaByKpRefOverKp) {
  auto s = MakeStrategy("fvl_adaptive");
  StrategyParams p;
  Tick st(Role::kStudent);
  // Student B: every correction takes 5 s (thesis Fig. 4.17: K_p,B = 0.2 K_p,ref).
  for (int ep = 0; ep < 3; ++ep) {
    st.Forces(35.0, 40.0);
    for (int i = 0; i < 5000; ++i) st.Run(*s, p);
    st.Forces(40.0, 40.0);
    for (int i = 0; i < 500; ++i) st.Run(*s, p);
  }
  EXPECT_NEAR(st.fx.kp_estimate, 0.2, 0.01);
  st.Forces(35.0, 40.0).Admittance(0.0).Run(*s, p);
  EXPECT_NEAR(st.fx.gain_scale, 5.0, 0.3);  // eq. 4.7: γ̄ = 5·γ2
  EXPECT_NEAR(st.fx.correction_W.z(), st.fx.gain_scale * p.gamma2_mps_per_N * 5.0, 1e-12);
  // Bounded by adapt_max.
  p.adapt_max = 2.0;
  st.Run(*s, p);
  EXPECT_DOUBLE_EQ(st.fx.gain_scale, 2.0);
}

TEST(FvlAdaptive, ReferenceStudentKeepsGamma) {
  auto s = MakeStrategy("fvl_adaptive");
  StrategyParams p;
  Tick st(Role::kStudent);
  for (int ep = 0; ep < 3; ++ep) {
    st.Forces(35.0, 40.0);
    for (int i = 0; i < 1000; ++i) st.Run(*s, p);  // 1 s: the reference student
    st.Forces(40.0, 40.0);
    for (int i = 0; i < 500; ++i) st.Run(*s, p);
  }
  EXPECT_NEAR(st.fx.kp_estimate, 1.0, 0.01);
  EXPECT_NEAR(st.fx.gain_scale, 1.0, 0.01);  // eq. 4.6
}

}  // namespace
}  // namespace hvt::training
