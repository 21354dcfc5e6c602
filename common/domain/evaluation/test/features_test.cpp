#include "hvt/evaluation/features.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hvt/core/error.hpp"

namespace hvt::evaluation {
namespace {

// A constructed drilling trial at 1 kHz (t = k / 1000 s):
//   0–2 s free space, 0 N;  SIM_START at 2 s;
//   2–3 s contact, 20 N, 0 m/s;
//   3–13 s drilling, 40 N (correct), 0.010 m/s;
//   13–15 s drilling, 50 N (too large), 0.014 m/s;  SIM_STOP at 15 s; then free space.
std::vector<Sample> ConstructedTrial() {
  std::vector<Sample> v;
  for (int k = 0; k < 20000; ++k) {
    Sample s;
    s.t_s = k / 1000.0;
    if (k < 2000 || k >= 15000) {
      s.scene_state = 0;
    } else if (k < 3000) {
      s.scene_state = 1;
      s.thrust_N = 20.0;
    } else if (k < 13000) {
      s.scene_state = 2;
      s.thrust_N = 40.0;
      s.feed_velocity_mps = 0.010;
    } else {
      s.scene_state = 2;
      s.thrust_N = 50.0;
      s.feed_velocity_mps = 0.014;
    }
    s.depth_m = k >= 3000 ? 0.01 * (k - 3000) / 1000.0 : 0.0;
    v.push_back(s);
  }
  return v;
}

TrialMarks Marks() {
  TrialMarks m;
  m.sim_start_s = 2.0;
  m.drill_start_s = 3.0;
  m.sim_stop_s = 15.0;
  return m;
}

constexpr double kTol = 1e-6;

TEST(EvaluationFeatures, Table51FeaturesOfAConstructedTrial) {
  const TrialMetrics m = EvaluateTrial(ConstructedTrial(), Marks(), EvaluationConfig{});
  const Features& f = m.features;
  EXPECT_NEAR(f.T_w, 13.0, kTol);
  EXPECT_NEAR(f.T_cor, 10.0, kTol);
  EXPECT_NEAR(f.T_dr, 12.0, kTol);
  EXPECT_NEAR(f.F_w, (20.0 * 1 + 40.0 * 10 + 50.0 * 2) / 13.0, kTol);
  EXPECT_NEAR(f.F_cor, 40.0, kTol);
  EXPECT_NEAR(f.F_dr, (40.0 * 10 + 50.0 * 2) / 12.0, kTol);
  EXPECT_NEAR(f.v_w, (0.010 * 10 + 0.014 * 2) / 13.0, kTol);
  EXPECT_NEAR(f.v_cor, 0.010, kTol);
  EXPECT_NEAR(f.v_dr, (0.010 * 10 + 0.014 * 2) / 12.0, kTol);
  EXPECT_DOUBLE_EQ(f.T_simstart, 2.0);
  EXPECT_DOUBLE_EQ(f.T_drillstart, 3.0);
  EXPECT_DOUBLE_EQ(f.T_simstop, 15.0);
  EXPECT_NEAR(f.T_wrong, 3.0, kTol);
  EXPECT_NEAR(f.F_wrong, (20.0 + 100.0) / 3.0, kTol);
  EXPECT_NEAR(f.v_wrong, 0.028 / 3.0, kTol);
  EXPECT_EQ(f.samples, 13000);
  EXPECT_EQ(f.non_finite, 0);
}

TEST(EvaluationFeatures, FinishedEarlyCountsTheRemainingTimeAsCorrect) {  // eq. 5.3
  const TrialMetrics m = EvaluateTrial(ConstructedTrial(), Marks(), EvaluationConfig{});
  // Available time 60 − 2 = 58 s; correct 10 s + remaining 45 s.
  EXPECT_NEAR(m.skill_level_percent, 100.0 * 55.0 / 58.0, 1e-4);
  EXPECT_TRUE(m.skillful);
  EXPECT_TRUE(m.finished);
  EXPECT_FALSE(m.closed_by_time_limit);
}

TEST(EvaluationFeatures, OvershootingTheEndPointGivesZero) {
  TrialMarks marks = Marks();
  marks.overshoot = true;
  const TrialMetrics m = EvaluateTrial(ConstructedTrial(), marks, EvaluationConfig{});
  EXPECT_EQ(m.skill_level_percent, 0.0);
  EXPECT_FALSE(m.skillful);
  EXPECT_NEAR(m.features.T_cor, 10.0, kTol);  // the features are still reported
}

TEST(EvaluationFeatures, TrialWithoutSimStopIsClosedByTheLimitAndGetsNoRemainder) {
  TrialMarks marks = Marks();
  marks.sim_stop_s.reset();
  marks.closed_s = 60.0;
  const TrialMetrics m = EvaluateTrial(ConstructedTrial(), marks, EvaluationConfig{});
  EXPECT_TRUE(m.closed_by_time_limit);
  EXPECT_FALSE(m.finished);
  EXPECT_NEAR(m.features.T_w, 58.0, kTol);
  EXPECT_TRUE(std::isnan(m.features.T_simstop));
  EXPECT_NEAR(m.skill_level_percent, 100.0 * 10.0 / 58.0, 1e-4);
}

TEST(EvaluationFeatures, SkillfulThresholdIsConfigurable) {
  EvaluationConfig c;
  c.skillful_percent = 95.0;
  const TrialMetrics m = EvaluateTrial(ConstructedTrial(), Marks(), c);
  EXPECT_FALSE(m.skillful);  // 94.8 %
}

TEST(EvaluationFeatures, WithoutEventsTheSceneStateGivesTheStartTimes) {
  TrialMarks marks;
  marks.closed_s = 15.0;
  const TrialMetrics m = EvaluateTrial(ConstructedTrial(), marks, EvaluationConfig{});
  EXPECT_DOUBLE_EQ(m.features.T_simstart, 2.0);
  EXPECT_DOUBLE_EQ(m.features.T_drillstart, 3.0);
  EXPECT_NEAR(m.features.T_cor, 10.0, kTol);
}

TEST(EvaluationFeatures, NoContactGivesZeroAndNaNMeans) {
  std::vector<Sample> v(1000);
  for (int k = 0; k < 1000; ++k) v[k].t_s = k / 1000.0;
  TrialMarks marks;
  marks.closed_s = 60.0;
  const TrialMetrics m = EvaluateTrial(v, marks, EvaluationConfig{});
  EXPECT_TRUE(m.no_contact);
  EXPECT_EQ(m.skill_level_percent, 0.0);
  EXPECT_TRUE(std::isnan(m.features.F_w));
}

TEST(EvaluationFeatures, NonFiniteSamplesAreSkippedCountedAndNeverPropagate) {
  std::vector<Sample> v = ConstructedTrial();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 3001; k < 13000; k += 100) v[k].thrust_N = nan;
  v[5000].feed_velocity_mps = std::numeric_limits<double>::infinity();
  const TrialMetrics m = EvaluateTrial(v, Marks(), EvaluationConfig{});
  EXPECT_EQ(m.features.non_finite, 101);
  EXPECT_TRUE(std::isfinite(m.features.F_w));
  EXPECT_TRUE(std::isfinite(m.features.v_w));
  EXPECT_NEAR(m.features.T_cor, 10.0, kTol);  // the previous sample covers the skipped one
  EXPECT_NEAR(m.features.F_cor, 40.0, kTol);
}

TEST(EvaluationFeatures, RecordingGapsAreNotCountedAsTime) {
  std::vector<Sample> v = ConstructedTrial();
  v.erase(v.begin() + 4000, v.begin() + 6000);  // 2 s of correct force never recorded
  const TrialMetrics m = EvaluateTrial(v, Marks(), EvaluationConfig{});
  // The sample before the gap covers 10 ms instead of 1 ms.
  EXPECT_NEAR(m.features.T_cor, 8.0 + 0.009, kTol);
}

TEST(EvaluationFeatures, KnownLossesCountInTheDurationsButNotAsCorrectForce) {
  std::vector<Sample> v = ConstructedTrial();
  v.erase(v.begin() + 4000, v.begin() + 6000);  // 2 s of correct force lost (sequence gap)
  v[4000].lost_before = true;                   // the sample at 6.000 s comes after the gap
  const TrialMetrics m = EvaluateTrial(v, Marks(), EvaluationConfig{});
  const Features& f = m.features;
  // The sample at 3.999 s covers 10 ms as always; the remaining 1.991 s up to 6.000 s is lost.
  EXPECT_NEAR(f.T_lost, 1.991, kTol);
  EXPECT_NEAR(f.T_cor, 8.009, kTol);  // unknown force is not correct force...
  EXPECT_NEAR(f.T_cor + f.T_wrong + f.T_lost, f.T_w, kTol);
  EXPECT_NEAR(f.T_w, 13.0, kTol);   // ...but the time passed: the events bound the duration
  EXPECT_NEAR(f.T_dr, 12.0, kTol);  // drilling on both sides of the gap: drilling throughout
  EXPECT_NEAR(f.F_cor, 40.0, kTol);
  EXPECT_NEAR(f.F_dr, (40.0 * 8.009 + 50.0 * 2) / 10.009, kTol);  // received samples only
  // L: the share of the observed available time [2 s, 60 s] minus the lost 1.991 s.
  EXPECT_NEAR(m.skill_level_percent, 100.0 * (8.009 + 45.0) / (58.0 - 1.991), 1e-6);
}

TEST(EvaluationFeatures, ALostMarkOnASkippedNonFiniteSamplePassesToTheNextOne) {
  std::vector<Sample> v = ConstructedTrial();
  v.erase(v.begin() + 4000, v.begin() + 6000);
  v[4000].lost_before = true;
  v[4000].thrust_N = std::numeric_limits<double>::quiet_NaN();  // skipped
  const Features f = EvaluateTrial(v, Marks(), EvaluationConfig{}).features;
  EXPECT_EQ(f.non_finite, 1);
  EXPECT_NEAR(f.T_lost, 1.992, kTol);  // up to the sample at 6.001 s
  EXPECT_NEAR(f.T_dr, 12.0, kTol);
}

TEST(EvaluationFeatures, OrderOfSamplesDoesNotMatter) {
  std::vector<Sample> v = ConstructedTrial();
  std::reverse(v.begin(), v.end());
  const TrialMetrics m = EvaluateTrial(v, Marks(), EvaluationConfig{});
  EXPECT_NEAR(m.features.T_cor, 10.0, kTol);
}

TEST(EvaluationFeatures, VectorOfEq513InBothMeanings) {
  const Features f = EvaluateTrial(ConstructedTrial(), Marks(), EvaluationConfig{}).features;
  const FeatureVector whole = ToVector(f);
  EXPECT_DOUBLE_EQ(whole[0], f.F_w);
  EXPECT_DOUBLE_EQ(whole[1], f.F_dr);
  EXPECT_DOUBLE_EQ(whole[2], f.v_w);
  EXPECT_DOUBLE_EQ(whole[3], f.v_dr);
  EXPECT_DOUBLE_EQ(whole[4], f.T_w);
  EXPECT_DOUBLE_EQ(whole[5], f.T_cor);
  EXPECT_DOUBLE_EQ(whole[6], f.T_dr);
  const FeatureVector wrong = ToVector(f, WholeMeaning::kWrong);
  EXPECT_DOUBLE_EQ(wrong[0], f.F_wrong);
  EXPECT_DOUBLE_EQ(wrong[4], f.T_wrong);
  EXPECT_EQ(Table51(f).size(), 12u);
}

TEST(EvaluationFeatures, RejectsAnInvertedBand) {
  EvaluationConfig c;
  c.f_max_N = 30.0;
  EXPECT_THROW(EvaluateTrial({}, Marks(), c), core::InputError);
  c = EvaluationConfig{};
  c.time_limit_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Validate(c), core::InputError);
}

}  // namespace
}  // namespace hvt::evaluation
