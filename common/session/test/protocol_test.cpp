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
