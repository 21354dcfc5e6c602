// Regression test on a drilling trial recorded by the product (testdata/drilling_pause_record.csv,
// see testdata/README.md): a simulated trainer approaches the bone, presses on it for about
// half a second before it cuts, then drills to the end point. Identified as the Chain
// integration test does (WKM, 4 states, xdd, xd, x, 1, c = 40), the model must replay its own
// recording: the forward run's mean |e| within 3× the identification's (3.22) ē.
#include <gtest/gtest.h>

#include "hvt/identification/identify.hpp"
#include "hvt/identification/record.hpp"
#include "hvt/identification/simulate.hpp"

namespace hvt::identification {
namespace {

const std::string kRecord = std::string(HVT_IDENT_TESTDATA_DIR) + "/drilling_pause_record.csv";

struct Replay {
  Model model;
  double forward_mae = 0.0;
};

Replay IdentifyAndReplay(int min_segment) {
  IdentifyConfig ic;
  ic.method = "wkm";
  ic.states = 4;
  ic.regression.regressors = {"xdd", "xd", "x", "1"};
  ic.wkm.neighbors = 40;
  ic.wkm.min_segment = min_segment;
  const Regression reg =
      BuildRegression(TrialFromRecord(ReadCsvFile(kRecord), RecordOptions{}).table, ic.regression);
  Replay r{Identify(reg, ic), 0.0};
  r.forward_mae = (Simulate(r.model, SimulationInputFromRegression(reg, r.model)).force - reg.y)
                      .array()
                      .abs()
                      .mean();
  return r;
}

TEST(IdentDrillingRecord, APauseAtTheBoneReplaysWithinThreeTimesTheIdentificationError) {
  const Replay r = IdentifyAndReplay(0);
  RecordProperty("ident_mae_N", std::to_string(r.model.mean_abs_error));
  RecordProperty("forward_mae_N", std::to_string(r.forward_mae));
  EXPECT_LE(r.forward_mae, 3.0 * r.model.mean_abs_error);
  // Every visit lasts at least the differentiator's half window (the default min_segment).
  for (const Segment& s : r.model.segments) {
    EXPECT_GE(s.end - s.start + 1, r.model.derivative.half_window)
        << "segment [" << s.start << ", " << s.end << "] of state " << s.state;
  }
  // A left-to-right chain: approach, pressing (two states), cutting.
  ASSERT_EQ(r.model.segments.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.model.segments[static_cast<std::size_t>(i)].state, i);
}

TEST(IdentDrillingRecord, OneSampleVisitsLeftByTheRefinementBreakTheReplay) {
  // The defect this record was kept for: refinement without a minimum left visits of one
  // sample; the first of them became state 0's first switching condition, 3.6 µm below the
  // real one, and the replay entered a pressing state (61 700 N/m) while the drill still
  // approached, then stayed in the wrong pressing state: mean |e| 5× ē, max 142 N.
  const Replay r = IdentifyAndReplay(1);
  int single = 0;
  for (const Segment& s : r.model.segments) single += s.end == s.start;
  EXPECT_GT(single, 0);
  EXPECT_GT(r.forward_mae, 3.0 * r.model.mean_abs_error);
}

}  // namespace
}  // namespace hvt::identification
