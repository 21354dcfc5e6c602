// The logger in-process (in-process transport): trials are delimited by TrialEvents, evaluated
// from the stored samples, and published as TrialResult; events out of order, duplicated or
// missing; sequence gaps per user and trial; export and report of the database.
#include "eval_logger_app.hpp"

#include <gtest/gtest.h>
#include <matio.h>
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <regex>
#include <set>
#include <string>
#include <thread>

#include "export_report.hpp"
#include "hvt/core/clock.hpp"
#include "recompute.hpp"
#include "test_util.hpp"

namespace hvt::eval_logger {
namespace {

using testing::Bytes;
using testing::TempPath;
using Kind = core::TrialEventKind;

// Sample k (t = k ms after `base_ns`) of the constructed trial of features_test: drilling
// force `drill_N` from 3 to 13 s, 50 N from 13 to 15 s.
core::HapticStateMsg ConstructedSample(const std::string& user, core::WireRole role, int k,
                                       uint64_t seq, int64_t base_ns, double drill_N = 40) {
  core::HapticStateMsg m;
  m.user_id = core::UserId(user);
  m.user_name = core::MakeName(user);
  m.role = role;
  m.incarnation = 5;
  m.sequence_number = seq;
  m.send_time_ns = base_ns + k * 1'000'000LL;
  if (k >= 2000 && k < 3000) {
    m.scene_state = 1;
    m.measured_force[2] = 20;
  } else if (k >= 3000 && k < 13000) {
    m.scene_state = 2;
    m.measured_force[2] = drill_N;
    m.linear_velocity[2] = 0.010;
  } else if (k >= 13000 && k < 15000) {
    m.scene_state = 2;
    m.measured_force[2] = 50;
    m.linear_velocity[2] = 0.014;
  }
  return m;
}

class Session {
 public:
  explicit Session(const std::string& db, LoggerConfig config = {}) : db_(db) {
    transport::TransportConfig tc;
    tc.vendor = transport::Vendor::kInProcess;
    tc.domain_id = ++domain_;
    part_ = transport::CreateParticipant(tc);
    config.batch_period_ms = 10;
    logger_ =
        std::make_unique<Logger>(config, std::make_unique<Store>(db, Store::Mode::kWrite), *part_);
    events_ = std::make_unique<transport::Writer<core::TrialEventMsg>>(*part_,
                                                                       transport::kTrialEventTopic);
    results_ = std::make_unique<transport::QueueReader<core::TrialResultMsg>>(
        *part_, transport::kTrialResultTopic);
    logger_->Start();
  }
  ~Session() { logger_->Stop(); }

