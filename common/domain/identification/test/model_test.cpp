#include "hvt/identification/model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "arx_common.hpp"
#include "hvt/identification/simulate.hpp"

namespace hvt::identification {
namespace {

StateModel State(std::initializer_list<double> theta) {
  StateModel s;
  s.theta =
      Eigen::Map<const Eigen::VectorXd>(theta.begin(), static_cast<Eigen::Index>(theta.size()));
  return s;
}

TEST(IdentStability, PositiveMassDampingStiffnessIsStableAndPassive) {  // (3.63)–(3.65)
  StateModel s = State({0.5, 108.1, 72.1, 26.1});
  JudgeStability({"xdd", "xd", "x", "1"}, &s);
  EXPECT_TRUE(s.stable);
  EXPECT_TRUE(s.passive);
}

TEST(IdentStability, NegativeDampingIsNeitherStableNorPassive) {  // Table 3.4 model 1
  StateModel s = State({1.9, -259.9, 449.1, -33.5});
  JudgeStability({"xdd", "xd", "x", "1"}, &s);
  EXPECT_FALSE(s.stable);
  EXPECT_FALSE(s.passive);
}

TEST(IdentStability, FreeSpaceStateWithoutMassIsJudgedOnDampingAndStiffness) {  // Table 3.6 model 1
  StateModel s = State({22.0, -32.0, 0.0});
  JudgeStability({"xd", "x", "1"}, &s);
  EXPECT_FALSE(s.stable);
  EXPECT_FALSE(s.passive);
  StateModel layer = State({61.0, 498.0, -20.0});
  JudgeStability({"xd", "x", "1"}, &layer);
  EXPECT_TRUE(layer.stable);
  EXPECT_TRUE(layer.passive);
  EXPECT_NE(layer.note.find("stable"), std::string::npos);
}

// A regression on x and 1 of n samples at 1 kHz along x(k), zero force and velocity.
template <class X>
Regression PositionOnly(int n, X x) {
  Regression reg;
  reg.names = {"x", "1"};
  reg.X.resize(n, 2);
  reg.y = Eigen::VectorXd::Zero(n);
  reg.t = Eigen::VectorXd::LinSpaced(n, 0.0, (n - 1) * 1e-3);
  reg.position.resize(n);
  for (int k = 0; k < n; ++k) reg.position[k] = x(k);
  reg.velocity = Eigen::VectorXd::Zero(n);
  reg.X.col(0) = reg.position;
  reg.X.col(1).setOnes();
  return reg;
}

TEST(IdentSwitching, DirectionIsTheMotionAcrossTheBoundary) {
  // A bounce: down into the wall (contact from x = −0.0200), 3 mm deep, back up; the contact's
  // last sample is at −0.0206 on the way out (its boundary is placed before the tool is back at
  // the wall). The exit threshold (−0.0207) lies below the contact's entry position, so the old
  // rule (threshold vs the position at the segment's entry) called the exit "falling"; the motion
  // across the boundary is up: rising.
  const int n = 120;
  // The velocity is zero: the direction must not depend on it.
  const Regression reg =
      PositionOnly(n, [](int k) { return -0.023 + 7.5e-6 * (k - 60) * (k - 60); });
  std::vector<int> labels(n, 0);
  for (int k = 40; k <= 77; ++k) labels[static_cast<std::size_t>(k)] = 1;
  ASSERT_DOUBLE_EQ(reg.position[40], -0.0200);
  ASSERT_LT(0.5 * (reg.position[77] + reg.position[78]), reg.position[40]);
  const Model m = AssembleModel(reg, "wkm", {State({0, 0}), State({-20000, -400})}, labels, labels,
                                RegressionConfig{});
  ASSERT_EQ(m.states[0].switch_to.size(), 1u);
  ASSERT_EQ(m.states[1].switch_to.size(), 1u);
  EXPECT_FALSE(m.states[0].switch_to[0].rising);  // into the wall: falling
  EXPECT_DOUBLE_EQ(m.states[0].switch_to[0].threshold, 0.5 * (reg.position[39] + reg.position[40]));
  EXPECT_TRUE(m.states[1].switch_to[0].rising);  // out of it: rising
  EXPECT_DOUBLE_EQ(m.states[1].switch_to[0].threshold, 0.5 * (reg.position[77] + reg.position[78]));

  // Without motion in x (a flat step at the boundary) the mean velocity there decides.
  Regression flat = reg;
  flat.position.setConstant(0.01);
  flat.velocity.setConstant(-0.1);
  const Model f = AssembleModel(flat, "wkm", {State({0, 0}), State({1, 0})}, labels, labels,
                                RegressionConfig{});
  EXPECT_FALSE(f.states[0].switch_to[0].rising);
}

TEST(IdentSwitching, ABounceAtTheBoundaryDoesNotTurnTheSidesTheSegmentsLieOn) {
  // A drill approaching the bone (0 → 20.3 mm), touching it and bouncing back 0.4 mm right at
  // the switch, then pushing in to 25 mm. The motion at the boundary is down, but the free
  // segment lies below the threshold and the contact segment above it: a replay, which does
  // not repeat the bounce, enters the contact going up. So the switch is rising.
  const int n = 120;
  const Regression reg = PositionOnly(n, [](int k) {
    if (k >= 64) return 0.0199 + 0.0051 * (k - 63) / 56.0;
    if (k >= 56) return 0.0203 - 5e-5 * (k - 55);
    return 0.0203 * k / 56.0;
  });
  std::vector<int> labels(n, 0);
  for (int k = 60; k < n; ++k) labels[static_cast<std::size_t>(k)] = 1;
  const Model m = AssembleModel(reg, "wkm", {State({0, 0}), State({-20000, 400})}, labels, labels,
                                RegressionConfig{});
  ASSERT_EQ(m.states[0].switch_to.size(), 1u);
  const SwitchCondition& c = m.states[0].switch_to[0];
  EXPECT_NEAR(c.threshold, 0.5 * (reg.position[59] + reg.position[60]), 1e-12);
  EXPECT_LT(reg.position[62] - reg.position[57], 0.0);  // the motion there: down
  EXPECT_TRUE(c.rising);
  // A smooth replay going in enters the contact state.
  EXPECT_EQ(FollowCrossings(m, 0, c.threshold - 1e-4, c.threshold + 1e-4), 1);
}

TEST(IdentSwitching, BoundariesFarApartStaySeparateConditions) {
  // A drill going in (0 → 60 mm), state 1 interrupted by single samples of state 0 at 20 mm
  // and at 40 mm: both times 0 → 1 rising, but 20 mm apart — two conditions, not their mean
  // at 30 mm, where the trial never switched.
  const int n = 600;
  const Regression reg = PositionOnly(n, [](int k) { return 1e-4 * k; });
  std::vector<int> labels(n, 0);
  for (int k = 150; k < n; ++k) labels[static_cast<std::size_t>(k)] = 1;
  labels[200] = 0;  // x = 20 mm
  labels[400] = 0;  // x = 40 mm
  const Model m = AssembleModel(reg, "wkm", {State({0, 0}), State({1000, 0})}, labels, labels,
                                RegressionConfig{});
  const auto& to1 = m.states[0].switch_to;
  ASSERT_EQ(to1.size(), 3u);  // at 15, 20 and 40 mm
  for (const auto& c : to1) {
    EXPECT_EQ(c.to_state, 1);
    EXPECT_TRUE(c.rising);
    EXPECT_EQ(c.count, 1);
  }
  EXPECT_NEAR(to1[1].threshold, 0.02, 1e-4);
  EXPECT_NEAR(to1[2].threshold, 0.04, 1e-4);
  // A forward step across 20 mm from state 0 goes to 1 (the mean, 30 mm, would not).
  EXPECT_EQ(FollowCrossings(m, 0, 0.01999, 0.02011), 1);
}

TEST(IdentSegments, RunLengthsRoundTrip) {
  const std::vector<int> labels = {0, 0, 1, 1, 1, 2, 0};
  const auto segs = ToSegments(labels);
  ASSERT_EQ(segs.size(), 4u);
  EXPECT_EQ(segs[1].start, 2);
  EXPECT_EQ(segs[1].end, 4);
  EXPECT_EQ(FromSegments(segs, 7), labels);
  EXPECT_THROW(FromSegments(segs, 8), core::InputError);
}

Model ArxModel() {
  const Regression r = testing::ArxRegression(testing::MakeArx(3));
  RegressionConfig rc;
  rc.regressors = {"x", "1"};
  SsImpConfig c;
  return IdentifySsImp(r, rc, 3, c);
}

TEST(IdentModelJson, RoundTripsEveryField) {
  const Model m = ArxModel();
  const Json j = ToJson(m);
  EXPECT_EQ(j["states"][0]["theta"].size(), 2u);
  EXPECT_TRUE(j["states"][0]["theta"].contains("x"));
  EXPECT_TRUE(j.contains("transition_matrix"));
  const Model back = FromJson(j, "m.json");
  EXPECT_EQ(ToJson(back).dump(), j.dump());
  const std::string path = ::testing::TempDir() + "/ident_model.json";
  SaveModel(m, path);
  EXPECT_EQ(ToJson(LoadModel(path)).dump(), j.dump());
  std::remove(path.c_str());
}

std::string LoadError(const Json& j) {
  try {
    [[maybe_unused]] const auto unexpected = FromJson(j, "m.json");
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(IdentModelJson, RejectsUnknownMissingAndInconsistentFields) {
  const Json good = ToJson(ArxModel());
  Json j = good;
  j["colour"] = "red";
  EXPECT_EQ(LoadError(j), "m.json: unknown field 'colour'");
  j = good;
  j.erase("states");
  EXPECT_EQ(LoadError(j), "m.json: missing field 'states'");
  j = good;
  j["states"][1]["theta"].erase("x");
  EXPECT_NE(LoadError(j).find("states[1].theta: missing field 'x'"), std::string::npos);
  j = good;
  j["segments"][0]["start"] = 5;
  EXPECT_NE(LoadError(j).find("segments[0]"), std::string::npos);
  j = good;
  j["format"] = "other";
  EXPECT_NE(LoadError(j).find("field 'format'"), std::string::npos);
}

TEST(IdentModelJson, LoadReportsNonJsonFile) {
  const std::string path = ::testing::TempDir() + "/ident_bad.json";
  std::ofstream(path) << "{ not json";
  EXPECT_THROW(LoadModel(path), core::InputError);
  std::remove(path.c_str());
  EXPECT_THROW(LoadModel("/nonexistent/m.json"), core::InputError);
}

// Two springs, f = 100 x in the first half and f = −50 x + 1 in the second; the initial labels
// have a spurious visit of state 1 (3 samples) inside the first half. Refinement shrinks it to
// one sample, which it cannot remove, and that visit's boundaries would be switching
// conditions at the wrong place; below min_length samples it is dissolved.
TEST(IdentRefineBoundaries, DissolvesAVisitShorterThanTheMinimum) {
  const int n = 400;
  Regression reg = PositionOnly(n, [](int k) { return 1e-4 * k; });
  for (int k = 0; k < n; ++k) {
    const double x = reg.position[k];
    reg.y[k] = k < 200 ? 100.0 * x : -50.0 * x + 1.0;
  }
  std::vector<int> labels(n, 0), truth(n, 0);
  for (int k = 200; k < n; ++k) labels[k] = truth[k] = 1;
  for (int k = 100; k < 103; ++k) labels[k] = 1;
  std::vector<StateModel> states;
  const std::vector<int> kept = RefineBoundaries(reg, labels, 2, 20, &states, 1);
  EXPECT_EQ(ToSegments(kept).size(), 4u) << "min_length 1: the visit stays (one sample at least)";
  const std::vector<int> refined = RefineBoundaries(reg, labels, 2, 20, &states, 20);
  EXPECT_EQ(refined, truth);
  EXPECT_NEAR(states[0].theta[0], 100.0, 1e-6);
  EXPECT_NEAR(states[1].theta[0], -50.0, 1e-6);
  // A state whose only visit is short is kept: dissolving it would leave it unfittable.
  std::vector<int> lone(n, 0);
  for (int k = 100; k < 103; ++k) lone[k] = 1;
  const std::vector<int> lone_refined = RefineBoundaries(reg, lone, 2, 20, &states, 20);
  EXPECT_GE(std::count(lone_refined.begin(), lone_refined.end(), 1), 2);
}

// A regression on xd, x, 1 along x(k) at 1 kHz, its velocity by central differences.
template <class X>
Regression WithVelocity(int n, X x) {
  Regression reg = PositionOnly(n, x);
  reg.names = {"xd", "x", "1"};
  for (int k = 0; k < n; ++k) {
    const int a = std::max(0, k - 1), b = std::min(n - 1, k + 1);
    reg.velocity[k] = (reg.position[b] - reg.position[a]) / ((b - a) * 1e-3);
  }
  reg.X.resize(n, 3);
  reg.X.col(0) = reg.velocity;
  reg.X.col(1) = reg.position;
  reg.X.col(2).setOnes();
  return reg;
}

TEST(IdentSwitching, APositionInsideTheStatesOwnMotionSwitchesOnVelocityAndSaysSo) {
  // State 0 reaches up to 10 mm and comes back to 4 mm; state 1 starts there, going up fast. The
  // boundary's 4 mm was crossed rising inside state 0's own motion (at 40 ms): a position
  // condition would leave state 0 there. Its velocity at the boundary (rising through ≈ 0) is
  // never crossed rising inside state 0, so the condition switches on velocity, and one line
  // says so.
  const int n = 300;
  const Regression reg = WithVelocity(n, [](int k) {
    if (k < 100) return 1e-4 * k;                 // up at 0.1 m/s
    if (k < 200) return 0.01 - 6e-5 * (k - 100);  // down at 0.06 m/s to 4 mm
    return 0.004 + 8e-5 * (k - 200);              // up at 0.08 m/s
  });
  std::vector<int> labels(n, 0);
  for (int k = 200; k < n; ++k) labels[static_cast<std::size_t>(k)] = 1;
  const Model m = AssembleModel(reg, "wkm", {State({0, 0, 0}), State({0, 1000, -4})}, labels,
                                labels, RegressionConfig{});
  ASSERT_EQ(m.states[0].switch_to.size(), 1u);
  const SwitchCondition& c = m.states[0].switch_to[0];
  EXPECT_EQ(c.variable, "velocity");
  EXPECT_TRUE(c.rising);
  ASSERT_EQ(m.switching_notes.size(), 1u);
  EXPECT_NE(m.switching_notes[0].find("switching on velocity"), std::string::npos)
      << m.switching_notes[0];
  // The replay along the same motion is in state 1 exactly where the data were.
  SimulationInput in;
  in.t = reg.t;
  in.velocity = reg.velocity;
  in.position = reg.position;
  const SimulationResult r = Simulate(m, in);
  int wrong = 0;
  for (int k = 0; k < n; ++k) wrong += r.state[static_cast<std::size_t>(k)] != labels[k];
  EXPECT_LE(wrong, 2) << "samples in the wrong state";
}

TEST(IdentSwitching, ValidityRegionsGridAndLimitsComeFromTheDataAndRoundTrip) {
  const int n = 300;
  const Regression reg = WithVelocity(n, [](int k) { return k < 150 ? 1e-4 * k : 0.015; });
  std::vector<int> labels(n, 0);
  for (int k = 150; k < n; ++k) labels[static_cast<std::size_t>(k)] = 1;
  Regression with_force = reg;
  for (int k = 150; k < n; ++k) with_force.y[k] = 20.0;  // a 20 N press at rest
  const Model m = AssembleModel(with_force, "wkm", {State({0, 0, 0}), State({0, 0, 20})}, labels,
                                labels, RegressionConfig{});
  ASSERT_TRUE(m.states[0].has_region());
  EXPECT_NEAR(m.states[0].region_lo[1], 0.0, 1e-12);  // x of state 0: 0 .. 14.9 mm
  EXPECT_NEAR(m.states[0].region_hi[1], 0.0149, 1e-12);
  EXPECT_GT(m.states[0].region_lo[2], m.states[0].region_hi[2]);  // the constant: unbounded
  EXPECT_TRUE(m.grid.valid);
  EXPECT_EQ(m.states[1].cells.size(), 256u);
  EXPECT_DOUBLE_EQ(m.limits.recorded_max_abs_force_N, 20.0);
  EXPECT_GE(m.limits.force_N, 20.0);
  EXPECT_NEAR(m.limits.force_rate_N_s, 20.0 / 1e-3, 1e-6);  // the press came in one sample
  const Json j = ToJson(m);
  EXPECT_EQ(ToJson(FromJson(j, "m.json")).dump(), j.dump());
  Json bad = j;
  bad["states"][0]["region"]["x"] = {0.1, 0.0};
  EXPECT_NE(LoadError(bad).find("region.x"), std::string::npos);
  bad = j;
  bad["states"][1].erase("cells");
  EXPECT_NE(LoadError(bad).find("cells"), std::string::npos);
  bad = j;
  bad["limits"]["force_N"] = -1.0;
  EXPECT_NE(LoadError(bad).find("limits"), std::string::npos);
}

}  // namespace
}  // namespace hvt::identification
