#include "hvt/session/protocol.hpp"

#include <gtest/gtest.h>

#include "hvt/core/error.hpp"

namespace hvt::session {
namespace {

ProtocolConfig Config(ProtocolKind k, const std::string& strategy = "fvl_model") {
  ProtocolConfig c;
  c.kind = k;
  c.strategy = strategy;
  return c;
}

TEST(Protocol, TrainerModelPhasesFollowTheThesis) {
  Protocol p(Config(ProtocolKind::kTrainerModel));
  std::string phases;
  for (int t = 1; t <= 27; ++t) {
    const TrialPlan plan = p.Next();
    ASSERT_FALSE(plan.done) << t;
    EXPECT_EQ(plan.trial, t);
    phases += PhaseName(plan.phase)[0];
    EXPECT_EQ(plan.strategy, plan.phase == Phase::kTraining ? "fvl_model" : "control") << t;
    p.Record(95.0);
  }
  // 3 pre, 6 training, 6 checking, 6 training, 6 checking (thesis §5.4.2).
  EXPECT_EQ(phases, std::string("ppp") + "tttttt" + "cccccc" + "tttttt" + "cccccc");
  const TrialPlan end = p.Next();
  EXPECT_TRUE(end.done);  // L_avg = 95 % ≥ 80 % after trial 27
  EXPECT_NE(end.reason.find("80"), std::string::npos);
}

TEST(Protocol, TrainerModelDropsTheWorstCheckAndContinuesInPeriodsOfThreeAndSix) {
  Protocol p(Config(ProtocolKind::kTrainerModel));
  for (int t = 1; t <= 27; ++t) {
    const TrialPlan plan = p.Next();
    // Checks 22..27: one 0 % (dropped) and five 80 % → L_avg = 80 %: criterion met.
    p.Record(plan.trial == 22 ? 0.0 : 80.0);
  }
  EXPECT_DOUBLE_EQ(p.CheckAverage(), 80.0);
  EXPECT_TRUE(p.Next().done);

  Protocol q(Config(ProtocolKind::kTrainerModel));
  for (int t = 1; t <= 27; ++t) q.Record(50.0);
  std::string phases;
  while (!q.Next().done) {
    phases += PhaseName(q.Next().phase)[0];
    q.Record(50.0);
  }
  EXPECT_EQ(q.results().size(), 54u);  // never skillful: the maximum
  EXPECT_EQ(phases, "tttcccccctttcccccctttcccccc");
}

TEST(Protocol, MultiUserEndsAfterThreeSuccessesAloneInARow) {
  Protocol p(Config(ProtocolKind::kMultiUser, "hvo"));
  std::string phases;
  const double L[] = {20, 40, 60, 70, 80, 92, 50, 95, 96, 97};
  for (double l : L) {
    const TrialPlan plan = p.Next();
    ASSERT_FALSE(plan.done);
    phases += PhaseName(plan.phase)[0];
    p.Record(l);
  }
  EXPECT_EQ(phases, "tttttaaaaa");
  EXPECT_TRUE(p.Next().done);
}

TEST(Protocol, MultiUserTrainsAgainAfterFiveTrialsAloneWithoutSuccess) {
  Protocol p(Config(ProtocolKind::kMultiUser, "fd1"));
  std::string phases;
  for (int t = 0; t < 16; ++t) {
    phases += PhaseName(p.Next().phase)[0];
    p.Record(10.0);
  }
  EXPECT_EQ(phases.substr(0, 16), "tttttaaaaattttta");
}

TEST(Protocol, ControlNeverTrains) {
  Protocol p(Config(ProtocolKind::kControl, "fvl_model"));
  for (int t = 0; t < 54; ++t) {
    EXPECT_EQ(p.Next().strategy, "control");
    p.Record(10.0);
  }
  EXPECT_TRUE(p.Next().done);
}

/// Plays a study-protocol session with L(trial) until it ends; returns the phase letters and
/// the number of trials.
std::pair<std::string, int> PlayStudy(const std::string& strategy, double (*L)(int)) {
  Protocol p(Config(ProtocolKind::kStudy, strategy));
  std::string phases;
  for (TrialPlan plan = p.Next(); !plan.done; plan = p.Next()) {
    phases += PhaseName(plan.phase)[0];
    EXPECT_EQ(plan.strategy, plan.phase == Phase::kTraining ? strategy : "control");
    p.Record(L(plan.trial));
  }
  return {phases, static_cast<int>(p.results().size())};
}

TEST(Protocol, StudyHasOneScheduleForEveryGroup) {
  const auto never = PlayStudy("hvo", [](int) { return 10.0; });
  EXPECT_EQ(never.second, 54);  // never skillful: the maximum (censored by the study)
  EXPECT_EQ(never.first.substr(0, 23),
            "ppp"
            "ttttt"
            "ccccc"
            "ttttt"
            "ccccc");
  const auto control = PlayStudy("control", [](int) { return 10.0; });
  EXPECT_EQ(control.first, never.first);  // the same phases; control's "training" is alone
}

TEST(Protocol, StudyStopsEveryGroupByTheSameRuleFromTheSameEarliestTrial) {
  // Skillful from the first trial: the beginning trials do not count, so the earliest stop is
  // after trial 6 for a group whose trials 4..6 are alone (control) ...
  auto always = [](int) { return 95.0; };
  EXPECT_EQ(PlayStudy("control", always).second, kStudyEarliestTrial);
  EXPECT_EQ(kStudyEarliestTrial, 6);
  // ... and after 3 checks (trial 11) for a group that trains in trials 4..8.
  EXPECT_EQ(PlayStudy("fvl", always).second, 11);
  // A failure inside the streak restarts it: checks 9..13 = 95, 50, 95, 95, 95 → trial 13.
  EXPECT_EQ(PlayStudy("fd1", [](int t) { return t == 10 ? 50.0 : 95.0; }).second, 13);
  // Control: skillful from trial 8 on → the streak 8, 9, 10 ends after trial 10.
  EXPECT_EQ(PlayStudy("control", [](int t) { return t >= 8 ? 95.0 : 50.0; }).second, 10);
  // Success exactly at the threshold counts (L ≥ 90 %); just below does not.
  EXPECT_EQ(PlayStudy("control", [](int) { return 90.0; }).second, 6);
  EXPECT_EQ(PlayStudy("control", [](int) { return 89.99; }).second, 54);
  // Successes under the strategy do not count: training 14..18 skillful from 16 on, checks
  // 19.. skillful → the streak is 19, 20, 21 (not 16, 17, 18).
  EXPECT_EQ(PlayStudy("hvo", [](int t) { return t >= 16 ? 95.0 : 50.0; }).second, 21);
}

TEST(Protocol, StudyIsAcceptedByName) {
  EXPECT_EQ(ParseProtocol("study"), ProtocolKind::kStudy);
  EXPECT_STREQ(ProtocolName(ProtocolKind::kStudy), "study");
  try {
    ParseProtocol("lecture");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("study"), std::string::npos);
  }
}

TEST(Protocol, BadInput) {
  EXPECT_THROW(ParseProtocol("lecture"), core::InputError);
  ProtocolConfig c;
  c.max_trials = 0;
  EXPECT_THROW(Protocol{c}, core::InputError);
  Protocol p(Config(ProtocolKind::kControl));
  for (int t = 0; t < 54; ++t) p.Record(10.0);
  EXPECT_THROW(p.Record(10.0), core::InputError);  // past the end
}

}  // namespace
}  // namespace hvt::session