  transport::Writer<core::HapticStateMsg>& StateWriter(const std::string& user) {
    auto& w = writers_[user];
    if (!w) {
      transport::EndpointOptions o;
      o.partitions = {transport::StatePartition(user)};
      w = std::make_unique<transport::Writer<core::HapticStateMsg>>(
          *part_, transport::kHapticStateTopic, o);
    }
    return *w;
  }
  void Event(const std::string& user, uint32_t trial, Kind kind, double t_s,
             uint64_t sample_sequence = 0) {
    core::TrialEventMsg e;
    e.sample_sequence = sample_sequence;
    e.sequence_number = ++event_seq_;
    e.user_name = core::MakeName(user);
    e.trial = trial;
    e.kind = kind;
    e.trial_time = t_s;
    e.send_time_ns = base_ns_ + static_cast<int64_t>(std::llround(t_s * 1e9));
    EXPECT_TRUE(events_->Write(e));
  }
  // The constructed trial of features_test (drilling force `drill_N` from 3 to 13 s), samples
  // 0…`until_s`, sequence numbers from `seq`; `skip` leaves out sequence numbers in [a, b).
  void Samples(const std::string& user, core::WireRole role, double until_s, double drill_N = 40,
               std::pair<int, int> skip = {0, 0}) {
    auto& w = StateWriter(user);
    for (int k = 0; k < static_cast<int>(until_s * 1000); ++k) {
      const uint64_t seq = ++seq_[user];
      if (static_cast<int>(seq) >= skip.first && static_cast<int>(seq) < skip.second) continue;
      EXPECT_TRUE(w.Write(ConstructedSample(user, role, k, seq, base_ns_, drill_N)));
    }
  }
  // Samples k in [from_k, to_k) with sequence numbers from `first_seq` (k = from_k).
  void SampleRange(const std::string& user, core::WireRole role, int from_k, int to_k,
                   uint64_t first_seq) {
    auto& w = StateWriter(user);
    for (int k = from_k; k < to_k; ++k) {
      EXPECT_TRUE(w.Write(ConstructedSample(user, role, k, first_seq + (k - from_k), base_ns_)));
    }
  }
  void SetEventSeq(uint64_t n) { event_seq_ = n; }
  // Sample times lie up to 15 s in the future: the next trial starts after them.
  void NewTrialBase() { base_ns_ += 20'000'000'000LL; }
  int64_t base() const { return base_ns_; }
  void SetBase(int64_t ns) { base_ns_ = ns; }
  std::optional<core::TrialResultMsg> Result(
      std::chrono::milliseconds wait = std::chrono::seconds(5)) {
    return results_->Pop(wait);
  }
  Logger& logger() { return *logger_; }

 private:
  static inline int domain_ = 0;
  std::string db_;
  std::unique_ptr<transport::Participant> part_;
  std::unique_ptr<Logger> logger_;
  std::unique_ptr<transport::Writer<core::TrialEventMsg>> events_;
  std::unique_ptr<transport::QueueReader<core::TrialResultMsg>> results_;
  std::map<std::string, std::unique_ptr<transport::Writer<core::HapticStateMsg>>> writers_;
  std::map<std::string, uint64_t> seq_;
  uint64_t event_seq_ = 0;
  int64_t base_ns_ = core::MonotonicNs();
};

QueryResult Trials(const std::string& db) {
  Store s(db, Store::Mode::kRead);
  return Query(s.db(),
               "SELECT user_name, trial, closed_by, flags, skill_level, missing_samples, "
               "T_cor, distance FROM trial ORDER BY id");
}

TEST(EvalLoggerApp, EvaluatesATrialFromTheStoredSamplesAndPublishesTheResult) {
  const std::string db = TempPath("one.db");
  Session s(db);
  s.Event("stud", 1, Kind::kTrialStart, 0.0);
  s.Samples("stud", core::WireRole::kStudent, 15.001);  // up to the stop's instant
  s.Event("stud", 1, Kind::kSimStart, 2.0);
  s.Event("stud", 1, Kind::kDrillStart, 3.0);
  s.Event("stud", 1, Kind::kSimStop, 15.0, 15000);
  const auto r = s.Result();
  ASSERT_TRUE(r);
  EXPECT_EQ(core::NameView(r->user_name), "stud");
  EXPECT_EQ(r->trial, 1u);
  EXPECT_NEAR(r->skill_level, 100.0 * 55.0 / 58.0, 1e-3);
  EXPECT_TRUE(r->success);
  EXPECT_NEAR(r->features[0], 520.0 / 13.0, 1e-3);  // F_w
  EXPECT_NEAR(r->features[5], 10.0, 1e-3);          // T_cor
  EXPECT_NEAR(r->features[6], 12.0, 1e-3);          // T_dr
  EXPECT_DOUBLE_EQ(r->t_sim_stop, 15.0);
  EXPECT_TRUE(std::isnan(r->distance));  // no trainer reference yet
  s.logger().Stop();
  const QueryResult t = Trials(db);
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(t.rows[0][2], "sim_stop");
  EXPECT_EQ(t.rows[0][3], "0");
}

// Samples 10000…15009 arrive after SIM_STOP was handled (sent before it, delivered after):
// the logger waits for them, so the stored result is the one its stored rows give.
TEST(EvalLoggerApp, WaitsForTheSamplesSentBeforeTheStopEventAndIsRecomputable) {
  const std::string db = TempPath("late.db");
  LoggerConfig c;
  c.completion_wait_ms = 10000;  // a loaded machine: the wait is not what is tested here
  Session s(db, c);
  s.Event("stud", 1, Kind::kTrialStart, 0.0);
  s.SampleRange("stud", core::WireRole::kStudent, 0, 10000, 1);
  s.Event("stud", 1, Kind::kSimStart, 2.0);
  s.Event("stud", 1, Kind::kDrillStart, 3.0);
  s.Event("stud", 1, Kind::kSimStop, 15.0, 15001);
  // The logger has closed the trial (SIM_STOP handled) before the rest is sent.
  for (int i = 0; i < 1000 && s.logger().TrialsClosed() == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(s.logger().TrialsClosed(), 1u);
  s.SampleRange("stud", core::WireRole::kStudent, 10000, 15010, 10001);
  const auto r = s.Result();
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->skill_level, 100.0 * 55.0 / 58.0, 1e-3);  // as if they had come in time
  EXPECT_NEAR(r->features[5], 10.0, 1e-3);                 // T_cor
  EXPECT_EQ(r->flags, 0u);
  s.logger().Stop();
  const nlohmann::json st = s.logger().StatsJson();
  // k = 10000 … 15000 lie in the window [start, start + 15 s]; they were stored after the close.
  EXPECT_EQ(st["completion"]["late_samples"].get<int>(), 5001);
  EXPECT_EQ(st["completion"]["incomplete_trials"].get<int>(), 0);
  RecomputeOptions o;
  o.db_path = db;
  const auto again = Recompute(o);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_TRUE(again[0].differences.empty()) << again[0].differences.front();
  EXPECT_DOUBLE_EQ(again[0].L, r->skill_level);
}

// Without the wait (0 ms) the result misses the late samples: flagged 1024, and recompute finds
// the stored result is not what the stored rows give (the test of the test).
TEST(EvalLoggerApp, TheWaitIsBoundedAndATrialEvaluatedWithoutItsSamplesIsFlagged) {
  const std::string db = TempPath("nowait.db");
  LoggerConfig c;
  c.completion_wait_ms = 0;
  Session s(db, c);
  s.Event("stud", 1, Kind::kTrialStart, 0.0);
  s.SampleRange("stud", core::WireRole::kStudent, 0, 10000, 1);
  s.Event("stud", 1, Kind::kSimStart, 2.0);
  s.Event("stud", 1, Kind::kSimStop, 15.0, 15001);
  const auto r = s.Result();
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->flags & core::kTrialFlagSamplesIncomplete);
  s.SampleRange("stud", core::WireRole::kStudent, 10000, 15010, 10001);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  s.logger().Stop();
  EXPECT_EQ(s.logger().StatsJson()["completion"]["incomplete_trials"].get<int>(), 1);
  RecomputeOptions o;
  o.db_path = db;
  const auto again = Recompute(o);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_FALSE(again[0].differences.empty());
  EXPECT_GT(again[0].L, again[0].L_stored);
}

// A trial whose collision comes at once (the tool was in the bone at the start) is flagged 512
// and not judged: TrialResult.success false, trial.skillful NULL; L is still computed.
TEST(EvalLoggerApp, ATrialThatStartsInContactIsFlaggedAndNotJudged) {
  const std::string db = TempPath("contact.db");
  Session s(db);
  s.Event("stud", 1, Kind::kTrialStart, 0.0);
  s.Samples("stud", core::WireRole::kStudent, 15.001);
  s.Event("stud", 1, Kind::kSimStart, 0.01);
  s.Event("stud", 1, Kind::kSimStop, 15.0);
  const auto r = s.Result();
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->flags & core::kTrialFlagStartedInContact);
  EXPECT_FALSE(r->success);
  EXPECT_GT(r->skill_level, 0.0);
  // The same through the samples: scene_state ≠ 0 from the first sample, no SIM_START.
  s.NewTrialBase();
  s.Event("stud", 2, Kind::kTrialStart, 0.0);
  auto& w = s.StateWriter("stud");
  for (int k = 0; k < 3001; ++k) {
    core::HapticStateMsg m = ConstructedSample("stud", core::WireRole::kStudent, k + 3000,
                                               15002 + k, s.base() - 3'000'000'000LL);
    EXPECT_TRUE(w.Write(m));
  }
  s.Event("stud", 2, Kind::kSimStop, 3.0, 18002);
  const auto r2 = s.Result();
  ASSERT_TRUE(r2);
  EXPECT_TRUE(r2->flags & core::kTrialFlagStartedInContact);
  EXPECT_DOUBLE_EQ(r2->t_sim_start, 0.0);
  s.logger().Stop();
  Store st(db, Store::Mode::kRead);
  const QueryResult q =
      Query(st.db(), "SELECT flags & 512, skillful IS NULL FROM trial ORDER BY id");
  ASSERT_EQ(q.rows.size(), 2u);
  for (const auto& row : q.rows) {
    EXPECT_EQ(row[0], "512");
    EXPECT_EQ(row[1], "1");
  }
}

// The trainer's own trials are stored and evaluated (they are the reference) but labelled
// (flag 2048) and not judged as a trainee's.
TEST(EvalLoggerApp, TheTrainersTrialsAreLabelledNotJudged) {
  const std::string db = TempPath("trainer_label.db");
  Session s(db);
  s.Event("trainer", 1, Kind::kTrialStart, 0.0);
  s.Samples("trainer", core::WireRole::kTrainer, 15.001);
  s.Event("trainer", 1, Kind::kSimStart, 2.0);
  s.Event("trainer", 1, Kind::kSimStop, 15.0);
  const auto r = s.Result();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->flags, core::kTrialFlagTrainer);
  EXPECT_FALSE(r->success);
  EXPECT_NEAR(r->skill_level, 100.0 * 55.0 / 58.0, 1e-3);
  s.logger().Stop();
  Store st(db, Store::Mode::kRead);
  const QueryResult q = Query(st.db(), "SELECT role, flags, skillful IS NULL FROM trial");
  ASSERT_EQ(q.rows.size(), 1u);
  EXPECT_EQ(q.rows[0][0], "1");
  EXPECT_EQ(q.rows[0][1], "2048");
  EXPECT_EQ(q.rows[0][2], "1");
}

TEST(EvalLoggerApp, TrainerTrialsAreTheReferenceOfTheStudentsDistance) {
  const std::string db = TempPath("ref.db");
  Session s(db);
  for (const auto& [user, role, force] : {std::tuple{"trainer", core::WireRole::kTrainer, 40.0},
                                          std::tuple{"stud", core::WireRole::kStudent, 30.0}}) {
    s.NewTrialBase();
    s.Event(user, 1, Kind::kTrialStart, 0.0);
    s.Samples(user, role, 15.0, force);
    s.Event(user, 1, Kind::kSimStart, 2.0);
    s.Event(user, 1, Kind::kSimStop, 15.0);
    ASSERT_TRUE(s.Result());
  }
  const QueryResult t = Trials(db);
  ASSERT_EQ(t.rows.size(), 2u);
  const double d = std::stod(t.rows[1][7]);
  EXPECT_GT(d, 0.0);
  // The student never had correct force: T_cor 0 vs 10 s is a normalised distance of 1 (weight
  // 0.2845) among the others.
  EXPECT_LT(d, 1.0);
}

TEST(EvalLoggerApp, MissingDuplicatedAndOutOfOrderEventsAreFlagged) {
  const std::string db = TempPath("events.db");
  Session s(db);
  s.Samples("stud", core::WireRole::kStudent, 15.0);
  // No TRIAL_START; SIM_START twice; DRILL_START after SIM_STOP's trial time but before it.
  s.Event("stud", 4, Kind::kSimStart, 2.0);
  s.Event("stud", 4, Kind::kSimStart, 2.5);
  s.Event("stud", 4, Kind::kDrillStart, 3.0);
  s.Event("stud", 4, Kind::kOvershoot, 14.0);
  s.Event("stud", 4, Kind::kSimStop, 15.0);
  s.Event("stud", 4, Kind::kTrialStop, 16.0);  // late: trial already closed
  const auto r = s.Result();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->skill_level, 0.0);  // overshoot
  s.logger().Stop();
  const QueryResult t = Trials(db);
  ASSERT_EQ(t.rows.size(), 1u);
  const uint32_t flags = std::stoul(t.rows[0][3]);
  EXPECT_TRUE(flags & kTrialMissingStart);
  EXPECT_TRUE(flags & kTrialDuplicateEvent);
  const auto j = s.logger().StatsJson();
  EXPECT_EQ(j["late_events"], 1);
  EXPECT_EQ(j["duplicate_events"], 1);
}

