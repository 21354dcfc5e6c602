// MaxDisplayStep on records made tick by tick by the simulated display: the force a holding
// hand feels when the velocity command jolts must count as a step, the force sensor's noise
// must not, and impedance rows keep the commanded force.
#include <gtest/gtest.h>

#include <cmath>

#include "fault_scenarios.hpp"
#include "hvt/device/simulated_display.hpp"

namespace {

using hvt::faultbench::DisplayStep;
using hvt::faultbench::MaxDisplayStep;
using hvt::faultbench::Record;

constexpr double kPeriodNs = 1e6;

/// 3 s of admittance rows: a hand holding its grip at 0 (800 N/m, 60 Ns/m) on the simulated
/// display, which is commanded the velocity `v_d(tick)` along y (and the position it
/// integrates to, as the loop does).
template <class Velocity>
Record Admittance(Velocity v_d) {
  hvt::device::SimulatedDisplayConfig c;
  c.human = hvt::device::ParseOperator("track:to=0,speed=0.01,axis=y");
  hvt::device::SimulatedDisplay display(c);
  Record r;
  r.columns = {"t_ns", "causality", "fx", "fy", "fz", "f_render_x", "f_render_y", "f_render_z"};
  hvt::device::DeviceCommand cmd;
  hvt::core::ToolState s;
  for (int i = 0; i < 3000; ++i) {
    display.Read(s);
    r.rows.push_back({i * kPeriodNs, 1.0, s.f_meas_W.x(), s.f_meas_W.y(), s.f_meas_W.z(), 0, 0, 0});
    cmd.v_d_W.y() = v_d(i);
    cmd.x_d_W.y() += cmd.v_d_W.y() * 1e-3;
    display.Write(cmd);
  }
  return r;
}

TEST(MaxDisplayStep, SensorNoiseAloneIsNoStepButItsRawReadingsAre) {
  const Record r = Admittance([](int) { return 0.0; });
  const DisplayStep d = MaxDisplayStep(r, 0, 3e9);
  EXPECT_EQ(d.source, "f_meas");
  EXPECT_LT(d.max_step_N, 0.8) << "σ 0.2 N of sensor noise read as a display step";
  // Why the median: the raw readings step by more than the target with nothing happening.
  EXPECT_GT(d.raw_f_meas_step_N, 1.0);
}

TEST(MaxDisplayStep, AJoltOfTheVelocityCommandIsCaughtWhereItHappens) {
  // 0.2 m/s from one tick to the next at tick 1500 (the hand's damper alone: 12 N); the
  // display and the arm take it up over some 15 ticks, 1.19 N in the largest (0.1 m/s gives
  // the same: the display's limits bound it).
  const Record r = Admittance([](int i) { return i >= 1500 ? 0.2 : 0.0; });
  const DisplayStep d = MaxDisplayStep(r, 0, 3e9);
  EXPECT_GT(d.max_step_N, 1.0);
  EXPECT_GE(d.row, 1500u);
  EXPECT_LE(d.row, 1530u) << "the display and the arm answer within ms, not later";
  // Outside the window the same record has no step.
  EXPECT_LT(MaxDisplayStep(r, 0, 1400 * kPeriodNs).max_step_N, 0.8);
}

TEST(MaxDisplayStep, TheSameVelocityRampedIn250MsIsNoStep) {
  const Record r = Admittance([](int i) { return 0.2 * std::clamp((i - 1500) / 250.0, 0.0, 1.0); });
  EXPECT_LT(MaxDisplayStep(r, 0, 3e9).max_step_N, 0.8);
}

TEST(MaxDisplayStep, ImpedanceRowsTakeTheCommandedForceAndSayWhichColumn) {
  Record r;
  r.columns = {"t_ns", "causality", "fx", "fy", "fz", "f_render_x", "f_render_y", "f_render_z"};
  for (int i = 0; i < 100; ++i) {
    // The sensor is noisy (±1 N every tick); the commanded force steps by 1.5 N at row 50.
    r.rows.push_back({i * kPeriodNs, 0.0, i % 2 ? 1.0 : -1.0, 0, 0, i >= 50 ? 1.5 : 0.0, 0, 0});
  }
  DisplayStep d = MaxDisplayStep(r, 0, 1e9);
  EXPECT_EQ(d.source, "f_render");
  EXPECT_DOUBLE_EQ(d.max_step_N, 1.5);
  EXPECT_EQ(d.row, 50u);
  EXPECT_EQ(d.raw_f_meas_step_N, 0.0);
  // From row 80 on the scene is admittance: its pairs (and the switch) read the sensor.
  for (int i = 80; i < 100; ++i) r.rows[i][1] = 1.0;
  d = MaxDisplayStep(r, 0, 1e9);
  EXPECT_EQ(d.source, "f_render+f_meas");
  EXPECT_DOUBLE_EQ(MaxDisplayStep(r, 81 * kPeriodNs, 1e9).raw_f_meas_step_N, 2.0);
  EXPECT_THROW(MaxDisplayStep(Record{{"t_ns"}, {}}, 0, 1), std::runtime_error);
}

}  // namespace
