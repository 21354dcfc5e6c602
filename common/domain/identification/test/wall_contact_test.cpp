// Regression test of issue item 3 on a wall-contact trial recorded by the product itself
// (testdata/wall_bounce_record.csv, see testdata/README.md): a lever bouncing on a rigid wall,
// free space ↔ stiff contact, 12 contacts. An identified model run forward must follow its own
// recording: its mean absolute force error within 3× the identification's (3.22) ē.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "hvt/identification/identify.hpp"
#include "hvt/identification/record.hpp"
#include "hvt/identification/simulate.hpp"

namespace hvt::identification {
namespace {

const std::string kRecord = std::string(HVT_IDENT_TESTDATA_DIR) + "/wall_bounce_record.csv";

RecordTrial WallTrial(const std::string& time = "clock") {
  RecordOptions o;
  o.axis = "z";
  o.force = "rendered";  // the wall's force on the tool; the sensor reads the (simulated) hand
  o.time = time;
  return TrialFromRecord(ReadCsvFile(kRecord), o);
}

struct Identified {
  Regression reg;
  Model model;
};

Identified IdentifyWall() {
  IdentifyConfig ic;
  ic.method = "wkm";
  ic.states = 2;
  ic.regression.regressors = {"xd", "x", "1"};
  Identified r{BuildRegression(WallTrial().table, ic.regression), {}};
  r.model = Identify(r.reg, ic);
  return r;
}

double MeanAbs(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).array().abs().mean();
}

// The switching conditions as the old code assembled them: direction from the position at
// the segment's entry (threshold above it = rising), boundaries of equal target and direction
// averaged. Same segments, so the same θ and ē.
Model OldConditions(Model m, const Regression& reg) {
  for (auto& st : m.states) st.switch_to.clear();
  for (std::size_t g = 1; g < m.segments.size(); ++g) {
    const Segment& a = m.segments[g - 1];
    const int k = m.segments[g].start;
    SwitchCondition c;
    c.to_state = m.segments[g].state;
    c.count = 1;
    c.threshold = 0.5 * (reg.position[k - 1] + reg.position[k]);
    c.rising = c.threshold > reg.position[a.start];
    auto& list = m.states[static_cast<std::size_t>(a.state)].switch_to;
    auto it = std::find_if(list.begin(), list.end(), [&](const SwitchCondition& e) {
      return e.to_state == c.to_state && e.rising == c.rising;
    });
    if (it == list.end()) {
      list.push_back(c);
    } else {
      it->threshold += (c.threshold - it->threshold) / (it->count + 1);
      ++it->count;
    }
  }
  return m;
}

// The switching of the old code (levels, first match), kept here to show what it did.
Eigen::VectorXd LevelSwitchedForce(const Model& m, const Regression& reg) {
  Eigen::VectorXd f(reg.rows());
  int state = m.initial_state;
  Eigen::VectorXd row(reg.cols());
  for (Eigen::Index k = 0; k < reg.rows(); ++k) {
    for (int hops = 0; hops < m.num_states(); ++hops) {
      int next = -1;
      for (const auto& c : m.states[static_cast<std::size_t>(state)].switch_to) {
        const double x = reg.position[k];
        if ((c.rising && x >= c.threshold) || (!c.rising && x <= c.threshold)) {
          next = c.to_state;
          break;
        }
      }
      if (next < 0 || next == state) break;
      state = next;
    }
    row = reg.X.row(k).transpose();
    f[k] = m.Predict(state, row.data());
  }
  return f;
}

TEST(IdentWallContact, RecordIsAFreeSpaceContactTrial) {
  const RecordTrial tr = WallTrial();
  EXPECT_EQ(tr.axis, "z");
  EXPECT_EQ(tr.force_column, "fdz");
  ASSERT_EQ(tr.table.rows(), 4000u);
  const auto& t = tr.table.Column("t");
  EXPECT_EQ(t.front(), 0.0);
  EXPECT_NEAR(t.back(), 4.0, 0.05);  // seconds from the trial start, not ns
  int contacts = 0;
  const auto& f = tr.table.Column("f");
  for (std::size_t k = 1; k < f.size(); ++k) contacts += f[k - 1] == 0.0 && f[k] > 0.0;
  EXPECT_GE(contacts, 10);
}

TEST(IdentWallContact, ForwardRunFollowsItsOwnRecording) {
  const Identified id = IdentifyWall();
  const Model& m = id.model;
  ASSERT_EQ(m.num_states(), 2);
  // State 0 free space (≈ 0 N), state 1 the wall (k ≈ 20 000 N/m pushing up, f = −k z + …).
  EXPECT_LT(std::abs(m.states[0].theta[1]), 100.0);
  EXPECT_LT(m.states[1].theta[1], -15000.0);
  // Into the wall is falling, out of it rising — read off the motion at the boundaries.
  ASSERT_EQ(m.states[0].switch_to.size(), 1u);
  ASSERT_EQ(m.states[1].switch_to.size(), 1u);
  EXPECT_FALSE(m.states[0].switch_to[0].rising);
  EXPECT_TRUE(m.states[1].switch_to[0].rising);
  EXPECT_NEAR(m.states[0].switch_to[0].threshold, -0.02, 5e-4);
  EXPECT_NEAR(m.states[1].switch_to[0].threshold, -0.02, 5e-4);
  EXPECT_GT(m.states[0].switch_to[0].count, 10);
  EXPECT_LT(m.mean_abs_error, 0.5);

  // Forward along the recorded trajectory (what `skillid report` does).
  const SimulationInput in = SimulationInputFromRegression(id.reg, m);
  const SimulationResult run = Simulate(m, in);
  const double forward = MeanAbs(run.force, id.reg.y);
  RecordProperty("ident_mae_N", std::to_string(m.mean_abs_error));
  RecordProperty("forward_mae_N", std::to_string(forward));
  EXPECT_LE(forward, 3.0 * m.mean_abs_error);

  // The same run on the real-time runner, measured position (StepAt).
  TrainerModelRunner runner;
  runner.Configure(m);
  runner.Reset(in.position[0]);
  for (Eigen::Index k = 0; k < in.t.size(); ++k) {
    ASSERT_NEAR(runner.StepAt(in.position[k], in.velocity[k], 0.0), run.force[k], 1e-9)
        << "sample " << k;
  }

  // The old code on the same segments: directions from the segment entries and level
  // switching put the model in the stiff contact state through free space (tens of N).
  const double old_forward =
      MeanAbs(LevelSwitchedForce(OldConditions(m, id.reg), id.reg), id.reg.y);
  RecordProperty("old_forward_mae_N", std::to_string(old_forward));
  EXPECT_GT(old_forward, 30.0 * m.mean_abs_error);
  // Crossings alone do not rescue the old directions (a contact left "falling" is left only
  // when the tool goes back down through the wall: the model lags a whole phase behind).
  const double old_dir = MeanAbs(Simulate(OldConditions(m, id.reg), in).force, id.reg.y);
  RecordProperty("old_directions_crossing_mae_N", std::to_string(old_dir));
  EXPECT_GT(old_dir, 3.0 * m.mean_abs_error);
}

TEST(IdentWallContact, VelocityOnlyForwardRunFollowsTheRecording) {
  // Position integrated from the recorded velocity alone. The simulated display advances its
  // physics one period per tick while the record's clock jitters by milliseconds (no --rt), so
  // the tick time is the one to integrate with (RecordOptions::time = "ticks").
  const Identified id = IdentifyWall();
  const RecordTrial tr = WallTrial("ticks");
  SimulationInput in;
  const auto& t = tr.table.Column("t");
  const auto& v = tr.table.Column("xd");
  in.t = Eigen::Map<const Eigen::VectorXd>(t.data(), static_cast<Eigen::Index>(t.size()));
  in.velocity = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  const SimulationResult run = Simulate(id.model, in);
  EXPECT_LT((run.position - id.reg.position).cwiseAbs().maxCoeff(), 5e-4);
  const double forward = MeanAbs(run.force, id.reg.y);
  RecordProperty("velocity_only_forward_mae_N", std::to_string(forward));
  EXPECT_LE(forward, 3.0 * id.model.mean_abs_error);
}

}  // namespace
}  // namespace hvt::identification
