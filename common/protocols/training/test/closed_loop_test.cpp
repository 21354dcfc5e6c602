// fvl_model with the trainer model in the loop: the strategy on the trainer node pauses the
// TrainerModelDevice (DeviceCommand::shown.pause), the student node corrects; the two agree.
#include <gtest/gtest.h>

#include "hvt/training/reference_models.hpp"
#include "hvt/training/strategy.hpp"
#include "hvt/training/trainer_model_device.hpp"
#include "strategy_fixture.hpp"

namespace hvt::training {
namespace {

TEST(ClosedLoop, FvlModelPausesTheModelUntilTheStudentCatchesUp) {
  TrainerModelDeviceConfig c;
  c.accept_non_passive = true;
  c.v_ref_mps = 0.02;
  TrainerModelDevice model(PushButtonTrainerModel(), c);
  StrategyRunner student("fvl_model"), trainer("fvl_model");
  testing::Tick st(Role::kStudent), tr(Role::kTrainer);
  device::DeviceCommand cmd;
  cmd.shown.trial = 1;
  core::ToolState t_state;
  double x_s = 0.0;
  int paused_ticks = 0, student_pauses = 0;
  for (int k = 0; k < 5000; ++k) {
    model.Read(t_state);
    const double f_t = t_state.f_meas_W.z();
    // A student who stays 1 cm behind unless corrected: 500 N/m more compliance.
    const double f_s = std::max(0.0, 500.0 * (x_s - 0.04));
    st.Forces(f_s, f_t).Impedance(-f_s);
    tr.Forces(f_t, f_s).Impedance(0.0);
    st.fx = {};
    tr.fx = {};
    student.Apply(st.in, st.out, st.fx);
    trainer.Apply(tr.in, tr.out, tr.fx);
    EXPECT_EQ(st.fx.pause_model, tr.fx.pause_model) << k;
    // The correction moves the student through his arm (100 Ns/m).
    x_s += 1e-3 * (0.7 * t_state.v_W.z() + st.fx.correction_W.z() / 100.0);
    cmd.shown.pause = tr.fx.pause_model;
    model.Write(cmd);
    paused_ticks += tr.fx.pause_model;
    student_pauses += st.fx.pause_model;
  }
  EXPECT_GT(paused_ticks, 100);
  EXPECT_EQ(model.paused_ticks(), static_cast<uint64_t>(paused_ticks));
  EXPECT_NEAR(student.strategy(student.active())->paused_s(), 1e-3 * student_pauses, 1e-9);
  model.Read(t_state);
  EXPECT_LT(t_state.p_W.z(), 0.02 * 5.0 - 1e-3);  // the pauses delayed the model
}

}  // namespace
}  // namespace hvt::training
