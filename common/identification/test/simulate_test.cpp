#include "hvt/identification/simulate.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace hvt::identification
