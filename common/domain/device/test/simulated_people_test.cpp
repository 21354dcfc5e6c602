#include "hvt/device/simulated_people.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "hvt/core/error.hpp"
#include "hvt/device/simulated_display.hpp"
#include "hvt/device/simulated_operator.hpp"
#include "hvt/rt/alloc_counter.hpp"

namespace hvt::device {
namespace {

constexpr double kLambda = 5.67e-6;  // eq. 2.23
constexpr double kBandMin = 37.0, kBandMax = 44.0;

/// A bare drilling rig around a simulated display: free space is transparent (the inner loop
/// tracks the device's own state), behind the wall at z = 5 cm the tool moves only along z at
/// v = Λ f² (eq. 2.23), as the drilling scene commands it. Which channels carry the force
/// error is the test's choice, as a strategy's would be.
struct DrillRig {
  explicit DrillRig(const std::string& spec, uint64_t seed = 7) : display(Config(spec, seed)) {}
  static SimulatedDisplayConfig Config(const std::string& spec, uint64_t seed) {
    SimulatedDisplayConfig c;
    c.human = ParseOperator(spec);
    c.seed = seed;
    return c;
  }
  void StartTrial(uint32_t n) {
    cmd.shown.trial = n;
    cmd.shown.trial_running = true;
    contact = false;
  }
  void StopTrial() { cmd.shown.trial_running = false; }
  /// One 1 ms period.
  void Tick() {
    core::ToolState s;
    display.Read(s);
    thrust_N = s.f_meas_W.z();
    if (!contact && s.p_W.z() >= kWallZ) {
      contact = true;
      x_lock = s.p_W;
    }
    if (contact) {
      const double v = kLambda * thrust_N * std::abs(thrust_N);
      x_lock.z() += v * 1e-3;
      cmd.x_d_W = x_lock;
      cmd.v_d_W = Eigen::Vector3d(0, 0, v);
      const uint8_t fi = thrust_N < kBandMin ? 1 : thrust_N > kBandMax ? 3 : 2;
      cmd.shown.force_indicator = visual ? fi : 0;
      cmd.shown.acoustic_cue = acoustic ? fi : 0;
    } else {
      cmd.x_d_W = s.p_W;
      cmd.v_d_W = s.v_W;
      cmd.shown.force_indicator = 0;
      cmd.shown.acoustic_cue = 0;
    }
    if (cmd.shown.trial_running) {
      if (contact && push_ticks_++ > 2000) {  // after the approach and the ramp
        sum_thrust += thrust_N;
        ++n_thrust;
        if (thrust_N >= kBandMin && thrust_N <= kBandMax) ++n_in_band;
      }
    }
    display.Write(cmd);
  }
  void Run(double seconds) {
    for (int i = 0; i < static_cast<int>(seconds * 1000.0); ++i) Tick();
  }
  /// One trial of `seconds`, then back to the start (the session resets the device).
  void Trial(uint32_t n, double seconds) {
    sum_thrust = 0.0;
    n_thrust = n_in_band = push_ticks_ = 0;
    StartTrial(n);
    Run(seconds);
    StopTrial();
    Run(0.2);
  }
  double mean_thrust() const { return n_thrust ? sum_thrust / n_thrust : 0.0; }
  double in_band() const { return n_thrust ? double(n_in_band) / n_thrust : 0.0; }
  const SimulatedStudent& student() const { return *display.human().student(); }