TEST(EvalLoggerApp, OvershootAfterSimStopCorrectsThePublishedResult) {
  const std::string db = TempPath("late_overshoot.db");
  Session s(db);
  s.Event("stud", 3, Kind::kTrialStart, 0.0);
  s.Samples("stud", core::WireRole::kStudent, 15.0);
  s.Event("stud", 3, Kind::kSimStart, 2.0);
  s.Event("stud", 3, Kind::kSimStop, 15.0);
  const auto first = s.Result();
  ASSERT_TRUE(first);
  EXPECT_GT(first->skill_level, 90.0);
  s.Event("stud", 3, Kind::kOvershoot, 15.4);  // kept drilling past the end point
  const auto second = s.Result();
  ASSERT_TRUE(second);
  EXPECT_EQ(second->trial, 3u);
  EXPECT_EQ(second->skill_level, 0.0);
  EXPECT_FALSE(second->success);
  s.Event("stud", 3, Kind::kOvershoot, 15.5);  // only once
  EXPECT_FALSE(s.Result());
  s.logger().Stop();
  const QueryResult t = Trials(db);
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(t.rows[0][2], "sim_stop+overshoot");
  EXPECT_EQ(t.rows[0][4], "0.0");
}

TEST(EvalLoggerApp, SameTrialNumberWithANewStartIsANewTrialAndAReplayIsIgnored) {
  const std::string db = TempPath("renumbered.db");
  Session s(db);
  const int64_t first = s.base();
  for (int run = 0; run < 2; ++run) {  // e.g. a restarted node counting from 1 again
    if (run == 1) s.NewTrialBase();
    s.Event("stud", 1, Kind::kTrialStart, 0.0);
    s.Samples("stud", core::WireRole::kStudent, 15.0);
    s.Event("stud", 1, Kind::kSimStart, 2.0);
    s.Event("stud", 1, Kind::kSimStop, 15.0);
    ASSERT_TRUE(s.Result()) << run;
  }
  s.SetBase(first);
  s.Event("stud", 1, Kind::kSimStop, 15.0);  // a replay of the first trial's event
  EXPECT_FALSE(s.Result());
  s.logger().Stop();
  EXPECT_EQ(Trials(db).rows.size(), 2u);
  EXPECT_EQ(s.logger().StatsJson()["late_events"], 1);
}

