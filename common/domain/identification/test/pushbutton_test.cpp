// Push-button reproduction (thesis §2.5, §3.5.2, Tables 3.6–3.7): simulated expert
// trials on button 1 identified with regressors xd, x, 1 and 3 states; the model then predicts
// button 2 (layers reversed, thesis: "the same model ... in different orders").
#include <gtest/gtest.h>

#include <cmath>

#include "generators.hpp"
#include "hvt/identification/identify.hpp"
#include "hvt/identification/simulate.hpp"

namespace hvt::identification {
namespace {

constexpr double kSigmaF = 0.2;  // force sensor noise [N]

RegressionConfig PushButtonRegression() {
  RegressionConfig rc;
  rc.regressors = {"xd", "x", "1"};
  rc.derivative.half_window = 50;  // ±50 ms at 1 kHz
  return rc;
}

Model IdentifyButton1(const std::string& method, unsigned seed) {
  const testing::Trial trial = testing::MakeButtonTrial(testing::Button1(), seed);
  EXPECT_GE(trial.duration_s, 4.5);
  EXPECT_LE(trial.duration_s, 6.0);
  IdentifyConfig ic;
  ic.method = method;
  ic.states = 3;
  ic.regression = PushButtonRegression();
  ic.wkm.neighbors = 250;  // thesis c for the push-button
  ic.ssimp.restarts = 5;
  return Identify(BuildRegression(trial.table, ic.regression), ic);
}

void ExpectButton1Recovered(const Model& m) {
  ASSERT_EQ(m.num_states(), 3);
  // θ = [d, k, f0]; states in time order: free space, layer 1, layer 2.
  EXPECT_NEAR(m.states[1].theta[1], 500.0, 0.05 * 500.0);
  EXPECT_NEAR(m.states[2].theta[1], 1000.0, 0.05 * 1000.0);
  ASSERT_EQ(m.states[0].switch_to.size(), 1u);
  ASSERT_EQ(m.states[1].switch_to.size(), 1u);
  EXPECT_NEAR(m.states[0].switch_to[0].threshold, 0.04, 0.003);
  EXPECT_NEAR(m.states[1].switch_to[0].threshold, 0.07, 0.003);
  EXPECT_TRUE(m.states[1].stable && m.states[1].passive);
  EXPECT_TRUE(m.states[2].stable && m.states[2].passive);
  EXPECT_LT(m.mean_abs_error, 2.0 * kSigmaF);
}

class IdentPushButton : public ::testing::TestWithParam<unsigned> {};

TEST_P(IdentPushButton, WkmRecoversLayerStiffnessAndSwitchPositions) {
  ExpectButton1Recovered(IdentifyButton1("wkm", GetParam()));
}

TEST_P(IdentPushButton, SsImpRecoversLayerStiffnessAndSwitchPositions) {
  ExpectButton1Recovered(IdentifyButton1("ssimp", GetParam()));
}

TEST_P(IdentPushButton, Button1ModelPredictsButton2ForceWithinTheNoise) {
  // Identify on button 1, save and reload the model file, reuse its layers in button 2's order
  // and run it forward along a button-2 expert trajectory.
  const Model m1 = IdentifyButton1("wkm", GetParam());
  const Model reloaded = FromJson(ToJson(m1), "model.json");
  const Model m2 = ReorderStates(reloaded, {0, 2, 1});
  const testing::Trial trial = testing::MakeButtonTrial(testing::Button2(), GetParam() + 100);
  const Regression r2 = BuildRegression(trial.table, PushButtonRegression());
  SimulationInput in;
  in.t = r2.t;
  in.velocity = r2.velocity;
  in.position = r2.position;
  const SimulationResult sim = Simulate(m2, in);
  const Eigen::VectorXd e = sim.force - r2.y;
  const double rms = std::sqrt(e.squaredNorm() / static_cast<double>(e.size()));
  EXPECT_LT(rms, 1.5 * kSigmaF) << "rms prediction error vs measured force";
  const double bias = e.mean();
  EXPECT_LT(std::abs(bias), 0.1);
}

TEST_P(IdentPushButton, ModelPredictsAnotherButton1TrialAlongItsVelocityProfile) {
  // Velocity only: the model integrates its own position from its initial position.
  const Model m = IdentifyButton1("wkm", GetParam());
  const testing::Trial trial = testing::MakeButtonTrial(testing::Button1(), GetParam() + 200);
  SimulationInput in;
  in.t = Eigen::Map<const Eigen::VectorXd>(trial.table.columns[0].data(),
                                           static_cast<Eigen::Index>(trial.table.rows()));
  in.velocity = trial.v_true;
  const SimulationResult sim = Simulate(m, in);
  const Eigen::VectorXd e = sim.force - trial.f_true;
  EXPECT_LT(std::sqrt(e.squaredNorm() / static_cast<double>(e.size())), 1.5 * kSigmaF);
}

INSTANTIATE_TEST_SUITE_P(ExpertTrials, IdentPushButton, ::testing::Values(1u, 2u, 3u));

}  // namespace
}  // namespace hvt::identification
