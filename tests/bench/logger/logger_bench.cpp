// logger_bench: eval_logger's figures (README "Evaluation logger").
//  * logger.insert_rows_per_s — sustained HapticState inserts through the Store (prepared
//    statements, one transaction per 100-row batch = 2 users × 50 ms at 1 kHz), in-process;
//  * logger.lost_samples, logger.cpu_percent, logger.result_latency_ms.{p50,p99} — the real
//    eval_logger process fed by eval_feed (2 users × 1 kHz HapticState + a Contact per user and
//    tick, a trial every 10 s) over loopback DDS for --seconds: samples sent but not stored,
//    the logger's CPU time per wall time while the feed publishes (100 = one core), and
//    TrialResult arrival at the publisher after its EV_SIM_STOP.
// Prints the JSON and writes it to --json. Never asserts on a figure.
#include <sqlite3.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "hvt/cli/cli.hpp"
#include "hvt/core/clock.hpp"
#include "hvt/proc/process.hpp"
#include "store.hpp"

namespace {

using namespace hvt;

std::string TempDir() {
  char t[] = "/tmp/hvt_logger_bench.XXXXXX";
  return mkdtemp(t);
}

// utime + stime of `pid` in seconds.
double CpuSeconds(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto close = s.rfind(')');
  if (close == std::string::npos) return 0.0;
  std::istringstream in(s.substr(close + 2));
  std::string field;
  unsigned long long utime = 0, stime = 0;
  for (int i = 3; i <= 15 && in >> field; ++i) {
    if (i == 14) utime = std::stoull(field);
    if (i == 15) stime = std::stoull(field);
  }
  return static_cast<double>(utime + stime) / sysconf(_SC_CLK_TCK);
}

double InsertRowsPerSecond(const std::string& path, int rows) {
  eval_logger::Store store(path, eval_logger::Store::Mode::kWrite);
  eval_logger::Stamped<core::HapticStateMsg> m;
  m.msg.user_name = core::MakeName("bench");
  m.msg.user_id = core::UserId("bench");
  const auto t0 = std::chrono::steady_clock::now();
  constexpr int kBatch = 100;
  for (int i = 0; i < rows; i += kBatch) {
    store.Begin();
    for (int k = 0; k < kBatch; ++k) {
      m.msg.sequence_number = i + k + 1;
      m.msg.send_time_ns = (i + k) * 1'000'000LL;
      m.msg.measured_force[2] = 40.0 + 0.001 * k;
      m.arrival_ns = core::MonotonicNs();
      store.Insert(m, 0);
    }
    store.Commit();
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rows / s;
}

int64_t Count(const std::string& db, const std::string& sql) {
  sqlite3* h = nullptr;
  sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* st = nullptr;
  int64_t v = -1;
  if (sqlite3_prepare_v2(h, sql.c_str(), -1, &st, nullptr) == SQLITE_OK &&
      sqlite3_step(st) == SQLITE_ROW) {
    v = sqlite3_column_int64(st, 0);
  }
  sqlite3_finalize(st);
  sqlite3_close(h);
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"logger_bench: eval_logger throughput, loss, CPU and TrialResult latency",
               "logger_bench"};
  double seconds = 60;
  int rows = 500000;
  std::string json_path, dds = "cyclonedds";
  bool smoke = false, keep = false;
  app.add_option("--seconds", seconds, "live ingest run [s] (the target is 600)")
      ->check(cli::FiniteRange(1, 7200, "s"))
      ->capture_default_str();
  app.add_option("--insert-rows", rows, "rows of the in-process insert run")
      ->check(CLI::Range(1000, 100000000))
      ->capture_default_str();
  app.add_option("--dds", dds, "vendor of both processes")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}))
      ->capture_default_str();
  app.add_option("--json", json_path, "write the figures to this file");
  app.add_flag("--keep", keep, "keep the databases and logs in /tmp/hvt_logger_bench.*");
  app.add_flag("--smoke", smoke, "short run (ctest): 4 s live, 20 000 rows");
  if (const int rc = hvt::cli::Parse(app, argc, argv); rc >= 0) return rc;
  return hvt::cli::Guarded("logger_bench", [&]() -> int {
    hvt::cli::CheckWritable(json_path, "--json");
    if (smoke) {
      seconds = 4;
      rows = 20000;
    }
    const std::string dir = TempDir();
    const double insert = InsertRowsPerSecond(dir + "/insert.db", rows);

    const std::string db = dir + "/live.db";
    const std::string domain = std::to_string(100 + getpid() % 50);
    hvt::proc::Child logger =
        hvt::proc::Spawn({HVT_EVAL_LOGGER, "run", "--db", db, "--dds", dds, "--domain", domain,
                          "--stats-json", dir + "/stats.json", "--quiet"},
                         dir + "/logger.log");
    hvt::proc::Child feed = hvt::proc::Spawn(
        {HVT_EVAL_FEED, "--dds", dds, "--domain", domain, "--users", "stud:student,trainer:trainer",
         "--rate", "1000", "--seconds", std::to_string(seconds), "--trial-seconds",
         smoke ? "2" : "10", "--contacts", "--out", dir + "/sent.json"},
        dir + "/feed.log");
    // CPU time series of the logger, 10 Hz, until the feed exits.
    std::vector<std::pair<double, double>> cpu;  // (wall s, cpu s)
    const auto t0 = std::chrono::steady_clock::now();
    int feed_status = -1;
    for (;;) {
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      cpu.push_back({wall, CpuSeconds(logger.pid)});
      int st = 0;
      if (waitpid(feed.pid, &st, WNOHANG) == feed.pid) {
        feed_status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        break;
      }
      if (wall > seconds + 120) {
        feed_status = hvt::proc::WaitFor(feed, 1);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    kill(logger.pid, SIGTERM);
    const int logger_status = hvt::proc::WaitFor(logger, 60);
    if (feed_status != 0 || logger_status != 0) {
      throw std::runtime_error("feed exited " + std::to_string(feed_status) + ", logger " +
                               std::to_string(logger_status) + "; see " + dir);
    }
    const auto sent = nlohmann::json::parse(hvt::proc::ReadFile(dir + "/sent.json"));
    const auto stats = nlohmann::json::parse(hvt::proc::ReadFile(dir + "/stats.json"));
    // Publishing window: the last publish_seconds before the feed's results wait ended.
    const double publish_s = sent["publish_seconds"];
    const double end_wall = cpu.back().first;
    double w_end = end_wall, c_end = cpu.back().second, w_start = 0, c_start = 0;
    for (const auto& [w, c] : cpu) {
      if (w <= end_wall - publish_s) {
        w_start = w;
        c_start = c;
      }
    }
    const double cpu_percent = 100.0 * (c_end - c_start) / std::max(1e-9, w_end - w_start);
    int64_t lost = 0, stored = 0;
    for (const char* user : {"stud", "trainer"}) {
      const int64_t s = Count(db, std::string("SELECT COUNT(*) FROM haptic_state WHERE "
                                              "user_name='") +
                                      user + "'");
      lost += sent["users"][user]["sent"].get<int64_t>() - s;
      stored += s;
    }
    const int64_t contacts = Count(db, "SELECT COUNT(*) FROM contact");
    lost += sent["contacts_sent"].get<int64_t>() - contacts;
    utsname u{};
    uname(&u);
    nlohmann::json j;
    j["logger.insert_rows_per_s"] = insert;
    j["logger.lost_samples"] = lost;
    j["logger.cpu_percent"] = cpu_percent;
    j["logger.result_latency_ms"] = {{"p50", sent["result_latency_ms"]["p50"]},
                                     {"p99", sent["result_latency_ms"]["p99"]},
                                     {"max", sent["result_latency_ms"]["max"]},
                                     {"count", sent["result_latency_ms"]["count"]}};
    j["logger.run"] = {
        {"seconds", seconds},
        {"publish_seconds", publish_s},
        {"users", 2},
        {"rate_hz", 1000},
        {"dds", dds},
        {"states_stored", stored},
        {"contacts_stored", contacts},
        {"trials", sent["trials"]},
        {"results", sent["results"]},
        {"logger_lost_samples_counted", stats["lost_samples"]},
        {"logger_commit_ms", stats["commit_ms"]},
        {"insert_rows", rows},
        {"machine", std::string(u.machine) + ", " + std::to_string(sysconf(_SC_NPROCESSORS_ONLN)) +
                        " CPUs, " + u.release}};
    if (!keep) {  // a 600 s run leaves ≈ 400 MB
      for (const char* f : {"/insert.db", "/insert.db-wal", "/insert.db-shm", "/live.db",
                            "/live.db-wal", "/live.db-shm"}) {
        std::remove((dir + f).c_str());
      }
    }
    std::printf("%s\n", j.dump(2).c_str());
    if (!json_path.empty()) {
      std::ofstream f(json_path);
      f << j.dump(2) << "\n";
    }
    return 0;
  });
}