TEST(EvalLoggerApp, TrialWithoutSimStopIsClosedByTheTimeLimitAndFlagged) {
  const std::string db = TempPath("limit.db");
  LoggerConfig c;
  c.evaluation.time_limit_s = 16.0;
  c.time_limit_grace_s = 0.0;
  Session s(db, c);
  s.Event("stud", 2, Kind::kTrialStart, -1.0);  // started 1 s ago: expires within ~15 s...
  s.Samples("stud", core::WireRole::kStudent, 15.0);
  s.Event("stud", 2, Kind::kTimeLimit, 16.0);  // ...but the node's own limit event closes it
  const auto r = s.Result();
  ASSERT_TRUE(r);
  EXPECT_TRUE(std::isnan(r->t_sim_stop));
  s.logger().Stop();
  const QueryResult t = Trials(db);
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(t.rows[0][2], "time_limit");
  EXPECT_TRUE(std::stoul(t.rows[0][3]) & kTrialNoSimStop);
}

TEST(EvalLoggerApp, SequenceGapsAreCountedPerUserAndTrial) {
  const std::string db = TempPath("gaps.db");
  Session s(db);
  s.Event("stud", 1, Kind::kTrialStart, 0.0);
  s.Samples("stud", core::WireRole::kStudent, 15.0, 40, {5000, 5100});
  s.Event("stud", 1, Kind::kSimStart, 2.0);
  s.Event("stud", 1, Kind::kSimStop, 15.0);
  ASSERT_TRUE(s.Result());
  s.logger().Stop();
  const QueryResult t = Trials(db);
  EXPECT_EQ(t.rows[0][5], "100");
  EXPECT_TRUE(std::stoul(t.rows[0][3]) & kTrialSequenceGaps);
  const auto j = s.logger().StatsJson();
  EXPECT_EQ(j["users"]["stud"]["missing_samples"], 100);
  EXPECT_EQ(j["lost_samples"], 100);
}