  static constexpr double kWallZ = 0.05;
  SimulatedDisplay display;
  DeviceCommand cmd;
  bool contact = false, visual = false, acoustic = false;
  Eigen::Vector3d x_lock = Eigen::Vector3d::Zero();
  double thrust_N = 0.0, sum_thrust = 0.0;
  long n_thrust = 0, n_in_band = 0, push_ticks_ = 0;
};

/// Drives a student directly, one 1 ms step per call, with the hand held still.
struct Bench {
  explicit Bench(const StudentConfig& c) : student(c) { shown.trial_running = true; }
  void Step() {
    Sensation s;
    s.t_s = static_cast<double>(k) * 1e-3;
    s.dt_s = 1e-3;
    s.shown = &shown;
    student.Step(s);
    ++k;
  }
  SimulatedStudent student;
  Presentation shown;
  long k = 0;
};

StudentConfig Calm(double tau_s, double kp = 2.0, double ts = 0.1) {
  StudentConfig c;
  c.kp_per_s = kp;
  c.ts_s = ts;
  c.tau_s = tau_s;
  c.tremor_N = 0.0;
  return c;
}

// ---------------------------------------------------------------------------------------------
// Within a trial: eq. 4.8.

TEST(SimulatedStudent, ReactionToAStepHasGainLagAndDeadTime) {
  const double kp = 2.0, ts = 0.1, tau = 0.15;
  Bench b(Calm(tau, kp, ts));
  for (int i = 0; i < 1000; ++i) b.Step();
  EXPECT_TRUE(b.student.trace().pushing);  // pushed against the (immobile) work piece
  const double c0 = b.student.trace().correction_N;
  EXPECT_EQ(c0, 0.0);
  // A spoken "apply larger force": a step of the perceived error.
  b.shown.verbal_cue = 1;
  b.shown.verbal_cue_seq = 1;
  b.Step();
  const double e = b.student.trace().input_N;
  EXPECT_NEAR(e, kSignCueN, 4.0 * kChannels[static_cast<int>(Channel::kVerbal)].sigma_N);
  const long n_tau = std::lround(tau / 1e-3);
  // Dead time: nothing for τ; then the lag's exact step response K_p·e·(1 − a^k).
  for (long i = 1; i < n_tau; ++i) {
    b.Step();
    ASSERT_EQ(b.student.trace().reaction_N_per_s, 0.0) << "tick " << i;
  }
  const double a = std::exp(-1e-3 / ts);
  for (long k = 1; k <= 1000; ++k) {
    b.Step();
    ASSERT_NEAR(b.student.trace().reaction_N_per_s, kp * e * (1.0 - std::pow(a, k)), 1e-9)
        << "tick " << k;
  }
  // After ≫ T_s the reaction is K_p·e, measured on the output: the force rises at K_p·e N/s.
  const double c1 = b.student.trace().correction_N;
  const double thrust1 = b.student.trace().thrust_N;
  for (int i = 0; i < 500; ++i) b.Step();
  EXPECT_NEAR((b.student.trace().correction_N - c1) / 0.5, kp * e, 1e-3 * kp * e);
  EXPECT_NEAR((b.student.trace().thrust_N - thrust1) / 0.5, kp * e, 1e-3 * kp * e);
}

TEST(SimulatedStudent, DeadTimeIsExactToTheTick) {
  for (const double tau : {0.0, 0.001, 0.037, 0.25, 1.0}) {
    Bench b(Calm(tau));
    for (int i = 0; i < 1000; ++i) b.Step();
    b.shown.verbal_cue = 2;  // "apply less force"
    b.shown.verbal_cue_seq = 1;
    long first = -1;
    for (long i = 0; i < 1200 && first < 0; ++i) {
      b.Step();
      if (b.student.trace().reaction_N_per_s != 0.0) first = i;
    }
    EXPECT_EQ(first, std::lround(tau / 1e-3)) << "tau " << tau;
  }
}

TEST(SimulatedStudent, TheOutputKeepsItsCorrectionOnceTheCueEnds) {
  Bench b(Calm(0.2));
  for (int i = 0; i < 1000; ++i) b.Step();
  b.shown.verbal_cue = 1;
  b.shown.verbal_cue_seq = 1;
  for (int i = 0; i < 4000; ++i) b.Step();  // the cue is acted on for kVerbalHoldS
  const double c = b.student.trace().correction_N;
  EXPECT_GT(c, 0.5 * 2.0 * kSignCueN * (kVerbalHoldS - 0.3));
  for (int i = 0; i < 2000; ++i) b.Step();
  EXPECT_NEAR(b.student.trace().correction_N, c, 1e-6);  // the lag's tail only
}

TEST(SimulatedStudent, ApproachesThenDrillsAtHisPlan) {
  DrillRig r("student:plan=40,tremor=0,seed=3");
  r.Trial(1, 8.0);
  EXPECT_TRUE(r.contact);
  EXPECT_NEAR(r.mean_thrust(), 40.0, 0.3);
  EXPECT_GT(r.in_band(), 0.95);
}

TEST(SimulatedStudent, StopsPushingADeadTimeAfterTheScreenSaysTheEndPointAndHolds) {
  DrillRig r("student:plan=40,tremor=0,seed=3");
  r.StartTrial(1);
  r.Run(4.0);
  ASSERT_TRUE(r.contact);
  ASSERT_TRUE(r.student().trace().pushing);
  EXPECT_NEAR(r.thrust_N, 40.0, 1.0);
  r.cmd.shown.end_point_reached = true;  // T_simstop: the screen says "done"
  const double tau = r.student().config().tau_s;
  r.Run(tau - 0.02);
  EXPECT_TRUE(r.student().trace().pushing) << "he reacts after his dead time, not before";
  EXPECT_GT(r.thrust_N, 30.0);
  r.Run(0.5);
  EXPECT_FALSE(r.student().trace().pushing);
  EXPECT_LT(std::abs(r.thrust_N), 2.0) << "he holds the tool without pushing";
  const double z = r.x_lock.z();
  r.Run(2.0);
  EXPECT_LT(r.x_lock.z() - z, 1e-4) << "the drill stays at the end point (v = Λ f²)";
  // The next trial he drills again.
  r.StopTrial();
  r.cmd.shown.end_point_reached = false;
  r.Run(0.5);
  r.StartTrial(2);
  r.Run(4.0);
  EXPECT_TRUE(r.student().trace().pushing);
  EXPECT_NEAR(r.thrust_N, 40.0, 2.0);
}

TEST(SimulatedStudent, VisualIndicatorBringsHimIntoTheBandWithinATrial) {
  DrillRig alone("student:plan=30,tremor=0.5,seed=3");
  DrillRig shown("student:plan=30,tremor=0.5,seed=3");
  shown.visual = true;
  alone.Trial(1, 10.0);
  shown.Trial(1, 10.0);
  EXPECT_LT(alone.in_band(), 0.05);
  EXPECT_GT(shown.in_band(), 0.7);
  EXPECT_GT(shown.student().trace().correction_N, kBandMin - 30.0 - 1.0);
}

TEST(SimulatedStudent, FdPassiveHandLearnsTheTrainersForce) {
  DrillRig r("student:plan=30,tremor=0,seed=3");
  r.cmd.shown.avatar = true;  // FD: he watches the trainer's avatar
  r.cmd.f_render_W = Eigen::Vector3d(0, 0, 40.5);
  r.Trial(1, 5.0);
  core::ToolState s;
  r.display.Read(s);
  EXPECT_LT(std::abs(s.p_W.z()), 0.06);  // held his hand (the spring gives 40.5/800 m)
  r.cmd.f_render_W.setZero();
  r.cmd.shown.avatar = false;
  r.StartTrial(2);
  r.Tick();
  const auto& st = r.student();
  EXPECT_EQ(st.trials_learned(), 1u);
  // The felt force is the force to learn: e ≈ 40.5 − 30 with Weber noise averaged over 5 s.
  EXPECT_NEAR(st.last_trial_error_N(), 10.5, 1.0);
  const TwoRateConstants k;
  EXPECT_NEAR(st.learned_N(), (k.b_fast + k.b_slow) * st.last_trial_error_N(), 1e-12);
}

TEST(SimulatedStudent, FvlCorrectionOnTheHandRaisesHisForce) {
  DrillRig r("student:plan=34,tremor=0,seed=3");
  r.StartTrial(1);
  r.Run(5.0);
  const double before = r.student().trace().correction_N;
  EXPECT_LT(std::abs(before), 1.0);                // nothing foreign yet (at most a false alarm)
  r.cmd.f_render_W = Eigen::Vector3d(0, 0, 20.0);  // a correction pushing his hand forward
  r.Run(2.0);
  EXPECT_GT(r.student().trace().correction_N - before, 5.0);
}

TEST(SimulatedStudent, AcousticCueCorrectsHimLikeTheIndicatorOnlyNoisier) {
  DrillRig r("student:plan=48,tremor=0,seed=3");
  r.acoustic = true;
  r.Trial(1, 10.0);
  EXPECT_LT(r.student().trace().correction_N, 48.0 - kBandMax);  // "excessive": push less
  EXPECT_GT(r.in_band(), 0.6);
}

TEST(SimulatedStudent, ControlStudentImprovesFromThePictureAlone) {
  DrillRig r("student:plan=30.5,tremor=0.6,seed=21");
  const double correct = 40.5;
  for (uint32_t n = 1; n <= 10; ++n) r.Trial(n, 8.0);
  r.StartTrial(11);
  r.Tick();
  EXPECT_EQ(r.student().trials_learned(), 10u);
  const double err = correct - r.student().planned_N();
  EXPECT_LT(std::abs(err), 5.0);
  EXPECT_GT(r.student().learner().x_fast(), 0.0);
  EXPECT_GT(r.student().learner().x_slow(), 0.0);
}

// ---------------------------------------------------------------------------------------------
// Across trials: the two-rate model.

TEST(TwoRateLearner, ConvergesTowardsTheBandAndShowsFastAndSlowProcesses) {
  TwoRateLearner l;
  const double plan = 32.5, correct = 40.5;  // bias −8 N (the population's median)
  int first_in_band = -1;
  double fast_max = 0.0, slow_prev = 0.0;
  for (int n = 1; n <= 60; ++n) {
    l.Update(correct - (plan + l.x()));
    if (first_in_band < 0 && std::abs(correct - (plan + l.x())) < 3.5) first_in_band = n;
    if (n == 3) {
      EXPECT_GT(l.x_fast(), 3.0 * l.x_slow());  // early: the fast process leads
    }
    EXPECT_GT(l.x_slow(), slow_prev);  // the slow one keeps growing
    slow_prev = l.x_slow();
    fast_max = std::max(fast_max, l.x_fast());
  }
  EXPECT_EQ(first_in_band, 5);            // the calibration (README)
  EXPECT_LT(l.x_fast(), fast_max - 0.5);  // ...while the fast one gives way to it
  EXPECT_LT(std::abs(correct - (plan + l.x())), 1.6);

  // Spontaneous recovery (Smith et al. 2006, Fig. 3): adapt, de-adapt until x ≈ 0, then no
  // error (error clamp): the fast state forgets first and x comes back towards the adapted
  // sign.
  TwoRateLearner s;
  for (int n = 0; n < 200; ++n) s.Update(10.0 - s.x());
  while (s.x() > 0.0) s.Update(-10.0 - s.x());
  EXPECT_LT(s.x_fast(), 0.0);
  EXPECT_GT(s.x_slow(), 0.0);
  for (int n = 0; n < 20; ++n) s.Update(0.0);
  EXPECT_GT(s.x(), 0.5);
}

TEST(EmkenLearner, IsFTimesXPlusGTimesE) {
  EmkenConstants c;
  c.f = 0.8;
  c.g = 0.3;
  EmkenLearner l(c);
  l.Update(10.0);
  EXPECT_DOUBLE_EQ(l.x(), 3.0);
  l.Update(-2.0);
  EXPECT_DOUBLE_EQ(l.x(), 0.8 * 3.0 - 0.6);
}

TEST(EmkenLearner, AdaptsIncompletelyAndSlacksWhenTheErrorIsTakenAway) {
  // The median student (bias −8 N) with a noise-free error: inside the band after 5 trials
  // (the calibration, as for the two-rate model), converging to the residual g·8/(1 − f + g)
  // of the effort term, not to 0.
  EmkenLearner l;
  const double plan = 32.5, correct = 40.5;
  int first_in_band = -1;
  for (int n = 1; n <= 200; ++n) {
    l.Update(correct - (plan + l.x()));
    if (first_in_band < 0 && std::abs(correct - (plan + l.x())) < 3.5) first_in_band = n;
  }
  EXPECT_EQ(first_in_band, 4);
  const EmkenConstants& c = l.constants();
  const double x_inf = c.g * 8.0 / (1.0 - c.f + c.g);
  EXPECT_NEAR(l.x(), x_inf, 1e-9);
  EXPECT_GT(correct - (plan + l.x()), 1.0);  // a residual error remains
  // Guidance that takes the error away (e = 0): the learned change decays as f^n (slacking),
  // while the two-rate model's slow process keeps most of it.
  const double x0 = l.x();
  for (int n = 0; n < 10; ++n) l.Update(0.0);
  EXPECT_NEAR(l.x(), x0 * std::pow(c.f, 10), 1e-9);
  TwoRateLearner t;
  for (int n = 0; n < 200; ++n) t.Update(correct - (plan + t.x()));
  const double t0 = t.x();
  for (int n = 0; n < 10; ++n) t.Update(0.0);
  EXPECT_GT(t.x() / t0, l.x() / x0);
}

TEST(EmkenLearner, ChosenByNameForAStudentAndAPopulation) {
  EXPECT_EQ(ParseLearner("two-rate"), LearnerKind::kTwoRate);
  EXPECT_EQ(ParseLearner("emken"), LearnerKind::kEmken);
  EXPECT_STREQ(LearnerName(LearnerKind::kEmken), "emken");
  EXPECT_THROW(ParseLearner("Emken"), core::InputError);
  const OperatorConfig p = ParseOperator("population:seed=9,index=4,learner=emken");
  EXPECT_EQ(p.student.learner, LearnerKind::kEmken);
  EXPECT_EQ(ParseOperator("population:seed=9,index=4").student.learner, LearnerKind::kTwoRate);
  const OperatorConfig s = ParseOperator("student:learner=emken,emken_f=0.9,emken_g=0.1");
  EXPECT_EQ(s.student.learner, LearnerKind::kEmken);
  SimulatedStudent st(s.student);
  st.Learn(10.0);
  EXPECT_DOUBLE_EQ(st.learned_N(), 1.0);
  EXPECT_DOUBLE_EQ(st.planned_N(), s.student.plan_N + 1.0);
  EXPECT_DOUBLE_EQ(st.learner().x(), 0.0);  // the two-rate state is not used
  // The spec of a population student reproduces its learner.
  const OperatorConfig back = ParseOperator(StudentSpec(p.student));
  EXPECT_EQ(back.student.learner, LearnerKind::kEmken);
}

TEST(TwoRateLearner, PublishedConstantsAreSmith2006) {
  const TwoRateConstants p = SmithPublishedConstants();
  EXPECT_DOUBLE_EQ(p.a_fast, 0.92);
  EXPECT_DOUBLE_EQ(p.b_fast, 0.03);
  EXPECT_DOUBLE_EQ(p.a_slow, 0.996);
  EXPECT_DOUBLE_EQ(p.b_slow, 0.004);
  const TwoRateConstants d;  // one gain scale on B, retention as published
  EXPECT_DOUBLE_EQ(d.a_fast, p.a_fast);
  EXPECT_DOUBLE_EQ(d.a_slow, p.a_slow);
  EXPECT_DOUBLE_EQ(d.b_fast / p.b_fast, d.b_slow / p.b_slow);
}

TEST(SimulatedStudent, LearningDependsOnlyOnThePerceivedErrors) {
  // The same student under two channel configurations (what two strategies would give).
  DrillRig control("student:plan=30,tremor=0.5,seed=11");
  DrillRig visual("student:plan=30,tremor=0.5,seed=11");
  visual.visual = true;
  std::vector<double> e_control, e_visual;
  for (uint32_t n = 1; n <= 5; ++n) {
    control.Trial(n, 8.0);
    visual.Trial(n, 8.0);
    if (n > 1) {  // learned from trial n − 1 when trial n started
      e_control.push_back(control.student().last_trial_error_N());
      e_visual.push_back(visual.student().last_trial_error_N());
    }
  }
  ASSERT_EQ(control.student().trials_learned(), 4u);
  ASSERT_EQ(visual.student().trials_learned(), 4u);
  // The learning constants are the student's, not the channel's.
  const TwoRateConstants& a = control.student().learner().constants();
  const TwoRateConstants& b = visual.student().learner().constants();
  EXPECT_EQ(a.a_fast, b.a_fast);
  EXPECT_EQ(a.b_fast, b.b_fast);
  EXPECT_EQ(a.a_slow, b.a_slow);
  EXPECT_EQ(a.b_slow, b.b_slow);
  // Each learned state is reproduced exactly by a fresh student fed that sequence of perceived
  // errors, and either sequence gives the same plans in either student: nothing but e(n)
  // enters the learning.
  for (const auto* seq : {&e_control, &e_visual}) {
    SimulatedStudent s1(control.student().config()), s2(visual.student().config());
    for (double e : *seq) {
      s1.Learn(e);
      s2.Learn(e);
      EXPECT_EQ(s1.planned_N(), s2.planned_N());
    }
    const DrillRig& r = seq == &e_control ? control : visual;
    EXPECT_EQ(s1.learned_N(), r.student().learned_N());
  }
  // What differed is what reached him: the indicator added its errors to the picture's.
  EXPECT_NE(e_control, e_visual);
}

TEST(SimulatedStudent, ChannelNoiseAloneMakesTheDifference) {
  // Trial-level model: the same learner, the same true plan error; one group reads only the
  // Fig. 5.4 picture, the other also feels the trainer's force (FD). Only the channels' noise
  // differs, and with it how much he adopts per trial and the spread of the learned plans.
  const int students = 400, trials = 15;
  const double bias = -8.0;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double sd_pic = kChannels[static_cast<int>(Channel::kPicture)].sigma_N;
  const ChannelConstants& hap = kChannels[static_cast<int>(Channel::kHaptic)];
  const double sd_fd = (hap.weber * 40.5 + hap.sigma_N) / std::sqrt(5.0 / kGlanceS);
  double var[2] = {0.0, 0.0}, mean[2] = {0.0, 0.0};
  for (int g = 0; g < 2; ++g) {
    for (int i = 0; i < students; ++i) {
      TwoRateLearner l;
      for (int n = 0; n < trials; ++n) {
        const double truth = -(bias + l.x());
        std::array<double, kChannelCount> e{}, sd{};
        std::array<bool, kChannelCount> on{};
        const int p = static_cast<int>(Channel::kPicture), h = static_cast<int>(Channel::kHaptic);
        e[p] = truth + sd_pic * n01(rng);
        sd[p] = sd_pic;
        on[p] = true;
        if (g == 1) {
          e[h] = truth + sd_fd * n01(rng);
          sd[h] = sd_fd;
          on[h] = true;
        }
        double sigma = 0.0;
        const double combined = CombineTrialErrors(e, sd, on, &sigma);
        l.Update(ShrinkError(combined, sigma, StudentConfig{}.prior_sd_N));
      }
      const double err = bias + l.x();
      mean[g] += err / students;
      var[g] += err * err / students;
    }
    var[g] -= mean[g] * mean[g];
  }
  // Nearly the same learning on average (the picture's 3 N against a 10 N prior shrinks each
  // step by only 8 %), but the noisier channel spreads the plans far more.
  EXPECT_NEAR(mean[0], mean[1], 0.3);
  EXPECT_GT(var[0], 10.0 * var[1]);
}

TEST(ShrinkError, AdoptsLessOfANoisierEstimate) {
  EXPECT_DOUBLE_EQ(ShrinkError(6.0, 0.0, 10.0), 6.0);
  EXPECT_DOUBLE_EQ(ShrinkError(6.0, 10.0, 10.0), 3.0);
  EXPECT_DOUBLE_EQ(ShrinkError(6.0, HUGE_VAL, 10.0), 0.0);  // nothing perceived
}

TEST(CombineTrialErrors, WeighsByReliability) {
  std::array<double, kChannelCount> e{}, sd{};
  std::array<bool, kChannelCount> on{};
  EXPECT_EQ(CombineTrialErrors(e, sd, on), 0.0);
  e[0] = 10.0;
  sd[0] = 1.0;
  on[0] = true;
  e[4] = 0.0;
  sd[4] = 3.0;
  on[4] = true;
  double sigma = 0.0;
  EXPECT_NEAR(CombineTrialErrors(e, sd, on, &sigma), 10.0 * 1.0 / (1.0 + 1.0 / 9.0), 1e-12);
  EXPECT_NEAR(sigma, 1.0 / std::sqrt(1.0 + 1.0 / 9.0), 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Trainer.

TEST(SimulatedTrainer, DrillsAtTheBandCentreWithNaturalVariability) {
  DrillRig r("trainer:seed=4");
  std::vector<double> means;
  for (uint32_t n = 1; n <= 5; ++n) {
    r.Trial(n, 8.0);
    means.push_back(r.mean_thrust());
    EXPECT_NEAR(r.mean_thrust(), 40.5, 2.5);
    EXPECT_GT(r.in_band(), 0.9);
  }
  EXPECT_NE(means[0], means[1]);  // trial-to-trial variation
}

TEST(SimulatedTrainer, DisplacesAlongTheObservationAxisByTheStudentsError) {
  // FD v2 / FVL: the student's force on his hand makes him the observer.
  DrillRig r("trainer:seed=4,observe=y,observe_gain=0.002,observe_lag=0.25");
  r.cmd.f_render_W = Eigen::Vector3d(0, 0, -30.5);
  r.StartTrial(1);
  r.cmd.shown.peer_valid = true;
  r.cmd.shown.peer_force_W = Eigen::Vector3d(0, 0, 30.5);  // the student plots 10 N low
  r.Run(3.0);
  const SimulatedTrainer& t = *r.display.human().trainer();
  ASSERT_TRUE(t.holding());
  EXPECT_NEAR(t.dy_m(), 0.002 * 10.0, 1e-4);
  core::ToolState s;
  r.display.Read(s);
  EXPECT_NEAR(s.p_W.y(), 0.02, 0.005);  // his hand followed (the arm spring)
  r.cmd.shown.peer_force_W = Eigen::Vector3d(0, 0, 90.0);
  r.Run(3.0);
  EXPECT_NEAR(t.dy_m(), -0.05, 1e-4);  // clamped to observe_max
}

TEST(SimulatedTrainer, DoesNotDisplaceWhilePerforming) {
  // FD v1: nothing on his hand, he drills; the student's plot does not move him off his line
  // (a displacement built up against the drilling scene sprang free at a switch).
  DrillRig r("trainer:seed=4,observe=y,observe_gain=0.002,observe_lag=0.25");
  r.StartTrial(1);
  r.cmd.shown.peer_valid = true;
  r.cmd.shown.peer_force_W = Eigen::Vector3d(0, 0, 30.5);
  r.Run(3.0);
  const SimulatedTrainer& t = *r.display.human().trainer();
  EXPECT_FALSE(t.holding());
  EXPECT_EQ(t.dy_m(), 0.0);
}

TEST(SimulatedPeople, TheHandsForceChangesAtMostByTheArmsRate) {
  // An arm is a low-pass system: whatever the display does (here the student's force on the
  // trainer's hand appears as a 60 N step mid-trial) the hand's force changes by at most
  // kMaxHandForceRateNps per second.
  for (const char* spec : {"trainer:seed=2", "student"}) {
    DrillRig r(spec);
    r.StartTrial(1);
    r.Run(1.0);
    r.cmd.f_render_W = Eigen::Vector3d(0, 0, -60.0);
    r.cmd.shown.avatar = true;  // the student: FD's avatar appears, he holds still
    Eigen::Vector3d last = r.display.human_force_W();
    double max_df = 0.0;
    for (int i = 0; i < 2000; ++i) {
      r.Run(1e-3);
      max_df = std::max(max_df, (r.display.human_force_W() - last).norm());
      last = r.display.human_force_W();
    }
    EXPECT_LE(max_df, kMaxHandForceRateNps * 1e-3 + 1e-9) << spec;
    EXPECT_GT(max_df, 0.0) << spec;
  }
}

TEST(SimulatedTrainer, HoldsStillInHvo) {
  for (const char* spec : {"trainer:hold=1", "trainer:seed=2"}) {
    DrillRig r(spec);
    if (std::string(spec).find("hold") == std::string::npos) {
      r.cmd.f_render_W = Eigen::Vector3d(0, 0, -30.0);  // the student's force on his hand
    }
    r.StartTrial(1);
    r.Run(3.0);
    EXPECT_TRUE(r.display.human().trainer()->holding()) << spec;
    core::ToolState s;
    r.display.Read(s);
    EXPECT_LT(std::abs(s.p_W.z()), 0.045) << spec;  // did not approach (≈ 30/800 m give)
    EXPECT_FALSE(r.contact) << spec;
  }
}

// FD v2 / FVL: the student's force on his hand made him hold still; when it vanishes (the
// student stopped), he keeps holding — he does not start drilling into free space — and in the
// next trial, with nothing on his hand, he performs again.
TEST(SimulatedTrainer, KeepsHoldingWhenTheStudentsForceVanishesUntilTheTrialEnds) {
  DrillRig r("trainer:seed=2");
  r.cmd.f_render_W = Eigen::Vector3d(0, 0, -30.0);
  r.StartTrial(1);
  r.Run(2.0);
  ASSERT_TRUE(r.display.human().trainer()->holding());
  core::ToolState s;
  r.display.Read(s);
  const double z = s.p_W.z();
  r.cmd.f_render_W.setZero();  // the student let go
  r.Run(3.0);
  EXPECT_TRUE(r.display.human().trainer()->holding());
  EXPECT_FALSE(r.display.human().trainer()->pushing());
  r.display.Read(s);
  EXPECT_LT(std::abs(s.p_W.z() - z), 0.045) << "he moved off along the task axis";
  EXPECT_FALSE(r.contact);
  r.StartTrial(2);
  r.Run(4.0);
  EXPECT_FALSE(r.display.human().trainer()->holding());
  EXPECT_TRUE(r.display.human().trainer()->pushing()) << "a new trial: he performs again";
}

TEST(SimulatedTrainer, StopsDrillingWhenTheScreenSaysTheEndPointIsReached) {
  DrillRig r("trainer:seed=2");
  r.StartTrial(1);
  r.Run(4.0);
  ASSERT_TRUE(r.contact);
  ASSERT_TRUE(r.display.human().trainer()->pushing());
  r.cmd.shown.end_point_reached = true;  // T_simstop on his screen
  r.Run(1.0);
  EXPECT_FALSE(r.display.human().trainer()->pushing());
  core::ToolState s;
  r.display.Read(s);
  const double z = s.p_W.z();
  r.Run(2.0);
  r.display.Read(s);
  EXPECT_NEAR(s.p_W.z(), z, 1e-3) << "he holds the tool at the end point, he does not drill on";
  EXPECT_LT(std::abs(s.f_meas_W.z()), 5.0) << "no thrust left";
}

// ---------------------------------------------------------------------------------------------
// Real-time safety.

TEST(SimulatedPeople, StepAndWriteNeverAllocate) {
  ASSERT_TRUE(rt::AllocCounter::Available());
  for (const char* spec : {"student:seed=1", "trainer:seed=1", "population:seed=3,index=1"}) {
    DrillRig r(spec);
    r.visual = r.acoustic = true;
    r.cmd.shown.peer_valid = true;
    r.cmd.shown.peer_force_W = Eigen::Vector3d(0, 0, 35.0);
    r.StartTrial(1);
    r.Run(0.1);
    const uint64_t before = rt::AllocCounter::ArmedAllocations();
    rt::AllocCounter::ArmThisThread();
    r.Run(4.0);
    r.cmd.shown.verbal_cue = 3;
    r.cmd.shown.verbal_cue_seq = 9;
    r.Run(1.0);
    r.StopTrial();
    r.Run(0.5);
    r.StartTrial(2);  // learning at the trial change
    r.Run(1.0);
    rt::AllocCounter::DisarmThisThread();
    EXPECT_EQ(rt::AllocCounter::ArmedAllocations() - before, 0u) << spec;
  }
}

// ---------------------------------------------------------------------------------------------
// Population and parsing.

TEST(Population, IsSeededIndependentOfSizeAndWithinItsRanges) {
  const auto a = MakePopulation(42, 300), b = MakePopulation(42, 10);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(StudentSpec(a[i]), StudentSpec(b[i]));
  EXPECT_NE(StudentSpec(MakePopulation(43, 1)[0]), StudentSpec(a[0]));
  double mean_bias = 0.0;
  const TwoRateConstants k;
  for (const StudentConfig& c : a) {
    EXPECT_GE(c.kp_per_s, 0.3);
    EXPECT_LE(c.kp_per_s, 6.0);
    EXPECT_GE(c.tau_s, 0.12);
    EXPECT_LE(c.tau_s, 0.35);
    EXPECT_GE(c.ts_s, 0.05);
    EXPECT_DOUBLE_EQ(c.plan_N, c.target_N + c.bias_N);
    EXPECT_EQ(c.learning.b_fast, k.b_fast);  // never drawn
    EXPECT_EQ(c.learning.b_slow, k.b_slow);
    mean_bias += c.bias_N / a.size();
  }
  EXPECT_NEAR(mean_bias, -8.0, 1.5);
}

TEST(Population, SpecRoundTripsAndPopulationSpecDrawsTheSameStudent) {
  const StudentConfig d = DrawStudent(9, 4);
  const OperatorConfig p = ParseOperator("population:seed=9,index=4");
  EXPECT_EQ(p.kind, OperatorKind::kStudent);
  EXPECT_EQ(StudentSpec(p.student), StudentSpec(d));
  const OperatorConfig r = ParseOperator(StudentSpec(d));
  EXPECT_EQ(r.student.kp_per_s, d.kp_per_s);
  EXPECT_EQ(r.student.tau_s, d.tau_s);
  EXPECT_EQ(r.student.plan_N, d.plan_N);
  EXPECT_EQ(r.student.seed, d.seed);
}

TEST(ParseOperator, StudentAndTrainerKeys) {
  const OperatorConfig s = ParseOperator("student:kp=2,ts=0.1,tau=0.3,bias=-5,axis=-z,seed=8");
  EXPECT_EQ(s.kind, OperatorKind::kStudent);
  EXPECT_DOUBLE_EQ(s.student.kp_per_s, 2.0);
  EXPECT_DOUBLE_EQ(s.student.plan_N, 40.5 - 5.0);  // plan = target + bias
  EXPECT_EQ(s.student.arm.axis, -Eigen::Vector3d::UnitZ());
  EXPECT_EQ(s.student.seed, 8u);
  EXPECT_DOUBLE_EQ(ParseOperator("student:bias=-5,plan=39").student.plan_N, 39.0);
  const OperatorConfig t = ParseOperator("trainer:observe=x,hold=1,force=41");
  EXPECT_EQ(t.kind, OperatorKind::kTrainer);
  EXPECT_EQ(t.trainer.observe_axis, Eigen::Vector3d::UnitX());
  EXPECT_TRUE(t.trainer.hold);
  EXPECT_DOUBLE_EQ(t.trainer.force_N, 41.0);
}

std::string ErrorOf(const std::string& spec) {
  try {
    ParseOperator(spec);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ParseOperator, StudentAndTrainerErrorsNameTheKeyAndTheAcceptedValues) {
  const std::string unknown = ErrorOf("student:kq=1");
  EXPECT_NE(unknown.find("'kq'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("kp"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("tau"), std::string::npos) << unknown;
  const std::string tau = ErrorOf("student:tau=1.5");
  EXPECT_NE(tau.find("tau must be in [0, 1] s"), std::string::npos) << tau;
  EXPECT_NE(ErrorOf("student:kp=abc").find("'kp' needs a finite number"), std::string::npos);
  EXPECT_NE(ErrorOf("student:kp=-1").find("kp must be >= 0"), std::string::npos);
  EXPECT_NE(ErrorOf("student:ts=-0.1").find("ts must be >= 0"), std::string::npos);
  EXPECT_NE(ErrorOf("student:band_min=45").find("band_min"), std::string::npos);
  EXPECT_NE(ErrorOf("student:seed=-3").find("'seed' needs a non-negative integer"),
            std::string::npos);
  EXPECT_NE(ErrorOf("trainer:hold=2").find("'hold' accepts 0, 1"), std::string::npos);
  EXPECT_NE(ErrorOf("trainer:observe=z").find("observe must be perpendicular"), std::string::npos);
  EXPECT_NE(ErrorOf("trainer:observe=q").find("x, y, z, -x, -y, -z"), std::string::npos);
  EXPECT_NE(ErrorOf("trainer:drift_time=0").find("drift_time"), std::string::npos);
  EXPECT_NE(ErrorOf("population:seed=1,index=x").find("'index'"), std::string::npos);
  EXPECT_NE(ErrorOf("population:kp=1").find("accepted: index, learner, seed"), std::string::npos);
  EXPECT_NE(ErrorOf("population:learner=bayes").find("key 'learner'"), std::string::npos);
  EXPECT_NE(ErrorOf("student:learner=bayes").find("accepted: two-rate, emken"), std::string::npos);
  EXPECT_NE(ErrorOf("student:learner=emken,emken_f=1.5").find("emken_f"), std::string::npos);
  EXPECT_NE(ErrorOf("dance").find("student, trainer, population"), std::string::npos);
}

TEST(SimulatedOperator, StepIsForceForTheStatelessOperators) {
  for (const char* spec : {"idle", "sine:amplitude=3,frequency=0.5,tremor=1", "force:force=40",
                           "track:to=0.1,speed=0.02"}) {
    SimulatedOperator op(ParseOperator(spec));
    Presentation shown;
    shown.trial_running = true;
    Sensation s;
    s.shown = &shown;
    s.t_s = 0.73;
    s.p_W = Eigen::Vector3d(0.001, 0.002, 0.01);
    s.v_W = Eigen::Vector3d(0.0, 0.0, 0.01);
    s.f_render_W = Eigen::Vector3d(0, 0, 5);
    EXPECT_EQ(op.Step(s), op.Force(s.t_s, s.p_W, s.v_W, s.p0_W)) << spec;
  }
}

}  // namespace
}  // namespace hvt::device

namespace hvt::device {
namespace {

TEST(WithdrawForce, PullsOutAlongTheHoleFirstThenHome) {
  ArmConfig arm;  // axis +z, 800 N/m, strongest push 120 N
  const Eigen::Vector3d home(0.0, 0.0, 0.0);
  // 25 mm deep in the bone and 4 cm off home across the axis: straight back along the axis,
  // nothing across it (a drill is not levered sideways out of its hole).
  Eigen::Vector3d f =
      WithdrawForce(home, Eigen::Vector3d(0.04, 0.0, 0.025), Eigen::Vector3d::Zero(), arm);
  EXPECT_LT(f.z(), 0.0);
  EXPECT_EQ(f.x(), 0.0);
  EXPECT_EQ(f.y(), 0.0);
  EXPECT_LE(f.norm(), arm.max_force_N / 3.0 + 1e-9);
  // Out of the hole (within 5 mm of home along the axis): the spring takes him home.
  f = WithdrawForce(home, Eigen::Vector3d(0.04, 0.0, 0.004), Eigen::Vector3d::Zero(), arm);
  EXPECT_LT(f.x(), 0.0);
  EXPECT_LT(f.z(), 0.0);
  // Behind home along the axis: straight home too.
  f = WithdrawForce(home, Eigen::Vector3d(0.0, 0.0, -0.02), Eigen::Vector3d::Zero(), arm);
  EXPECT_GT(f.z(), 0.0);
}

}  // namespace
}  // namespace hvt::device
