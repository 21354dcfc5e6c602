// eval_logger as a real process, fed by eval_feed (another process) over loopback DDS:
//  * every vendor pair: every sample sent is stored (or counted as a sequence gap), every
//    trial is evaluated and its TrialResult reaches the publisher;
//  * kill -9 in the middle of a trial: the database opens cleanly, passes integrity_check,
//    and holds every sample up to the last commit (sequence continuity per user);
//  * bad input: an unwritable path, another schema version, a corrupt file: one line, exit 2,
//    nothing subscribed, the file's bytes unchanged.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <thread>

#include "hvt/core/clock.hpp"
#include "hvt/proc/process.hpp"
#include "hvt/transport/typed.hpp"

namespace {

using namespace hvt;

std::string Tmp(const std::string& leaf) {
  static const std::string dir = [] {
    char t[] = "/tmp/hvt_eval_logger_process_test.XXXXXX";
    return std::string(mkdtemp(t));
  }();
  return dir + "/" + leaf;
}

std::string Bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

int Domain() {
  static int next = 0;
  return 150 + (getpid() + next++) % 40;
}

// One text cell of a query (opens the database read-write so that a WAL left by a killed
// process is recovered, as any later reader would).
std::string Scalar(const std::string& db, const std::string& sql) {
  sqlite3* h = nullptr;
  EXPECT_EQ(sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  std::string out = "<error>";
  if (sqlite3_prepare_v2(h, sql.c_str(), -1, &st, nullptr) == SQLITE_OK &&
      sqlite3_step(st) == SQLITE_ROW) {
    const unsigned char* t = sqlite3_column_text(st, 0);
    out = t ? reinterpret_cast<const char*>(t) : "";
  }
  sqlite3_finalize(st);
  sqlite3_close(h);
  return out;
}

int64_t Int(const std::string& db, const std::string& sql) { return std::stoll(Scalar(db, sql)); }

struct Pair {
  const char* logger;
  const char* feed;
};
void PrintTo(const Pair& p, std::ostream* os) { *os << p.logger << "_" << p.feed; }

class EvalLoggerVendors : public ::testing::TestWithParam<Pair> {};

TEST_P(EvalLoggerVendors, StoresEverySampleAndPublishesEveryTrialResult) {
  const int domain = Domain();
  const std::string tag = std::string(GetParam().logger) + "_" + GetParam().feed;
  const std::string db = Tmp(tag + ".db");
  proc::Child logger = proc::Spawn(
      {HVT_EVAL_LOGGER, "run", "--db", db, "--dds", GetParam().logger, "--domain",
       std::to_string(domain), "--time-limit", "3", "--stats-json", Tmp(tag + "_stats.json")},
      Tmp(tag + "_logger.log"));
  proc::Child feed =
      proc::Spawn({HVT_EVAL_FEED, "--dds", GetParam().feed, "--domain", std::to_string(domain),
                   "--users", "stud:student,trainer:trainer", "--seconds", "6", "--trial-seconds",
                   "2", "--contacts", "--nan-every", "997", "--out", Tmp(tag + "_sent.json")},
                  Tmp(tag + "_feed.log"));
  ASSERT_EQ(proc::WaitFor(feed, 90), 0) << proc::ReadFile(Tmp(tag + "_feed.log"));
  usleep(300'000);  // the last events' batch (≤ 100 ms) before the logger is stopped
  kill(logger.pid, SIGTERM);
  ASSERT_EQ(proc::WaitFor(logger, 30), 0) << proc::ReadFile(Tmp(tag + "_logger.log"));
  const auto sent = nlohmann::json::parse(proc::ReadFile(Tmp(tag + "_sent.json")));
  const auto stats = nlohmann::json::parse(proc::ReadFile(Tmp(tag + "_stats.json")));
  EXPECT_EQ(Scalar(db, "PRAGMA integrity_check"), "ok");
  for (const char* user : {"stud", "trainer"}) {
    const int64_t n = sent["users"][user]["sent"];
    const std::string w = std::string(" WHERE user_name='") + user + "'";
    const int64_t stored = Int(db, "SELECT COUNT(*) FROM haptic_state" + w);
    const int64_t gaps = Int(db, "SELECT COALESCE(SUM(missing),0) FROM sequence_gap" + w);
    const int64_t first = Int(db, "SELECT MIN(seq) FROM haptic_state" + w);
    const int64_t last = Int(db, "SELECT MAX(seq) FROM haptic_state" + w);
    // Every sample between the first and the last one received is stored or counted lost.
    EXPECT_EQ(stored + gaps, last - first + 1) << user;
    // Loopback best effort: (almost) nothing is lost once matched; the figure is the bench's
    // to report. Samples before the first received one are discovery, not the logger.
    EXPECT_LT(first, 1000) << user;
    EXPECT_GE(stored, (n - first + 1) * 98 / 100) << user;
    EXPECT_EQ(Int(db, "SELECT COUNT(*) FROM haptic_state" + w + " AND flags&1"),
              Int(db, "SELECT COUNT(*) FROM haptic_state" + w + " AND fz IS NULL"));
  }
  EXPECT_GE(Int(db, "SELECT COUNT(*) FROM haptic_state WHERE flags&1"), 1);  // --nan-every
  EXPECT_GE(Int(db, "SELECT COUNT(*) FROM contact"),
            sent["contacts_sent"].get<int64_t>() * 98 / 100);
  EXPECT_EQ(Int(db, "SELECT COUNT(*) FROM trial_event"), sent["events_sent"].get<int64_t>());
  // Three trials of two users, each evaluated once and answered with a TrialResult.
  EXPECT_EQ(Int(db, "SELECT COUNT(*) FROM trial"), 6);
  EXPECT_EQ(Int(db, "SELECT COUNT(*) FROM trial WHERE closed_by='sim_stop'"), 6);
  EXPECT_EQ(sent["results"].get<int>(), 6);
  EXPECT_EQ(stats["results_published"].get<int>(), 6);
  // The trainer drills at 40 N throughout (in the band), the student at 50 N half the time.
  // L itself depends on the feed's timing: a publisher stall > 10 ms on a loaded machine is
  // time no sample stands for (README "Metrics"), so L ≥ 90 % is not asserted (87.7 % seen
  // once in six runs, recomputed equal from the stored rows); the ordering is.
  EXPECT_NEAR(std::stod(Scalar(db, "SELECT MIN(F_dr) FROM trial WHERE user_name='trainer'")), 40.0,
              1e-6);
  EXPECT_NEAR(std::stod(Scalar(db, "SELECT MAX(F_dr) FROM trial WHERE user_name='trainer'")), 40.0,
              1e-6);
  EXPECT_EQ(Int(db,
                "SELECT COUNT(*) FROM trial s JOIN trial t ON s.trial=t.trial AND "
                "s.user_name='stud' AND t.user_name='trainer' WHERE s.skill_level + 10 < "
                "t.skill_level"),
            3);
  EXPECT_LT(std::stod(Scalar(db, "SELECT MAX(skill_level) FROM trial WHERE user_name='stud'")),
            90.0);
  // The trainer's rows are stored and labelled as the trainer's (flag 2048), not judged (skillful
  // NULL); the student's are judged; none started in contact (SIM_START at 0.1 T).
  EXPECT_EQ(Int(db,
                "SELECT COUNT(*) FROM trial WHERE user_name='trainer' AND role=1 AND "
                "flags&2048 AND skillful IS NULL"),
            3);
  EXPECT_EQ(Int(db,
                "SELECT COUNT(*) FROM trial WHERE user_name='stud' AND flags&2048=0 AND "
                "skillful=0"),
            3);
  EXPECT_EQ(Int(db, "SELECT COUNT(*) FROM trial WHERE flags&(512|1024)"), 0);
  // The trainer's trials are the reference of the student's D_ts.
  EXPECT_GT(std::stod(Scalar(db,
                             "SELECT MIN(distance) FROM trial WHERE user_name='stud' AND "
                             "trial>1")),
            0.0);
}

// A session of 4 trials of two users in which every SIM_STOP overtakes the samples of its last
// 30 ticks (the feed holds them back until 80 ticks after the stop, as a loaded network does):
// the logger waits for them, so every stored result is what the stored rows give, recomputed
// by `eval_logger recompute` with hvt::evaluation. Trial 4 starts in contact: flag 512.
class EvalLoggerRecompute : public ::testing::TestWithParam<const char*> {};

TEST_P(EvalLoggerRecompute, EveryStoredResultIsWhatTheStoredRowsGive) {
  const int domain = Domain();
  const std::string tag = std::string("recompute_") + GetParam();
  const std::string db = Tmp(tag + ".db");
  proc::Child logger = proc::Spawn(
      {HVT_EVAL_LOGGER, "run", "--db", db, "--dds", GetParam(), "--domain", std::to_string(domain),
       "--time-limit", "3", "--stats-json", Tmp(tag + "_stats.json"), "--quiet"},
      Tmp(tag + "_logger.log"));
  proc::Child feed =
      proc::Spawn({HVT_EVAL_FEED, "--dds", GetParam(), "--domain", std::to_string(domain),
                   "--users", "stud:student,trainer:trainer", "--seconds", "6", "--trial-seconds",
                   "1.5", "--hold-before-stop", "30", "--hold-after-stop", "80",
                   "--in-contact-from-trial", "4", "--out", Tmp(tag + "_sent.json")},
                  Tmp(tag + "_feed.log"));
  ASSERT_EQ(proc::WaitFor(feed, 90), 0) << proc::ReadFile(Tmp(tag + "_feed.log"));
  usleep(300'000);
  kill(logger.pid, SIGTERM);
  ASSERT_EQ(proc::WaitFor(logger, 30), 0) << proc::ReadFile(Tmp(tag + "_logger.log"));
  const auto sent = nlohmann::json::parse(proc::ReadFile(Tmp(tag + "_sent.json")));
  const auto stats = nlohmann::json::parse(proc::ReadFile(Tmp(tag + "_stats.json")));
  ASSERT_EQ(sent["trials"].get<int>(), 4);
  EXPECT_GE(sent["held_samples"].get<int>(), 4 * 2 * 110);
  ASSERT_EQ(Int(db, "SELECT COUNT(*) FROM trial WHERE closed_by='sim_stop'"), 8);
  // The held samples inside the trials' windows (≈ 30 per trial and user) came after the stop
  // and were waited for; none was evaluated without them.
  EXPECT_GE(stats["completion"]["late_samples"].get<int>(), 8 * 25);
  EXPECT_EQ(stats["completion"]["incomplete_trials"].get<int>(), 0);
  EXPECT_EQ(Int(db, "SELECT COUNT(*) FROM trial WHERE flags&1024"), 0);
  EXPECT_EQ(Int(db, "SELECT COUNT(*) FROM trial WHERE flags&512"), 2);
  EXPECT_EQ(Int(db, "SELECT COUNT(*) FROM trial WHERE flags&512 AND trial=4"), 2);
  const std::string out = Tmp(tag + "_recompute.txt");
  proc::Child rc =
      proc::Spawn({HVT_EVAL_LOGGER, "recompute", "--db", db, "--time-limit", "3"}, out);
  EXPECT_EQ(proc::WaitFor(rc, 60), 0) << proc::ReadFile(out);
  EXPECT_NE(proc::ReadFile(out).find("recomputed 8 trials from the stored rows: 8 equal, 0 differ"),
            std::string::npos)
      << proc::ReadFile(out);
}

INSTANTIATE_TEST_SUITE_P(Vendors, EvalLoggerRecompute, ::testing::ValuesIn([] {
                           std::vector<const char*> v;
                           for (transport::Vendor a : transport::AvailableVendors()) {
                             if (a != transport::Vendor::kInProcess) {
                               v.push_back(transport::VendorName(a));
                             }
                           }
                           return v;
                         }()),
                         [](const auto& info) { return std::string(info.param); });

// Every ordered pair of the DDS vendors in this build (logger, publisher).
std::vector<Pair> VendorPairs() {
  std::vector<Pair> p;
  for (transport::Vendor a : transport::AvailableVendors()) {
    for (transport::Vendor b : transport::AvailableVendors()) {
      if (a == transport::Vendor::kInProcess || b == transport::Vendor::kInProcess) continue;
      p.push_back({transport::VendorName(a), transport::VendorName(b)});
    }
  }
  return p;
}

INSTANTIATE_TEST_SUITE_P(Matrix, EvalLoggerVendors, ::testing::ValuesIn(VendorPairs()),
                         [](const auto& info) {
                           return std::string(info.param.logger) + "_" + info.param.feed;
                         });

TEST(EvalLoggerKill, KillNineMidTrialLosesAtMostTheLastBatch) {
  const int domain = Domain();
  const std::string db = Tmp("kill.db");
  proc::Child logger = proc::Spawn(
      {HVT_EVAL_LOGGER, "run", "--db", db, "--domain", std::to_string(domain), "--batch-ms", "50"},
      Tmp("kill_logger.log"));
  proc::Child feed =
      proc::Spawn({HVT_EVAL_FEED, "--domain", std::to_string(domain), "--users",
                   "stud:student,trainer:trainer", "--seconds", "120", "--trial-seconds", "10",
                   "--contacts", "--result-wait", "0", "--out", Tmp("kill_sent.json")},
                  Tmp("kill_feed.log"));
  // Wait until more than 1000 samples of each user are committed (about 1 s of a trial; trials
  // last 10 s), then kill: the count, not a wall-clock interval, decides when.
  auto committed = [&](const char* user) {
    const std::string n =
        Scalar(db, std::string("SELECT COUNT(*) FROM haptic_state WHERE user_name='") + user + "'");
    return n == "<error>" || n.empty() ? int64_t{0} : std::stoll(n);
  };
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (access(db.c_str(), F_OK) == 0 && committed("stud") > 1000 && committed("trainer") > 1000) {
      break;
    }
  }
  const int64_t kill_ns = core::MonotonicNs();
  ASSERT_EQ(kill(logger.pid, SIGKILL), 0);
  EXPECT_EQ(proc::WaitFor(logger, 10), 128 + SIGKILL);
  kill(feed.pid, SIGTERM);
  proc::WaitFor(feed, 30);

  // Opens cleanly and is intact.
  EXPECT_EQ(Scalar(db, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(Scalar(db, "PRAGMA user_version"), "2");  // eval_logger's kSchemaVersion
  for (const char* user : {"stud", "trainer"}) {
    const std::string w = std::string(" WHERE user_name='") + user + "'";
    const int64_t stored = Int(db, "SELECT COUNT(*) FROM haptic_state" + w);
    const int64_t gaps = Int(db, "SELECT COALESCE(SUM(missing),0) FROM sequence_gap" + w);
    const int64_t first = Int(db, "SELECT MIN(seq) FROM haptic_state" + w);
    const int64_t last = Int(db, "SELECT MAX(seq) FROM haptic_state" + w);
    ASSERT_GT(stored, 1000) << user;
    // Every sample up to the last committed one is there (or was never received and counted).
    EXPECT_EQ(stored + gaps, last - first + 1) << user;
    EXPECT_LE(gaps, stored / 100) << user;
    // The last commit is at most one batch (50 ms) plus scheduling before the kill. A loose
    // bound: a loaded 2-core machine may delay the writer thread; the figure is printed.
    const int64_t last_arrival = Int(db, "SELECT MAX(arrival_ns) FROM haptic_state" + w);
    const double lag_ms = (kill_ns - last_arrival) * 1e-6;
    std::printf("%s: last committed sample %.1f ms before the kill\n", user, lag_ms);
    EXPECT_LT(lag_ms, 1000.0) << user;
  }
  // A new logger appends to the recovered database.
  proc::Child again = proc::Spawn({HVT_EVAL_LOGGER, "run", "--db", db, "--domain",
                                   std::to_string(domain), "--duration", "0.5", "--quiet"},
                                  Tmp("kill_again.log"));
  EXPECT_EQ(proc::WaitFor(again, 30), 0) << proc::ReadFile(Tmp("kill_again.log"));
}

// kill -9 mid-trial and a restart on the same file (one vendor for both processes): the
// restarted logger reads back each user's last stored sequence number and the open trial's
// stored events. The downtime is a sequence_gap row per user, the trial is flagged and counts
// the lost samples, TRIAL_START and the OVERSHOOT sent before the kill are still applied, and
// T_dr spans the gap (DRILL_START to SIM_STOP, the events' timestamps).
class EvalLoggerRestart : public ::testing::TestWithParam<const char*> {};

TEST_P(EvalLoggerRestart, KillNineAndRestartReportsTheMissedSamplesAndKeepsTheOpenTrial) {
  const std::string dds = GetParam();
  const std::string domain = std::to_string(Domain());
  const std::string tag = "restart_" + dds;
  const std::string db = Tmp(tag + ".db");
  proc::Child first = proc::Spawn({HVT_EVAL_LOGGER, "run", "--db", db, "--dds", dds, "--domain",
                                   domain, "--batch-ms", "50", "--quiet"},
                                  Tmp(tag + "_logger1.log"));
  // Trials of 10 s: SIM_START 1 s, DRILL_START 2 s, OVERSHOOT 3 s, SIM_STOP 8.5 s. The 2 × 40
  // layer events after the OVERSHOOT push the trial's first events out of the writer's
  // transient-local history (keep-last 64): the restarted logger cannot have them replayed
  // and must read them back from the file.
  proc::Child feed = proc::Spawn(
      {HVT_EVAL_FEED, "--dds", dds, "--domain", domain, "--users", "stud:student,trainer:trainer",
       "--seconds", "20", "--trial-seconds", "10", "--overshoot-at", "0.3", "--layer-events", "40",
       "--result-wait", "10", "--out", Tmp(tag + "_sent.json")},
      Tmp(tag + "_feed.log"));
  // Kill once both users' OVERSHOOT of trial 1 is committed (mid-drilling).
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  bool overshoot_stored = false;
  while (!overshoot_stored && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    overshoot_stored =
        access(db.c_str(), F_OK) == 0 &&
        Scalar(db, "SELECT COUNT(*) FROM trial_event WHERE kind=5 AND trial=1") == "2";
  }
  ASSERT_TRUE(overshoot_stored) << proc::ReadFile(Tmp(tag + "_feed.log"));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // Every layer event of trial 1 was sent (stored, even) before the kill.
  const auto layers_stored = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (Scalar(db, "SELECT COUNT(*) FROM trial_event WHERE kind=8 AND trial=1") != "80" &&
         std::chrono::steady_clock::now() < layers_stored) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(Scalar(db, "SELECT COUNT(*) FROM trial_event WHERE kind=8 AND trial=1"), "80");
  const int64_t kill_ns = core::MonotonicNs();
  ASSERT_EQ(kill(first.pid, SIGKILL), 0);
  EXPECT_EQ(proc::WaitFor(first, 10), 128 + SIGKILL);
  EXPECT_EQ(Int(db, "SELECT COUNT(*) FROM trial"), 0);  // trial 1 was open
  const int64_t stored_before = Int(db, "SELECT COUNT(*) FROM haptic_state");
  const int64_t max_id_before = Int(db, "SELECT MAX(id) FROM haptic_state");
  const std::string sum_before =
      Scalar(db, "SELECT SUM(seq), SUM(send_ns % 1000003), TOTAL(fz) FROM haptic_state");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const int64_t restart_ns = core::MonotonicNs();
  proc::Child second =
      proc::Spawn({HVT_EVAL_LOGGER, "run", "--db", db, "--dds", dds, "--domain", domain,
                   "--batch-ms", "50", "--quiet", "--stats-json", Tmp(tag + "_stats.json")},
                  Tmp(tag + "_logger2.log"));
  ASSERT_EQ(proc::WaitFor(feed, 120), 0) << proc::ReadFile(Tmp(tag + "_feed.log"));
  usleep(300'000);
  kill(second.pid, SIGTERM);
  ASSERT_EQ(proc::WaitFor(second, 30), 0) << proc::ReadFile(Tmp(tag + "_logger2.log"));
  const auto stats = nlohmann::json::parse(proc::ReadFile(Tmp(tag + "_stats.json")));

  EXPECT_EQ(Scalar(db, "PRAGMA integrity_check"), "ok");
  // What the first logger stored is still there, unchanged.
  EXPECT_EQ(Int(db, "SELECT COUNT(*) FROM haptic_state WHERE id<=" + std::to_string(max_id_before)),
            stored_before);
  EXPECT_EQ(Scalar(db,
                   "SELECT SUM(seq), SUM(send_ns % 1000003), TOTAL(fz) FROM haptic_state WHERE "
                   "id<=" +
                       std::to_string(max_id_before)),
            sum_before);
  EXPECT_EQ(stats["restored"]["open_trials"], 2);
  for (const char* user : {"stud", "trainer"}) {
    SCOPED_TRACE(user);
    const std::string u = std::string("user_name='") + user + "'";
    const int64_t stored = Int(db, "SELECT COUNT(*) FROM haptic_state WHERE " + u);
    const int64_t lost = Int(db, "SELECT COALESCE(SUM(missing),0) FROM sequence_gap WHERE " + u);
    const int64_t first_seq = Int(db, "SELECT MIN(seq) FROM haptic_state WHERE " + u);
    const int64_t last_seq = Int(db, "SELECT MAX(seq) FROM haptic_state WHERE " + u);
    // Every sample from the first to the last one received is stored or reported lost.
    EXPECT_EQ(stored + lost, last_seq - first_seq + 1);
    // The downtime is one sequence_gap row: the sample before it was stored by the first
    // logger (sent before the kill), the sample after it was sent after the restart.
    const std::string gap = "FROM sequence_gap WHERE " + u + " AND send_ns > " +
                            std::to_string(restart_ns) + " ORDER BY missing DESC LIMIT 1";
    ASSERT_GE(Int(db, "SELECT COUNT(*) FROM sequence_gap WHERE " + u + " AND send_ns > " +
                          std::to_string(restart_ns)),
              1)
        << "no sequence_gap row for the downtime";
    const int64_t after_seq = Int(db, "SELECT after_seq " + gap);
    const int64_t missing = Int(db, "SELECT missing " + gap);
    const int64_t gap_send_ns = Int(db, "SELECT send_ns " + gap);
    const std::string before =
        "FROM haptic_state WHERE " + u + " AND seq=" + std::to_string(after_seq);
    EXPECT_LT(Int(db, "SELECT send_ns " + before), kill_ns);
    EXPECT_LE(Int(db, "SELECT id " + before), max_id_before);
    EXPECT_EQ(Int(db, "SELECT MIN(seq) FROM haptic_state WHERE " + u + " AND seq>" +
                          std::to_string(after_seq)),
              after_seq + missing + 1);
    EXPECT_EQ(Int(db, "SELECT trial " + gap), 1);  // the trial open at the restart
    std::printf("%s %s: restart gap of %lld samples (%.3f s of send time), %lld lost in all\n",
                dds.c_str(), user, static_cast<long long>(missing),
                (gap_send_ns - Int(db, "SELECT send_ns " + before)) * 1e-9,
                static_cast<long long>(lost));
    EXPECT_EQ(stats["users"][user]["missing_samples"].get<int64_t>(),
              Int(db, "SELECT COALESCE(SUM(missing),0) FROM sequence_gap WHERE " + u +
                          " AND arrival_ns > " + std::to_string(restart_ns)));
    // Trial 1: evaluated once, closed by its SIM_STOP, flagged and counting the lost samples.
    const std::string t = "FROM trial WHERE " + u + " AND trial=1";
    ASSERT_EQ(Int(db, "SELECT COUNT(*) " + t), 1);
    EXPECT_EQ(Scalar(db, "SELECT closed_by " + t), "sim_stop");
    const int64_t flags = Int(db, "SELECT flags " + t);
    EXPECT_TRUE(flags & 128) << flags;  // samples lost
    EXPECT_FALSE(flags & 2) << flags;   // TRIAL_START seen (stored before the kill)
    EXPECT_FALSE(flags & 4) << flags;   // transient-local replays are not duplicates
    EXPECT_GE(Int(db, "SELECT missing_samples " + t), missing);
    EXPECT_EQ(Int(db, "SELECT overshoot " + t), 1);  // the OVERSHOOT received before the kill
    EXPECT_EQ(std::stod(Scalar(db, "SELECT skill_level " + t)), 0.0);
    EXPECT_LT(
        Int(db, "SELECT MIN(arrival_ns) FROM trial_event WHERE " + u + " AND trial=1 AND kind=5"),
        kill_ns);
    // T_dr spans the gap: the publisher drills from its DRILL_START tick to its SIM_STOP tick
    // (same clock as the samples), so T_dr = T_simstop − T_drillstart less only the time of
    // publisher stalls between consecutive samples (no sample lost) beyond the 10 ms a sample
    // may stand for. Those stalls are computed from the stored rows; a lost interval (a
    // sequence gap, the restart's included) is not subtracted: it counts as drilling.
    const double t_dr = std::stod(Scalar(db, "SELECT T_dr " + t));
    const double span = std::stod(Scalar(db, "SELECT T_simstop - T_drillstart " + t));
    const std::string ev = "FROM trial_event WHERE " + u + " AND trial=1 AND kind=";
    const int64_t drill_ns = Int(db, "SELECT MIN(send_ns) " + ev + "2");
    const int64_t stop_ns = Int(db, "SELECT MIN(send_ns) " + ev + "3");
    const double stalls = std::stod(
        Scalar(db,
               "SELECT TOTAL(MAX(0, d - 10000000)) * 1e-9 FROM (SELECT send_ns - "
               "LAG(send_ns) OVER w AS d, seq - LAG(seq) OVER w AS ds FROM "
               "haptic_state WHERE " +
                   u + " AND send_ns BETWEEN " + std::to_string(drill_ns) + " AND " +
                   std::to_string(stop_ns) + " WINDOW w AS (ORDER BY send_ns)) WHERE ds=1"));
    std::printf(
        "%s %s: T_dr %.4f s, T_simstop - T_drillstart %.4f s, publisher stalls %.4f s, "
        "T_w %s s\n",
        dds.c_str(), user, t_dr, span, stalls, Scalar(db, "SELECT T_w " + t).c_str());
    EXPECT_LE(t_dr, span + 0.002);
    EXPECT_NEAR(t_dr, span - stalls, 0.02);  // the gap alone is > 1 s
    // The trial that ran wholly after the restart is evaluated as usual.
    EXPECT_EQ(Scalar(db, "SELECT closed_by FROM trial WHERE " + u + " AND trial=2"), "sim_stop");
  }
}

std::vector<const char*> Vendors() {
  std::vector<const char*> v;
  for (transport::Vendor a : transport::AvailableVendors()) {
    if (a != transport::Vendor::kInProcess) v.push_back(transport::VendorName(a));
  }
  return v;
}

INSTANTIATE_TEST_SUITE_P(Vendors, EvalLoggerRestart, ::testing::ValuesIn(Vendors()),
                         [](const auto& info) { return std::string(info.param); });

#if defined(HVT_HAPTIC_NODE) && defined(HVT_VR_SERVER)
// The real publishers: vr_server and a drilling haptic_node (scripted 42 N operator) feed the
// logger; the node's TrialEvents (collision, drill start, end point …) delimit the trial.
TEST(EvalLoggerHapticNode, DrillingTrialOfARealHapticNodeIsRecordedAndEvaluated) {
  const std::string domain = std::to_string(Domain());
  const std::string db = Tmp("haptic_node.db");
  proc::Child logger = proc::Spawn(
      {HVT_EVAL_LOGGER, "run", "--db", db, "--domain", domain, "--quiet"}, Tmp("hn_logger.log"));
  proc::Child server = proc::Spawn(
      {HVT_VR_SERVER, "--domain", domain, "--duration", "0", "--quiet"}, Tmp("hn_vr.log"));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  proc::Child node =
      proc::Spawn({HVT_HAPTIC_NODE, "--user", "student", "--role", "student", "--peer", "trainer",
                   "--domain", domain, "--scene", "drilling", "--operator",
                   "force:force=42,ramp=1,start=1.5", "--duration", "9", "--quiet"},
                  Tmp("hn_node.log"));
  ASSERT_EQ(proc::WaitFor(node, 60), 0) << proc::ReadFile(Tmp("hn_node.log"));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(server.pid, SIGTERM);
  kill(logger.pid, SIGTERM);
  EXPECT_EQ(proc::WaitFor(server, 20), 0);
  ASSERT_EQ(proc::WaitFor(logger, 20), 0) << proc::ReadFile(Tmp("hn_logger.log"));
  EXPECT_GE(Int(db, "SELECT COUNT(*) FROM haptic_state WHERE user_name='student'"), 8000);
  EXPECT_GE(Int(db, "SELECT COUNT(*) FROM contact"), 4000);
  EXPECT_GE(Int(db, "SELECT COUNT(*) FROM trial_event WHERE kind=1"), 1);  // SIM_START
  ASSERT_GE(Int(db, "SELECT COUNT(*) FROM trial WHERE user_name='student'"), 1);
  // Collision ≈ 2 cm ahead of the start; drilling at ≈ 42 N and Λ·f² ≈ 1.0 cm/s (eq. 2.23).
  const double t_sim = std::stod(Scalar(db, "SELECT T_simstart FROM trial LIMIT 1"));
  EXPECT_GT(t_sim, 1.0);
  EXPECT_LT(t_sim, 4.0);
  const double f_dr = std::stod(Scalar(db, "SELECT F_dr FROM trial LIMIT 1"));
  EXPECT_GT(f_dr, 37.0);
  EXPECT_LT(f_dr, 46.0);
  const double v_dr = std::stod(Scalar(db, "SELECT v_dr FROM trial LIMIT 1"));
  EXPECT_NEAR(v_dr, 5.67e-6 * f_dr * f_dr, 0.003);
  EXPECT_GT(std::stod(Scalar(db, "SELECT T_cor FROM trial LIMIT 1")), 2.0);
}
#endif

struct Bad {
  const char* name;
  std::vector<std::string> args;
  const char* mention;
};
void PrintTo(const Bad& b, std::ostream* os) { *os << b.name; }

// Runs eval_logger with `args` while a probe participant on the same domain watches for any
// reader of the TrialEvent topic: a refused start must not have subscribed.
int RunWatching(std::vector<std::string> args, const std::string& log, bool* subscribed) {
  const int domain = Domain();
  args.push_back("--domain");
  args.push_back(std::to_string(domain));
  transport::TransportConfig tc;
  tc.vendor = transport::Vendor::kCycloneDds;
  tc.domain_id = domain;
  auto part = transport::CreateParticipant(tc);
  transport::Writer<core::TrialEventMsg> probe(*part, transport::kTrialEventTopic);
  proc::Child c = proc::Spawn(args, log);
  *subscribed = false;
  int status = -1;
  for (int i = 0; i < 300; ++i) {
    if (probe.MatchedReaders() > 0) *subscribed = true;
    int st = 0;
    const pid_t r = waitpid(c.pid, &st, WNOHANG);
    if (r == c.pid) {
      status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (status == -1) status = proc::WaitFor(c, 5);
  return status;
}

class EvalLoggerBadDatabase : public ::testing::TestWithParam<Bad> {};

TEST_P(EvalLoggerBadDatabase, OneLineExit2NothingSubscribedFileUntouched) {
  const Bad& b = GetParam();
  std::vector<std::string> args = {HVT_EVAL_LOGGER, "run"};
  args.insert(args.end(), b.args.begin(), b.args.end());
  const std::string path = b.args.size() > 1 ? b.args[1] : "";
  const std::string before = Bytes(path);
  bool subscribed = true;
  const std::string log = Tmp(std::string(b.name) + ".log");
  EXPECT_EQ(RunWatching(args, log, &subscribed), 2);
  EXPECT_FALSE(subscribed);
  const std::string out = proc::ReadFile(log);
  EXPECT_NE(out.find(b.mention), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_EQ(Bytes(path), before);
  EXPECT_NE(access((path + "-wal").c_str(), F_OK), 0);  // not even a WAL file beside it
}

std::string MakeOtherVersion() {
  const std::string p = Tmp("other_version.db");
  sqlite3* h = nullptr;
  sqlite3_open(p.c_str(), &h);
  sqlite3_exec(h,
               "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT); INSERT INTO meta "
               "VALUES('schema','hvt.eval_logger'); PRAGMA user_version=99;",
               nullptr, nullptr, nullptr);
  sqlite3_close(h);
  return p;
}
std::string MakeCorrupt() {
  const std::string p = Tmp("corrupt.db");
  sqlite3* h = nullptr;
  sqlite3_open(p.c_str(), &h);
  sqlite3_exec(h,
               "CREATE TABLE t(x); WITH RECURSIVE c(i) AS (SELECT 1 UNION ALL SELECT i+1 FROM "
               "c WHERE i<20000) INSERT INTO t SELECT randomblob(50) FROM c;",
               nullptr, nullptr, nullptr);
  sqlite3_close(h);
  std::string bytes = Bytes(p);
  for (std::size_t i = 4096 * 3; i + 4096 < bytes.size(); i += 7) bytes[i] = '\x33';
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
  return p;
}
std::string MakeText() {
  const std::string p = Tmp("text.db");
  std::ofstream(p) << "this is not a database\n";
  return p;
}

INSTANTIATE_TEST_SUITE_P(
    Errors, EvalLoggerBadDatabase,
    ::testing::Values(Bad{"Unwritable", {"--db", "/nonexistent/folder/s.db"}, "cannot write"},
                      Bad{"OtherSchemaVersion", {"--db", MakeOtherVersion()}, "version 99"},
                      Bad{"Corrupt", {"--db", MakeCorrupt()}, "corrupt"},
                      Bad{"NotSqlite", {"--db", MakeText()}, "not an SQLite database"}),
    [](const auto& info) { return std::string(info.param.name); });

class EvalLoggerUsage : public ::testing::TestWithParam<Bad> {};

TEST_P(EvalLoggerUsage, OneLineAndExitCode2) {
  std::vector<std::string> a = {HVT_EVAL_LOGGER};
  a.insert(a.end(), GetParam().args.begin(), GetParam().args.end());
  proc::Child c = proc::Spawn(a, Tmp("usage.log"));
  EXPECT_EQ(proc::WaitFor(c, 30), 2);
  const std::string out = proc::ReadFile(Tmp("usage.log"));
  EXPECT_NE(out.find(GetParam().mention), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

INSTANTIATE_TEST_SUITE_P(
    Errors, EvalLoggerUsage,
    ::testing::Values(
        Bad{"NoSubcommand", {}, "subcommand"},
        Bad{"BatchTooLong", {"run", "--db", "/tmp/x.db", "--batch-ms", "500"}, "--batch-ms"},
        Bad{"MissingReference",
            {"run", "--db", "/tmp/x.db", "--reference", "/nonexistent.json"},
            "/nonexistent.json"},
        Bad{"ExportUnknownFormat",
            {"export", "--db", "/tmp/x.db", "--format", "xls", "--out", "/tmp/o"},
            "--format"},
        Bad{"ExportMissingDb",
            {"export", "--db", "/nonexistent/y.db", "--format", "csv", "--out", "/tmp/o"},
            "does not exist"},
        Bad{"ReportNotSqlite",
            {"report", "--db", MakeText(), "--out", "/tmp/o"},
            "not an SQLite database"}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