TEST(EvalLoggerApp, NonFiniteSamplesAreStoredFlaggedAndNeverCrashAMetric) {
  const std::string db = TempPath("nan_app.db");
  Session s(db);
  s.Event("stud", 1, Kind::kTrialStart, 0.0);
  s.Samples("stud", core::WireRole::kStudent, 15.0);
  core::HapticStateMsg m;
  m.user_id = core::UserId("stud");
  m.user_name = core::MakeName("stud");
  m.incarnation = 5;
  m.sequence_number = 20000;
  m.send_time_ns = core::MonotonicNs();
  m.measured_force = {NAN, INFINITY, NAN};
  EXPECT_TRUE(s.StateWriter("stud").Write(m));
  s.Event("stud", 1, Kind::kSimStop, 15.0);
  const auto r = s.Result();
  ASSERT_TRUE(r);
  EXPECT_TRUE(std::isfinite(r->skill_level));
  s.logger().Stop();
  Store st(db, Store::Mode::kRead);
  EXPECT_EQ(Query(st.db(), "SELECT COUNT(*) FROM haptic_state WHERE flags&1").rows[0][0], "1");
}

TEST(EvalLoggerApp, ExportsCsvAndMatAndWritesTheReport) {
  const std::string db = TempPath("export.db");
  {
    Session s(db);
    for (uint32_t n = 1; n <= 2; ++n) {
      s.NewTrialBase();
      s.Event("stud", n, Kind::kTrialStart, 0.0);
      s.Samples("stud", core::WireRole::kStudent, 15.0, n == 1 ? 30 : 40);
      s.Event("stud", n, Kind::kSimStart, 2.0);
      s.Event("stud", n, Kind::kSimStop, 15.0);
      ASSERT_TRUE(s.Result());
    }
  }
  const std::string before = Bytes(db);
  ExportOptions eo;
  eo.db_path = db;
  eo.trial = 2;
  eo.out = TempPath("csv");
  EXPECT_EQ(Export(eo), 15000u);  // samples 0 … 14.999 s
  std::ifstream f(eo.out + "/haptic_state.csv");
  std::string header;
  std::getline(f, header);
  EXPECT_EQ(header.rfind("trial,trial_time,id,user_id,user_name", 0), 0u) << header;
  eo.format = "mat";
  eo.out = TempPath("trial2.mat");
  Export(eo);
  mat_t* mat = Mat_Open(eo.out.c_str(), MAT_ACC_RDONLY);
  ASSERT_NE(mat, nullptr);
  matvar_t* v = Mat_VarRead(mat, "haptic_state");
  ASSERT_NE(v, nullptr);
  matvar_t* fz = Mat_VarGetStructFieldByName(v, "fz", 0);
  ASSERT_NE(fz, nullptr);
  EXPECT_EQ(fz->dims[0], 15000u);
  EXPECT_DOUBLE_EQ(static_cast<const double*>(fz->data)[5000], 40.0);
  Mat_VarFree(v);
  Mat_Close(mat);
  eo.trial = 9;
  EXPECT_THROW(Export(eo), core::InputError);
  eo.trial = 2;
  eo.user = "nobody";
  try {
    Export(eo);
    ADD_FAILURE() << "exported a user the database does not hold";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--user 'nobody': no such user"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("(users: stud)"), std::string::npos) << e.what();
  }
  eo.user.clear();

  ReportOptions ro;
  ro.db_path = db;
  ro.out = TempPath("report");
  EXPECT_EQ(Report(ro), 2u);
  for (const char* file : {"report.md", "report.html", "trials.csv", "skill_level.svg",
                           "distance.svg", "force_last_trials.svg", "depth_last_trials.svg"}) {
    struct stat st;
    EXPECT_EQ(::stat((ro.out + "/" + file).c_str(), &st), 0) << file;
    EXPECT_GT(st.st_size, 100) << file;
  }
  {  // report.html: one row per trial, and every picture and file it links is beside it
    const std::string html = Bytes(ro.out + "/report.html");
    for (const char* trial :
         {"<tr><td class=\"text\">stud</td><td class=\"text\">student</td><td>1</td>",
          "<tr><td class=\"text\">stud</td><td class=\"text\">student</td><td>2</td>"}) {
      EXPECT_NE(html.find(trial), std::string::npos) << trial;
    }
    std::set<std::string> linked;
    const std::regex link("(?:src|href)=\"([^\"]+)\"");
    for (std::sregex_iterator i(html.begin(), html.end(), link), e; i != e; ++i) {
      linked.insert((*i)[1]);
    }
    for (const char* svg :
         {"skill_level.svg", "distance.svg", "force_last_trials.svg", "depth_last_trials.svg"}) {
      EXPECT_EQ(linked.count(svg), 1u) << svg;
    }
    for (const std::string& f : linked) {
      struct stat st;
      EXPECT_EQ(::stat((ro.out + "/" + f).c_str(), &st), 0) << "report.html links " << f;
    }
  }
  ro.model_states = 2;  // no trainer trial here: the file says so
  Report(ro);
  EXPECT_NE(Bytes(ro.out + "/model_distance.csv").find("no finished trainer trial"),
            std::string::npos);
  EXPECT_EQ(Bytes(db), before);  // export and report never write the database
}

