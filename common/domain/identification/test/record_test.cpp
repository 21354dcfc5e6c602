#include "hvt/identification/record.hpp"

#include <gtest/gtest.h>

#include "hvt/core/error.hpp"
#include "hvt/identification/regression.hpp"
#include "hvt/identification/simulate.hpp"

namespace hvt::identification {
namespace {

// A few columns of a haptic_node record (the real one has 37; the reader needs only these).
const char* kRecordText =
    "t_ns,seq,x,y,z,vx,vy,vz,fx,fy,fz,fdx,fdy,fdz,causality,vdz\n"
    "5000000000,1,0.1,0.2,0.3,1,2,3,4,5,6,7,8,9,0,0\n"
    "5001000000,2,0.11,0.2,0.4,1,2,3,4,5,6,7,8,10,0,0\n"
    "5002500000,3,0.12,0.2,0.5,1,2,3,4,5,6,7,8,11,0,0\n"
    "5003000000,4,0.13,0.2,0.6,1,2,3,4,5,6,7,8,12,0,0\n";

std::string Message(const std::function<void()>& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(IdentRecord, PicksTheAxisColumnsAndTimeInSecondsFromTheStart) {
  const CsvTable rec = ParseCsv(kRecordText, "rec.csv");
  EXPECT_TRUE(LooksLikeRecord(rec));
  RecordOptions o;  // auto axis (no task_axis column: z), measured force
  const RecordTrial tr = TrialFromRecord(rec, o);
  EXPECT_EQ(tr.axis, "z");
  EXPECT_EQ(tr.force_column, "fz");
  ASSERT_EQ(tr.table.header, (std::vector<std::string>{"t", "x", "xd", "f"}));
  EXPECT_DOUBLE_EQ(tr.table.Column("t")[0], 0.0);
  EXPECT_NEAR(tr.table.Column("t")[2], 0.0025, 1e-15);
  EXPECT_EQ(tr.table.Column("x")[3], 0.6);
  EXPECT_EQ(tr.table.Column("xd")[0], 3.0);
  EXPECT_EQ(tr.table.Column("f")[0], 6.0);
  o.axis = "x";
  o.force = "rendered";
  const RecordTrial tx = TrialFromRecord(rec, o);
  EXPECT_EQ(tx.table.Column("x")[0], 0.1);
  EXPECT_EQ(tx.table.Column("f")[0], 7.0);
  o.time = "ticks";  // (seq − seq₀) × median period (1 ms here)
  const RecordTrial tt = TrialFromRecord(rec, o);
  EXPECT_NEAR(tt.table.Column("t")[2], 0.002, 1e-15);
  EXPECT_EQ(tt.time_column, "seq");
}

TEST(IdentRecord, EndsAtTheEndOfTheTaskUnlessAskedForEveryRow) {
  // Row 3 raises the end point (events bit 4, T_simstop) together with drilling (2); rows 4-5
  // are the hand holding still until the trial is stopped.
  const CsvTable rec = ParseCsv(
      "t_ns,seq,x,y,z,vx,vy,vz,fx,fy,fz,events\n"
      "0,1,0,0,0.10,0,0,1,0,0,40,0\n1000000,2,0,0,0.11,0,0,1,0,0,40,2\n"
      "2000000,3,0,0,0.12,0,0,1,0,0,40,6\n3000000,4,0,0,0.12,0,0,0,0,0,0,0\n"
      "4000000,5,0,0,0.12,0,0,0,0,0,0,0\n",
      "rec.csv");
  const RecordTrial cut = TrialFromRecord(rec, {});
  EXPECT_EQ(cut.table.rows(), 3u);
  EXPECT_EQ(cut.task_end_row, 3u);
  EXPECT_EQ(cut.rows_after_task_end, 2u);
  RecordOptions all;
  all.until = "stop";
  const RecordTrial whole = TrialFromRecord(rec, all);
  EXPECT_EQ(whole.table.rows(), 5u);
  EXPECT_EQ(whole.rows_after_task_end, 0u);
  // A record whose task never ended (or without events) is read as it is.
  EXPECT_EQ(TrialFromRecord(ParseCsv(kRecordText, "rec.csv"), {}).table.rows(), 4u);
  all.until = "end";
  EXPECT_EQ(Message([&] { return TrialFromRecord(rec, all); }),
            "--until: 'end' (accepted: task_end, stop)");
}

TEST(IdentRecord, AnEventsCellThatIsNoBitMaskIsRefusedWithItsRow) {
  // Found by the csv fuzzer: 3.3e124 in 'events' was cast to uint32_t (undefined behaviour).
  for (const char* bad : {"3.3e124", "4294967296", "2.5", "-4"}) {
    const CsvTable rec = ParseCsv(std::string("t_ns,seq,x,y,z,vx,vy,vz,fx,fy,fz,events\n"
                                              "0,1,0,0,0.10,0,0,1,0,0,40,0\n"
                                              "1000000,2,0,0,0.11,0,0,1,0,0,40,") +
                                      bad + "\n",
                                  "rec.csv");
    const std::string m = Message([&] { return TrialFromRecord(rec, {}); });
    EXPECT_NE(m.find("rec.csv: row 2 of the trial, column 'events': "), std::string::npos) << m;
    EXPECT_NE(m.find("is not an event bit mask (a whole number 0..4294967295)"), std::string::npos)
        << m;
  }
}

TEST(IdentRecord, ATrialCellThatIsNoTrialNumberIsRefusedWithItsRow) {
  const CsvTable rec = ParseCsv(
      "t_ns,seq,x,y,z,vx,vy,vz,fx,fy,fz,trial,trial_running\n"
      "0,1,0,0,0.10,0,0,1,0,0,40,0,0\n1000000,2,0,0,0.11,0,0,1,0,0,40,1e30,1\n",
      "rec.csv");
  EXPECT_EQ(Message([&] { return TrialFromRecord(rec, {}); }),
            "rec.csv: row 2, column 'trial': 1e+30 is not a trial number (a whole number "
            "0..2147483647)");
}

TEST(IdentRecord, AutoAxisComesFromTheTaskAxisColumn) {
  const CsvTable rec = ParseCsv(
      "t_ns,seq,x,y,z,vx,vy,vz,fx,fy,fz,task_axis\n"
      "0,1,1,2,3,4,5,6,7,8,9,1\n1000000,2,1,2.5,3,4,5,6,7,8,9,1\n",
      "rec.csv");
  EXPECT_EQ(TrialFromRecord(rec, {}).axis, "y");
  const CsvTable bad = ParseCsv(
      "t_ns,seq,x,y,z,vx,vy,vz,fx,fy,fz,task_axis\n"
      "0,1,1,2,3,4,5,6,7,8,9,5\n",
      "rec.csv");
  EXPECT_EQ(Message([&] { return TrialFromRecord(bad, {}); }),
            "rec.csv: row 1, column 'task_axis': 5 is not an axis (accepted: 0 = x, 1 = y, 2 = z)");
}

TEST(IdentRecord, RejectsBadOptionsMissingColumnsAndAdmittanceRowsForRenderedForce) {
  const CsvTable rec = ParseCsv(kRecordText, "rec.csv");
  RecordOptions o;
  o.axis = "w";
  EXPECT_EQ(Message([&] { return TrialFromRecord(rec, o); }),
            "--axis: 'w' is not an axis (accepted: x, y, z, auto)");
  o = {};
  o.force = "both";
  EXPECT_EQ(Message([&] { return TrialFromRecord(rec, o); }),
            "--force: 'both' (accepted: measured, rendered)");
  o = {};
  o.time = "wall";
  EXPECT_EQ(Message([&] { return TrialFromRecord(rec, o); }),
            "--time: 'wall' (accepted: clock, ticks)");
  const CsvTable no_time = ParseCsv("seq,z,vz,fz\n1,0,0,0\n", "rec.csv");
  EXPECT_NE(
      Message([&] { return TrialFromRecord(no_time, {}); }).find("needs a time column 't_ns'"),
      std::string::npos);
  const CsvTable no_force = ParseCsv("t_ns,seq,z,vz\n1,1,0,0\n2,2,1,0\n", "rec.csv");
  EXPECT_EQ(Message([&] {
              return TrialFromRecord(no_force, {});
            }).rfind("rec.csv: missing column 'fz'", 0),
            0u);
  const CsvTable back = ParseCsv("t_ns,seq,z,vz,fz\n2,1,0,0,0\n1,2,0,0,0\n", "rec.csv");
  EXPECT_EQ(Message([&] { return TrialFromRecord(back, {}); }),
            "rec.csv: row 2, column 't_ns': time does not increase");
  const CsvTable adm =
      ParseCsv("t_ns,seq,z,vz,fz,fdz,causality\n0,1,0,0,0,0,0\n1000000,2,1,0,0,0,1\n", "drill.csv");
  o = {};
  o.force = "rendered";
  EXPECT_EQ(Message([&] { return TrialFromRecord(adm, o); }),
            "drill.csv: row 2, column 'causality' = 1: the scene rendered a velocity (vdz), not a "
            "force, there; identify the measured force (--force measured)");
  o.force = "measured";
  EXPECT_NO_THROW(TrialFromRecord(adm, o));
  o.axis = "y";  // the wrong axis: the tool did not move along it
  EXPECT_EQ(Message([&] { return TrialFromRecord(rec, o); }),
            "rec.csv: column 'y' is constant: the tool did not move along y (choose the task axis "
            "with --axis x|y|z)");
}

TEST(IdentRecord, NanosecondTimeReadAsSecondsIsAnError) {
  EXPECT_NE(Message([] {
              CheckTimeInSeconds({0, 1, 2}, "rec.csv", "t_ns");
            }).find("rec.csv: time column 't_ns' is in ns, not seconds"),
            std::string::npos);
  EXPECT_NE(Message([] {
              CheckTimeInSeconds({0, 1e6, 2e6, 3e6}, "a.csv", "t");
            })
                .find("a.csv: time column 't' has a median step of 1e+06 s: it looks like "
                      "nanoseconds"),
            std::string::npos);
  EXPECT_NO_THROW(CheckTimeInSeconds({0, 0.001, 0.002}, "a.csv", "t"));
  EXPECT_NO_THROW(CheckTimeInSeconds({0, 1, 2}, "a.csv", "t"));  // slow, but seconds
  // Where it is used: identify (BuildRegression) and simulate read a record's t_ns as seconds.
  const CsvTable rec = ParseCsv(kRecordText, "rec.csv");
  RegressionConfig rc;
  rc.time_column = "t_ns";
  rc.position_column = "z";
  rc.output_column = "fz";
  rc.regressors = {"x", "1"};
  EXPECT_NE(Message([&] { return BuildRegression(rec, rc); }).find("--record FILE"),
            std::string::npos);
  Model m;
  m.regressors = {"1"};
  m.states.resize(1);
  m.states[0].theta = Eigen::VectorXd::Ones(1);
  EXPECT_NE(
      Message([&] { return SimulationInputFromCsv(rec, m, "t_ns", "vz", "z"); }).find("in ns"),
      std::string::npos);
}

}  // namespace
}  // namespace hvt::identification
