#include "hvt/identification/simulate.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hvt/core/error.hpp"

namespace hvt::identification {
namespace {

// Free space, then a spring k = 500 from x = 0.04 (f0 = −20), then k = 1000 from 0.07.
Model TwoLayerModel() {
  Model m;
  m.method = "wkm";
  m.regressors = {"xd", "x", "1"};
  m.has_position = true;
  m.states.resize(3);
  m.states[0].theta = Eigen::Vector3d(0.0, 0.0, 0.0);
  m.states[1].theta = Eigen::Vector3d(50.0, 500.0, -20.0);
  m.states[2].theta = Eigen::Vector3d(100.0, 1000.0, -55.0);
  SwitchCondition a;
  a.to_state = 1;
  a.threshold = 0.04;
  SwitchCondition b;
  b.to_state = 2;
  b.threshold = 0.07;
  m.states[0].switch_to = {a};
  m.states[1].switch_to = {b};
  return m;
}

SimulationInput ConstantSpeed(double v, double T) {
  SimulationInput in;
  const int n = static_cast<int>(T / 1e-3) + 1;
  in.t = Eigen::VectorXd::LinSpaced(n, 0.0, (n - 1) * 1e-3);
  in.velocity = Eigen::VectorXd::Constant(n, v);
  return in;
}

TEST(IdentSimulate, IntegratesPositionAndSwitchesAtThresholds) {
  const SimulationResult r = Simulate(TwoLayerModel(), ConstantSpeed(0.02, 5.0));
  EXPECT_NEAR(r.position[r.position.size() - 1], 0.1, 1e-9);
  for (Eigen::Index k = 0; k < r.position.size(); ++k) {
    const double x = r.position[k];
    const int expected = x >= 0.07 ? 2 : (x >= 0.04 ? 1 : 0);
    ASSERT_EQ(r.state[static_cast<std::size_t>(k)], expected) << "x = " << x;
    const double f = expected == 0   ? 0.0
                     : expected == 1 ? 500 * x - 20 + 50 * 0.02
                                     : 1000 * x - 55 + 100 * 0.02;
    EXPECT_NEAR(r.force[k], f, 1e-9);
  }
}

TEST(IdentSimulate, ReorderedLayersKeepTheSpringForceContinuous) {  // button 2: layers reversed
  const Model m = ReorderStates(TwoLayerModel(), {0, 2, 1});
  EXPECT_NEAR(m.states[1].theta[1], 1000.0, 1e-12);
  EXPECT_NEAR(m.states[1].theta[2], -40.0, 1e-9);  // 1000(x − 0.04)
  EXPECT_NEAR(m.states[2].theta[1], 500.0, 1e-12);
  EXPECT_NEAR(m.states[2].theta[2], -5.0, 1e-9);  // 30 + 500(x − 0.07)
  const SimulationResult r = Simulate(m, ConstantSpeed(0.02, 5.0));
  const Eigen::Index end = r.force.size() - 1;
  EXPECT_NEAR(r.force[end], 30.0 + 500 * 0.03 + 50 * 0.02, 1e-6);
}

TEST(IdentSimulate, RejectsMissingRegressorsAndBadTime) {
  Model m = TwoLayerModel();
  m.regressors = {"xd", "temperature", "1"};
  EXPECT_THROW(Simulate(m, ConstantSpeed(0.02, 1.0)), core::InputError);
  SimulationInput in = ConstantSpeed(0.02, 1.0);
  in.t[5] = in.t[4];
  EXPECT_THROW(Simulate(TwoLayerModel(), in), core::InputError);
  EXPECT_THROW(ReorderStates(TwoLayerModel(), {0, 0, 1}), core::InputError);
}

TEST(IdentSimulate, DerivesAccelerationForMassModels) {
  Model m;
  m.regressors = {"xdd", "1"};
  m.states.resize(1);
  m.states[0].theta = Eigen::Vector2d(2.0, 1.0);
  SimulationInput in;
  const int n = 500;
  in.t = Eigen::VectorXd::LinSpaced(n, 0.0, (n - 1) * 1e-3);
  in.velocity = 3.0 * in.t;  // a = 3
  const SimulationResult r = Simulate(m, in);
  for (int k = 0; k < n; ++k) EXPECT_NEAR(r.force[k], 7.0, 1e-6);
}

TEST(IdentSimulate, RealTimeRunnerMatchesTheBatchSimulation) {
  const Model m = TwoLayerModel();
  const SimulationInput in = ConstantSpeed(0.02, 5.0);
  const SimulationResult batch = Simulate(m, in);
  TrainerModelRunner runner;
  runner.Configure(m);
  runner.Reset(0.0);
  for (Eigen::Index k = 0; k < in.t.size(); ++k) {
    const double dt = k == 0 ? 0.0 : in.t[k] - in.t[k - 1];
    const double f = runner.Step(dt, in.velocity[k], 0.0);
    ASSERT_NEAR(f, batch.force[k], 1e-9) << "sample " << k;
    ASSERT_EQ(runner.state(), batch.state[static_cast<std::size_t>(k)]);
  }
  Model bad = m;
  bad.regressors = {"xd", "temperature", "1"};
  EXPECT_THROW(runner.Configure(bad), core::InputError);
}

// Free space (f = 0) above a wall at x = −0.02; contact f = −20 000 (x + 0.02). Entered falling
// through `in`, left rising through `out`.
Model WallModel(double in, double out) {
  Model m;
  m.method = "wkm";
  m.regressors = {"x", "1"};
  m.has_position = true;
  m.states.resize(2);
  m.states[0].theta = Eigen::Vector2d(0.0, 0.0);
  m.states[1].theta = Eigen::Vector2d(-20000.0, -400.0);
  SwitchCondition enter;
  enter.to_state = 1;
  enter.threshold = in;
  enter.rising = false;
  SwitchCondition leave;
  leave.to_state = 0;
  leave.threshold = out;
  leave.rising = true;
  m.states[0].switch_to = {enter};
  m.states[1].switch_to = {leave};
  return m;
}

SimulationInput Path(const std::vector<double>& x) {
  SimulationInput in;
  const auto n = static_cast<Eigen::Index>(x.size());
  in.t = Eigen::VectorXd::LinSpaced(n, 0.0, static_cast<double>(n - 1) * 1e-3);
  in.position = Eigen::Map<const Eigen::VectorXd>(x.data(), n);
  in.velocity = Eigen::VectorXd::Zero(n);
  return in;
}

TEST(IdentSimulate, SwitchesOnlyWhenTheThresholdIsCrossed) {
  // The tool starts below the entry threshold (resting in a dent, say) and moves further down:
  // it never crossed into the wall, so the model stays in free space. Level switching
  // (x ≤ threshold) jumped into the contact state at once.
  const Model m = WallModel(-0.02, -0.02);
  const SimulationResult r = Simulate(m, Path({-0.021, -0.022, -0.023}));
  for (int s : r.state) EXPECT_EQ(s, 0);
  // Coming from above it is crossed: contact, and it stays in contact below the wall ...
  const SimulationResult c = Simulate(m, Path({-0.019, -0.0201, -0.021, -0.0205, -0.0199, -0.01}));
  EXPECT_EQ(c.state, (std::vector<int>{0, 1, 1, 1, 0, 0}));
  EXPECT_NEAR(c.force[2], 20.0, 1e-9);
  // ... and a contact state is not left for being above some level, only by moving out.
  EXPECT_EQ(FollowCrossings(m, 1, -0.019, -0.018), 1);
  EXPECT_EQ(FollowCrossings(m, 1, -0.021, -0.018), 0);
}

TEST(IdentSimulate, InvertedHysteresisStillEntersAndLeavesTheContact) {
  // Entry threshold above the exit threshold (boundaries refined to different samples). With
  // levels, x between the two satisfied both conditions and the model flipped straight back to
  // free space inside the wall; with crossings it enters and leaves once per bounce.
  const Model m = WallModel(-0.0199, -0.0201);
  std::vector<double> x;
  for (int bounce = 0; bounce < 3; ++bounce) {
    for (double z : {-0.015, -0.0195, -0.0200, -0.021, -0.022, -0.021, -0.0200, -0.0195}) {
      x.push_back(z);
    }
  }
  const SimulationResult r = Simulate(m, Path(x));
  for (std::size_t k = 0; k < x.size(); ++k) {
    const int phase = static_cast<int>(k % 8);
    EXPECT_EQ(r.state[k], phase >= 2 && phase <= 5 ? 1 : 0) << "sample " << k;
  }
}

TEST(IdentSimulate, ChainedThresholdsCrossedInOneStepAreAllFollowed) {
  const Model m = TwoLayerModel();
  EXPECT_EQ(FollowCrossings(m, 0, 0.0, 0.08), 2);   // 0.04 and 0.07 in one step
  EXPECT_EQ(FollowCrossings(m, 0, 0.05, 0.08), 0);  // started beyond 0.04: not crossed
}

TEST(IdentSimulate, RunnerClampsTheForceToTheDeviceLimitAndCountsIt) {
  const Model m = WallModel(-0.02, -0.02);
  TrainerModelRunner runner;
  runner.Configure(m);
  EXPECT_TRUE(std::isinf(runner.force_limit()));
  runner.SetForceLimit(50.0);
  runner.Reset(0.0);
  EXPECT_NEAR(runner.StepAt(-0.0201, 0.0, 0.0), 2.0, 1e-9);  // into the wall
  EXPECT_NEAR(runner.StepAt(-0.021, 0.0, 0.0), 20.0, 1e-9);
  EXPECT_EQ(runner.clamped_count(), 0u);
  EXPECT_EQ(runner.StepAt(-0.03, 0.0, 0.0), 50.0);  // 200 N asked
  EXPECT_EQ(runner.StepAt(-0.04, 0.0, 0.0), 50.0);
  EXPECT_EQ(runner.clamped_count(), 2u);
  EXPECT_EQ(runner.StepAt(std::nan(""), 0.0, 0.0), 0.0);  // NaN in: 0 N out, counted
  EXPECT_EQ(runner.clamped_count(), 3u);
  runner.Reset(0.0);
  EXPECT_EQ(runner.clamped_count(), 0u);
  EXPECT_EQ(runner.force_limit(), 50.0);  // kept over Reset and Configure
  runner.Configure(m);
  EXPECT_EQ(runner.force_limit(), 50.0);
  runner.SetForceLimit(0.0);  // off
  runner.Reset(0.0);
  runner.StepAt(-0.0201, 0.0, 0.0);
  EXPECT_NEAR(runner.StepAt(-0.03, 0.0, 0.0), 200.0, 1e-9);
  EXPECT_EQ(runner.clamped_count(), 0u);
}

TEST(IdentSimulate, ReferenceWithoutVelocityDerivesItFromPosition) {
  CsvTable table;
  table.source = "ref.csv";
  table.header = {"t", "x"};
  table.columns.assign(2, {});
  for (int k = 0; k < 200; ++k) {
    table.columns[0].push_back(k * 1e-3);
    table.columns[1].push_back(0.02 * k * 1e-3);  // 0.02 m/s
  }
  const SimulationInput in = SimulationInputFromCsv(table, TwoLayerModel());
  ASSERT_EQ(in.velocity.size(), 200);
  for (Eigen::Index k = 0; k < in.velocity.size(); ++k) EXPECT_NEAR(in.velocity[k], 0.02, 1e-9);
  table.header = {"t", "p"};
  try {
    [[maybe_unused]] const auto unexpected = SimulationInputFromCsv(table, TwoLayerModel());
    ADD_FAILURE() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("ref.csv: missing column 'xd'", 0), 0u) << e.what();
  }
}

TEST(IdentSimulate, InputFromRegressionTakesTheSignalsAndTheModelsOwnRegressorsByName) {
  CsvTable table;
  table.source = "rec.csv";
  table.header = {"t", "x", "u", "f"};
  table.columns.assign(4, {});
  for (int k = 0; k < 100; ++k) {
    table.columns[0].push_back(k * 1e-3);
    table.columns[1].push_back(0.01 * k * 1e-3);
    table.columns[2].push_back(3.0 + k);
    table.columns[3].push_back(1.0);
  }
  RegressionConfig rc;
  rc.regressors = {"u", "xdd", "xd", "x"};  // u first: found by name, not by position
  const Regression reg = BuildRegression(table, rc);
  Model m = TwoLayerModel();
  m.regressors = {"xd", "x", "u"};
  const SimulationInput in = SimulationInputFromRegression(reg, m);
  EXPECT_EQ(in.t, reg.t);
  EXPECT_EQ(in.velocity, reg.velocity);
  EXPECT_EQ(in.position, reg.position);
  EXPECT_EQ(in.acceleration, reg.X.col(reg.Find("xdd")));
  ASSERT_EQ(in.extra.count("u"), 1u);
  EXPECT_EQ(in.extra.at("u")[7], 10.0);
  EXPECT_EQ(in.extra.size(), 1u);

  m.regressors = {"xd", "w"};
  try {
    [[maybe_unused]] const auto unexpected = SimulationInputFromRegression(reg, m);
    ADD_FAILURE() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rec.csv: the model's regressor 'w'"), std::string::npos)
        << e.what();
  }
}

TEST(IdentSimulate, AConditionIsArmedOnlyOnItsOwnSideBeyondTheHysteresis) {
  // Into the wall (falling through −0.02) with 1 mm of hysteresis: a run that starts 0.5 mm
  // above the wall was never on the condition's side beyond the hysteresis (a bounce that
  // begins the state already at the wall), so going down does not fire; from 2 mm above it does.
  Model m = WallModel(-0.02, -0.02);
  m.states[0].switch_to[0].hysteresis = 1e-3;
  const SimulationResult near = Simulate(m, Path({-0.0195, -0.0199, -0.0201, -0.021}));
  for (int s : near.state) EXPECT_EQ(s, 0);
  const SimulationResult far = Simulate(m, Path({-0.018, -0.0199, -0.0201, -0.021}));
  EXPECT_EQ(far.state, (std::vector<int>{0, 0, 1, 1}));
}

// Two states without conditions, state 0 seen below x = 0.5, state 1 above, at every speed.
Model GridModel() {
  Model m = WallModel(0.0, 0.0);
  for (auto& st : m.states) st.switch_to.clear();
  m.states[1].theta = Eigen::Vector2d(0.0, 10.0);
  m.grid.valid = true;
  for (int q = 0; q <= PhaseGrid::kSize; ++q) {
    m.grid.x_edges[q] = static_cast<double>(q) / PhaseGrid::kSize;
    m.grid.v_edges[q] = -1.0 + 2.0 * q / PhaseGrid::kSize;
  }
  for (int s = 0; s < 2; ++s) {
    m.states[static_cast<std::size_t>(s)].cells.assign(PhaseGrid::kSize * PhaseGrid::kSize, 0);
    for (int i = s == 0 ? 0 : 8; i < (s == 0 ? 8 : 16); ++i) {
      for (int j = 0; j < PhaseGrid::kSize; ++j) {
        m.states[static_cast<std::size_t>(s)].cells[static_cast<std::size_t>(i * 16 + j)] = 5;
      }
    }
  }
  return m;
}

TEST(IdentSimulate, ARunWhereItsStateWasNeverSeenGoesToTheStateSeenThere) {
  const Model m = GridModel();
  std::vector<double> x;
  for (int k = 0; k <= 100; ++k) x.push_back(0.1 + 0.008 * k);  // 0.1 → 0.9
  const SimulationResult r = Simulate(m, Path(x));
  EXPECT_EQ(r.state.front(), 0);
  EXPECT_EQ(r.state.back(), 1);  // no condition: the phase plane took it there
  EXPECT_NEAR(r.force[100], 10.0, 1e-12);
  // Outside the recorded range the grid knows nothing: the state stays.
  const SimulationResult out = Simulate(m, Path({0.1, 0.2, 1.5, 1.6}));
  EXPECT_EQ(out.state.back(), 0);
}

TEST(IdentSimulate, AStateEvaluatesItsImpedanceOnlyInsideItsValidityRegion) {
  Model m = WallModel(-0.02, -0.02);                     // contact: f = −20 000 (x + 0.02)
  m.states[1].region_lo = Eigen::Vector2d(-0.021, 1.0);  // x seen down to −21 mm; "1" unbounded
  m.states[1].region_hi = Eigen::Vector2d(-0.02, -1.0);
  m.states[0].region_lo = Eigen::Vector2d(-0.02, 1.0);
  m.states[0].region_hi = Eigen::Vector2d(0.0, -1.0);
  const double deep[2] = {-0.03, 1.0};
  EXPECT_NEAR(PredictInRegion(m, 1, deep), 20.0, 1e-9);  // as at −21 mm, not 200 N
  const double inside[2] = {-0.0205, 1.0};
  EXPECT_NEAR(PredictInRegion(m, 1, inside), 10.0, 1e-9);
}

TEST(IdentSimulate, RunnerRampsAtTheRecordedForceRateAndStopsAtTheRecordedForce) {
  Model m = WallModel(-0.02, -0.02);
  m.limits.force_rate_N_s = 1000.0;  // 1 N per 1 ms tick
  m.limits.force_N = 30.0;
  TrainerModelRunner runner;
  runner.Configure(m);
  EXPECT_EQ(runner.force_limit(), 30.0);
  runner.Reset(-0.019);
  EXPECT_NEAR(runner.StepAt(-0.0205, 0.0, 0.0, 1e-3), 1.0, 1e-9);  // 10 N asked
  EXPECT_NEAR(runner.StepAt(-0.0205, 0.0, 0.0, 1e-3), 2.0, 1e-9);
  double f = 0.0;
  for (int k = 0; k < 100; ++k) f = runner.StepAt(-0.03, 0.0, 0.0, 1e-3);  // 200 N asked
  EXPECT_EQ(f, 30.0);
  EXPECT_GT(runner.clamped_count(), 0u);
  runner.SetForceLimit(20.0);  // the device's, lower
  EXPECT_EQ(runner.force_limit(), 20.0);
}

}  // namespace
}  // namespace hvt::identification