// What a first logger had committed when it was killed: the events and samples of a trial
// up to `until_k` (ms), no trial row. Written through a Store of its own, as that logger did.
void WriteKilledRun(const std::string& db, int64_t base_ns, int until_k,
                    const std::vector<std::pair<Kind, double>>& events) {
  Store st(db, Store::Mode::kWrite);
  st.Begin();
  uint64_t seq = 0;
  for (const auto& [kind, t_s] : events) {
    Stamped<core::TrialEventMsg> e;
    e.msg.sequence_number = ++seq;
    e.msg.user_name = core::MakeName("stud");
    e.msg.trial = 7;
    e.msg.kind = kind;
    e.msg.trial_time = t_s;
    e.msg.send_time_ns = base_ns + static_cast<int64_t>(std::llround(t_s * 1e9));
    e.arrival_ns = e.msg.send_time_ns + 100'000;
    st.Insert(e, 0);
  }
  for (int k = 0; k < until_k; ++k) {
    Stamped<core::HapticStateMsg> m{
        ConstructedSample("stud", core::WireRole::kStudent, k, k + 1, base_ns), 0};
    m.arrival_ns = m.msg.send_time_ns + 100'000;
    st.Insert(m, 0);
  }
  st.Commit();
}

std::string Dump(const std::string& db, const std::string& sql) {
  Store st(db, Store::Mode::kRead);
  std::string out;
  for (const auto& row : Query(st.db(), sql).rows) {
    for (const auto& c : row) out += c + ",";
    out += "\n";
  }
  return out;
}

