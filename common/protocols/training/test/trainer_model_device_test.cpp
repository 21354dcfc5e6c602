// TrainerModelDevice: the identified trainer model as a haptic display (thesis §4.3).
#include "hvt/training/trainer_model_device.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hvt/core/error.hpp"
#include "hvt/training/reference_models.hpp"

namespace hvt::training {
namespace {

std::string Data(const char* name) { return std::string("test/testdata/") + name; }

TrainerModelDeviceConfig ButtonConfig() {
  TrainerModelDeviceConfig c;
  c.task_axis_W = Eigen::Vector3d(0, 0, -1);  // the button is pushed down
  c.start_W = Eigen::Vector3d(0.1, 0.2, 0.3);
  c.v_ref_mps = 0.02;
  c.accept_non_passive = true;  // Table 3.6's free-space state has k = −32
  return c;
}

device::DeviceCommand Cmd(uint32_t trial, bool pause = false) {
  device::DeviceCommand cmd;
  cmd.shown.trial = trial;
  cmd.shown.pause = pause;
  return cmd;
}

TEST(TrainerModelDevice, RefusesANonPassiveModelNamingStateAndFlag) {
  TrainerModelDeviceConfig c = ButtonConfig();
  c.accept_non_passive = false;
  try {
    TrainerModelDevice d(PushButtonTrainerModel(), c);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("state 0"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--accept-non-passive"), std::string::npos) << e.what();
  }
  c.accept_non_passive = true;
  TrainerModelDevice d(PushButtonTrainerModel(), c);
  EXPECT_TRUE(d.has_non_passive_state());
}

TEST(TrainerModelDevice, RefusesOtherRegressors) {
  identification::Model m = PushButtonTrainerModel();
  m.regressors[2] = "f_peer";
  EXPECT_THROW(TrainerModelDevice(m, ButtonConfig()), core::InputError);
  identification::Model empty;
  EXPECT_THROW(TrainerModelDevice(empty, ButtonConfig()), core::InputError);
}

TEST(TrainerModelDevice, RefusesAnInvalidConfiguration) {
  TrainerModelDeviceConfig c = ButtonConfig();
  c.task_axis_W.setZero();
  EXPECT_THROW(TrainerModelDevice(PushButtonTrainerModel(), c), core::InputError);
  c = ButtonConfig();
  c.v_ref_mps = 10.0;  // beyond the device's 1.5 m/s
  EXPECT_THROW(TrainerModelDevice(PushButtonTrainerModel(), c), core::InputError);
  c = ButtonConfig();
  c.reference.t_s = {0.0, 1.0, 1.0};
  c.reference.v_mps = {0.0, 0.1, 0.1};
  EXPECT_THROW(TrainerModelDevice(PushButtonTrainerModel(), c), core::InputError);
  c.reference.t_s = {0.0, 1.0};
  EXPECT_THROW(TrainerModelDevice(PushButtonTrainerModel(), c), core::InputError);
  c = ButtonConfig();
  c.period_s = 0.0;
  EXPECT_THROW(TrainerModelDevice(PushButtonTrainerModel(), c), core::InputError);
  c = ButtonConfig();
  c.start_W.x() = std::nan("");
  EXPECT_THROW(TrainerModelDevice(PushButtonTrainerModel(), c), core::InputError);
  c = ButtonConfig();
  c.limits.max_force_N = 0.0;
  EXPECT_THROW(TrainerModelDevice(PushButtonTrainerModel(), c), core::InputError);
}

TEST(TrainerModelDevice, APassiveModelNeedsNoFlag) {
  identification::Model m = PushButtonTrainerModel();
  m.states.erase(m.states.begin());  // drop the free-space state (k < 0)
  m.states[0].switch_to[0].to_state = 1;
  TrainerModelDeviceConfig c = ButtonConfig();
  c.accept_non_passive = false;
  TrainerModelDevice d(m, c);
  EXPECT_FALSE(d.has_non_passive_state());
}

TEST(TrainerModelDevice, RunsThePushButtonModelAlongTheReference) {
  TrainerModelDevice d(PushButtonTrainerModel(), ButtonConfig());
  core::ToolState s;
  for (int i = 0; i < 2500; ++i) d.Write(Cmd(1));  // 2.5 s at 2 cm/s: x = 5 cm, state 1
  d.Read(s);
  const double x = 0.0499;  // trapezoid from v = 0.02 after the first step
  EXPECT_NEAR((s.p_W - Eigen::Vector3d(0.1, 0.2, 0.3)).dot(Eigen::Vector3d(0, 0, -1)), x, 1e-4);
  EXPECT_NEAR(s.p_W.x(), 0.1, 1e-15);
  EXPECT_EQ(d.state(), 1);
  EXPECT_NEAR(s.v_W.z(), -0.02, 1e-15);
  // f_t = 498 x + 61 ẋ − 20 along the push direction.
  EXPECT_NEAR(s.f_meas_W.z(), -(498.0 * x + 61.0 * 0.02 - 20.0), 0.05);
  for (int i = 0; i < 2500; ++i) d.Write(Cmd(1));  // x = 10 cm: state 2
  d.Read(s);
  EXPECT_EQ(d.state(), 2);
  EXPECT_NEAR(-s.f_meas_W.z(), 1012.0 * 0.1 + 121.0 * 0.02 - 55.0, 0.2);
}

TEST(TrainerModelDevice, PauseHoldsPositionAndForceAndIsCounted) {
  TrainerModelDevice d(PushButtonTrainerModel(), ButtonConfig());
  core::ToolState a, b;
  for (int i = 0; i < 2500; ++i) d.Write(Cmd(1));
  d.Read(a);
  for (int i = 0; i < 700; ++i) d.Write(Cmd(1, true));
  d.Read(b);
  EXPECT_EQ(a.p_W, b.p_W);
  EXPECT_EQ(a.f_meas_W, b.f_meas_W);
  EXPECT_EQ(b.v_W, Eigen::Vector3d::Zero());
  EXPECT_EQ(d.paused_ticks(), 700u);
  d.Write(Cmd(1));  // play: resumes where it paused
  d.Read(b);
  EXPECT_NEAR((b.p_W - a.p_W).norm(), 0.02e-3, 1e-9);
}

TEST(TrainerModelDevice, ANewTrialStartsTheReferenceAgain) {
  TrainerModelDevice d(PushButtonTrainerModel(), ButtonConfig());
  core::ToolState s;
  for (int i = 0; i < 3000; ++i) d.Write(Cmd(1, i % 2 == 0));
  EXPECT_GT(d.paused_ticks(), 0u);
  d.Write(Cmd(2));
  d.Read(s);
  EXPECT_EQ(d.state(), 0);
  EXPECT_EQ(d.paused_ticks(), 0u);
  EXPECT_NEAR((s.p_W - Eigen::Vector3d(0.1, 0.2, 0.3)).norm(), 0.0, 1e-12);
}

TEST(TrainerModelDevice, ClampsTheForceToTheDeviceLimitAndCounts) {
  TrainerModelDeviceConfig c = ButtonConfig();
  c.limits.max_force_N = 20.0;
  TrainerModelDevice d(PushButtonTrainerModel(), c);
  core::ToolState s;
  for (int i = 0; i < 5000; ++i) d.Write(Cmd(1));
  d.Read(s);
  EXPECT_NEAR(s.f_meas_W.norm(), 20.0, 1e-12);
  EXPECT_GT(d.clamped_ticks(), 0u);
}

TEST(TrainerModelDevice, FollowsAPiecewiseLinearProfile) {
  TrainerModelDeviceConfig c = ButtonConfig();
  c.reference = LoadReference(Data("reference_ok.csv"));
  TrainerModelDevice d(PushButtonTrainerModel(), c);
  core::ToolState s;
  for (int i = 0; i < 500; ++i) d.Write(Cmd(1));
  d.Read(s);
  EXPECT_NEAR(-s.v_W.z(), 0.01, 1e-4);  // half-way up the ramp
  for (int i = 0; i < 6500; ++i) d.Write(Cmd(1));
  d.Read(s);
  EXPECT_NEAR(s.v_W.z(), 0.0, 1e-12);  // held at the last value after the end
  // ∫v = 0.5·1·0.02 + 4·0.02 + 0.5·1·0.02 = 0.1 m
  EXPECT_NEAR((s.p_W - c.start_W).norm(), 0.1, 1e-4);
}

TEST(LoadReference, ReadsTAndXdOrAHapticNodeRecord) {
  const ReferenceProfile r = LoadReference(Data("reference_ok.csv"));
  ASSERT_EQ(r.t_s.size(), 4u);
  EXPECT_DOUBLE_EQ(r.v_mps[1], 0.02);
  // A haptic_node record: the rows while its first trial ran, time from the trial start.
  const ReferenceProfile rec = LoadReference(Data("record.csv"), 'z');
  ASSERT_EQ(rec.t_s.size(), 40u);
  EXPECT_NEAR(rec.t_s[0], 0.0, 1e-12);
  EXPECT_NEAR(rec.t_s[1], 1e-3, 1e-12);
  EXPECT_NEAR(rec.v_mps[20], 0.02, 1e-12);
}

TEST(LoadReference, ErrorsNameFileRowAndColumn) {
  auto message = [](const std::string& path, char axis = 'z') {
    try {
      LoadReference(path, axis);
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string m = message(Data("reference_not_increasing.csv"));
  EXPECT_NE(m.find("reference_not_increasing.csv"), std::string::npos) << m;
  EXPECT_NE(m.find("row 3"), std::string::npos) << m;
  EXPECT_NE(m.find("column t"), std::string::npos) << m;
  m = message(Data("reference_bad_cell.csv"));
  EXPECT_NE(m.find("reference_bad_cell.csv"), std::string::npos) << m;
  EXPECT_NE(m.find("xd"), std::string::npos) << m;
  m = message(Data("reference_no_columns.csv"));
  EXPECT_NE(m.find("time, vel"), std::string::npos) << m;
  m = message(Data("missing.csv"));
  EXPECT_NE(m.find("missing.csv"), std::string::npos) << m;
  m = message(Data("record.csv"), 'w');
  EXPECT_NE(m.find("axis"), std::string::npos) << m;
}

}  // namespace
}  // namespace hvt::training

namespace hvt::training {
namespace {

TEST(TrainerModelDevice, ReturnsToItsStartAtRestBetweenTheTrialsOfASession) {
  // A session's next trial starts from the task's start state: the model must not wait
  // where the last trial ended (in the bone), or the next trial's collision fires at t = 0.
  const TrainerModelDeviceConfig c = ButtonConfig();
  TrainerModelDevice d(PushButtonTrainerModel(), c);
  device::DeviceCommand run = Cmd(1);
  run.shown.session = true;
  run.shown.trial_running = true;
  core::ToolState s;
  for (int i = 0; i < 1500; ++i) d.Write(run);
  d.Read(s);
  ASSERT_GT((s.p_W - c.start_W).norm(), 0.01) << "the model moved in its trial";
  device::DeviceCommand between = run;
  between.shown.trial_running = false;  // stopped: trial 1 is over, trial 2 not yet started
  d.Write(between);
  d.Read(s);
  EXPECT_LT((s.p_W - c.start_W).norm(), 1e-12);
  EXPECT_EQ(s.v_W.norm(), 0.0);
  EXPECT_EQ(s.f_meas_W.norm(), 0.0);
  for (int i = 0; i < 100; ++i) d.Write(between);
  d.Read(s);
  EXPECT_LT((s.p_W - c.start_W).norm(), 1e-12) << "it stays there until the next trial";
}

}  // namespace
}  // namespace hvt::training