TEST(EvalLoggerRestart, TheDowntimeIsASequenceGapAndTheOpenTrialKeepsItsEvents) {
  const std::string db = TempPath("restart.db");
  const int64_t base = core::MonotonicNs();
  // The first logger stored trial 7 up to 6 s (seq 1…6000), OVERSHOOT included, and died.
  WriteKilledRun(db, base, 6000,
                 {{Kind::kTrialStart, 0.0},
                  {Kind::kSimStart, 2.0},
                  {Kind::kDrillStart, 3.0},
                  {Kind::kOvershoot, 5.5}});
  const std::string samples_before = Dump(db, "SELECT * FROM haptic_state ORDER BY id");
  const std::string events_before = Dump(db, "SELECT * FROM trial_event ORDER BY id");
  ASSERT_EQ(std::count(samples_before.begin(), samples_before.end(), '\n'), 6000);
  {
    // Restarted 1.2 s later: the node went on counting (seq 7201 is the sample at 7.2 s).
    Session s(db);
    s.SetBase(base);
    s.Event("stud", 7, Kind::kTrialStart, 0.0);  // a transient-local replay of a stored event
    s.SetEventSeq(10);
    s.SampleRange("stud", core::WireRole::kStudent, 7200, 16000, 7201);
    s.Event("stud", 7, Kind::kSimStop, 15.0);
    const auto r = s.Result();
    ASSERT_TRUE(r);
    EXPECT_EQ(r->trial, 7u);
    EXPECT_EQ(r->skill_level, 0.0);  // the OVERSHOOT received before the kill still counts
    EXPECT_FALSE(r->success);
    EXPECT_DOUBLE_EQ(r->t_sim_start, 2.0);
    EXPECT_DOUBLE_EQ(r->t_drill_start, 3.0);
    // T_dr from DRILL_START (3 s) to SIM_STOP (15 s), the lost 1.2 s included; T_w likewise.
    EXPECT_NEAR(r->features[6], 12.0, 1e-3);
    EXPECT_NEAR(r->features[4], 13.0, 1e-3);
    // T_cor: 3–6 s (the last sample covers 10 ms) and 7.2–13 s at 40 N; lost time is not correct.
    EXPECT_NEAR(r->features[5], 8.809, 1e-4);
    s.logger().Stop();
    const auto j = s.logger().StatsJson();
    EXPECT_EQ(j["users"]["stud"]["missing_samples"], 1200);
    EXPECT_EQ(j["lost_samples"], 1200);
    EXPECT_EQ(j["restored"]["open_trials"], 1);
    EXPECT_EQ(j["restored"]["events"], 4);
    EXPECT_EQ(j["restored"]["replayed_events"], 1);
    EXPECT_EQ(j["duplicate_events"], 0);
  }
  Store st(db, Store::Mode::kRead);
  const QueryResult gap =
      Query(st.db(), "SELECT user_name, incarnation, trial, after_seq, missing FROM sequence_gap");
  ASSERT_EQ(gap.rows.size(), 1u);
  EXPECT_EQ(gap.rows[0], (std::vector<std::string>{"stud", "5", "7", "6000", "1200"}));
  const QueryResult t = Query(st.db(),
                              "SELECT closed_by, flags, missing_samples, overshoot, T_dr, T_w, "
                              "T_simstart FROM trial");
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(t.rows[0][0], "sim_stop");
  const uint32_t flags = std::stoul(t.rows[0][1]);
  EXPECT_TRUE(flags & kTrialSequenceGaps);
  EXPECT_FALSE(flags & kTrialMissingStart);    // TRIAL_START was stored before the kill
  EXPECT_FALSE(flags & kTrialDuplicateEvent);  // its replay is not a duplicate
  EXPECT_EQ(t.rows[0][2], "1200");
  EXPECT_EQ(t.rows[0][3], "1");
  EXPECT_NEAR(std::stod(t.rows[0][4]), 12.0, 1e-3);
  // Nothing the first logger stored was lost or changed.
  EXPECT_EQ(Dump(db, "SELECT * FROM haptic_state WHERE id<=6000 ORDER BY id"), samples_before);
  EXPECT_EQ(Dump(db, "SELECT * FROM trial_event WHERE id<=4 ORDER BY id"), events_before);
  EXPECT_EQ(Query(st.db(), "SELECT COUNT(*) FROM haptic_state").rows[0][0],
            std::to_string(6000 + 8800));
  EXPECT_EQ(Query(st.db(), "PRAGMA integrity_check").rows[0][0], "ok");
}

TEST(EvalLoggerRestart, ATrialClosedButNotEvaluatedBeforeTheKillIsEvaluatedOnceOnRestart) {
  const std::string db = TempPath("restart_closed.db");
  const int64_t base = core::MonotonicNs();
  WriteKilledRun(db, base, 16000,
                 {{Kind::kTrialStart, 0.0}, {Kind::kSimStart, 2.0}, {Kind::kSimStop, 15.0}});
  {
    Session s(db);  // nothing is sent: the stored SIM_STOP closes the trial
    const auto r = s.Result();
    ASSERT_TRUE(r);
    EXPECT_EQ(r->trial, 7u);
    EXPECT_NEAR(r->skill_level, 100.0 * 55.0 / 58.0, 1e-3);
  }
  {
    Session s(db);  // a third start: already evaluated, nothing published again
    EXPECT_FALSE(s.Result(std::chrono::milliseconds(300)));
    s.logger().Stop();
    EXPECT_EQ(s.logger().StatsJson()["restored"]["open_trials"], 0);
  }
  const QueryResult t = Trials(db);
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(t.rows[0][2], "sim_stop");
  EXPECT_EQ(t.rows[0][3], "0");  // no flag: every event and sample was there
}

TEST(EvalLoggerRestart, ANodeRestartedDuringTheDowntimeIsANewIncarnationNotAGap) {
  const std::string db = TempPath("restart_incarnation.db");
  const int64_t base = core::MonotonicNs();
  WriteKilledRun(db, base, 1000, {});
  {
    Session s(db);
    core::HapticStateMsg m = ConstructedSample("stud", core::WireRole::kStudent, 2000, 1, base);
    m.incarnation = 6;  // counts from 1 again
    EXPECT_TRUE(s.StateWriter("stud").Write(m));
    m.sequence_number = 2;
    m.send_time_ns += 1'000'000;
    EXPECT_TRUE(s.StateWriter("stud").Write(m));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    s.logger().Stop();
    EXPECT_EQ(s.logger().StatsJson()["users"]["stud"]["missing_samples"], 0);
  }
  Store st(db, Store::Mode::kRead);
  EXPECT_EQ(Query(st.db(), "SELECT COUNT(*) FROM sequence_gap").rows[0][0], "0");
  EXPECT_EQ(Query(st.db(), "SELECT COUNT(*) FROM haptic_state WHERE flags&2").rows[0][0], "0");
}

}  // namespace
}  // namespace hvt::eval_logger
