// eval_logger — records every topic of a training session into one SQLite database, evaluates
// every trial (SPEC §7) from what it stored and publishes a TrialResult; exports and reports.
//   eval_logger run --db F [--dds ...]
//   eval_logger export --db F [--trial N] [--user U] --format csv|mat --out PATH
//   eval_logger report --db F --out DIR
//   eval_logger recompute --db F [--reference P.json] [the run's evaluation flags]
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "eval_logger_app.hpp"
#include "export_report.hpp"
#include "hvt/cli/cli.hpp"
#include "hvt/cli/transport_options.hpp"
#include "hvt/core/input_file.hpp"
#include "hvt/transport/typed.hpp"
#include "recompute.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

// --reference FILE: {"features": [F_w, F_dr, v_w, v_dr, T_w, T_cor, T_dr]}.
hvt::evaluation::FeatureVector LoadReference(const std::string& path) {
  const std::string text = hvt::core::ReadTextFile(path, "--reference");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw hvt::core::InputError("--reference: '" + path +
                                "' is not JSON: " + hvt::core::Printable(e.what(), 200));
  }
  if (!j.is_object() || !j.contains("features") || !j["features"].is_array() ||
      j["features"].size() != 7) {
    throw hvt::core::InputError("--reference: '" + path +
                                "' needs \"features\": 7 numbers [F_w F_dr v_w v_dr T_w T_cor "
                                "T_dr] (eq. 5.13)");
  }
  hvt::evaluation::FeatureVector p;
  for (int i = 0; i < 7; ++i) {
    if (!j["features"][i].is_number() || !std::isfinite(j["features"][i].get<double>())) {
      throw hvt::core::InputError("--reference: '" + path + "' features[" + std::to_string(i) +
                                  "] is not a finite number");
    }
    p[i] = j["features"][i].get<double>();
  }
  return p;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace hvt;
  CLI::App app{
      "eval_logger: records every topic (HapticState of all users, Contact, SceneState,\n"
      "TrainingCommand, Cue, TrialEvent, TrialResult) into one SQLite database, evaluates each\n"
      "trial (Table 5.1 features, skill level L, D_ts) from what it stored, and publishes a\n"
      "TrialResult per trial. export and report read a database.",
      "eval_logger"};
  app.require_subcommand(1);
  cli::TransportOptions net;
  eval_logger::LoggerConfig lc;
  std::string db, stats_json, reference, whole = "whole";
  double duration = 0;
  bool quiet = false;
  CLI::App* run = app.add_subcommand("run", "record a session and evaluate its trials");
  net.AddTo(*run);
  run->add_option("--db", db, "SQLite database (created, or appended if it has this schema)")
      ->required();
  run->add_option("--duration", duration, "run time [s]; 0 = until SIGINT/SIGTERM")
      ->check(cli::DurationSeconds(0.01))
      ->capture_default_str();
  run->add_option("--batch-ms", lc.batch_period_ms, "commit period [ms] (kill -9 loses ≤ one)")
      ->check(cli::FiniteRange(1, 100, "ms"))
      ->capture_default_str();
  run->add_option("--time-limit", lc.evaluation.time_limit_s, "trial time limit [s]")
      ->check(cli::FiniteRange(0.1, 3600, "s"))
      ->capture_default_str();
  run->add_option("--f-min", lc.evaluation.f_min_N, "correct thrust band, lower bound [N]")
      ->check(cli::FiniteRange(0, 1000, "N"))
      ->capture_default_str();
  run->add_option("--f-max", lc.evaluation.f_max_N, "correct thrust band, upper bound [N]")
      ->check(cli::FiniteRange(0, 1000, "N"))
      ->capture_default_str();
  run->add_option("--skillful", lc.evaluation.skillful_percent, "skillful level L [%] (5.3)")
      ->check(cli::FiniteRange(0, 100, "%"))
      ->capture_default_str();
  run->add_option("--weights", lc.weights,
                  "D_ts weights: table52 (thesis Table 5.2) | first-trials (eq. 5.9)")
      ->check(CLI::IsMember({"table52", "first-trials"}))
      ->capture_default_str();
  run->add_option("--first-trials", lc.first_trials,
                  "with --weights first-trials: first trials per student (5.9)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  run->add_option("--reference", reference,
                  "trainer reference p_t as JSON {\"features\": [7 numbers]}; default: mean of "
                  "the finished trainer trials in the database");
  run->add_option("--whole", whole,
                  "meaning of F_w, v_w, T_w: whole (thesis Table 5.1) | wrong (force outside "
                  "the band)")
      ->check(CLI::IsMember({"whole", "wrong"}))
      ->capture_default_str();
  run->add_option("--completion-wait-ms", lc.completion_wait_ms,
                  "evaluate a closed trial once its samples up to the stop are stored, waiting at "
                  "most this long (then flag 1024)")
      ->check(cli::FiniteRange(0, 10000, "ms"))
      ->capture_default_str();
  run->add_option("--stats-json", stats_json, "write the logger's figures to this file on exit");
  std::string feedback;
  run->add_option("--feedback", feedback,
                  "after every trial, write the student's between-trial feedback pictures "
                  "(Fig. 5.4: force of the previous vs the last trial with the band, drill "
                  "depths, L of every trial so far) and the session table into this folder");
  run->add_flag("--quiet", quiet, "print nothing but errors");

  eval_logger::ExportOptions eo;
  uint32_t trial = 0;
  CLI::App* ex = app.add_subcommand("export", "write samples, events and trials as CSV or .mat");
  ex->add_option("--db", eo.db_path, "database")->required();
  CLI::Option* trial_opt = ex->add_option("--trial", trial, "only this trial");
  ex->add_option("--user", eo.user, "only this user");
  ex->add_option("--format", eo.format, "csv (a folder of files) | mat (MATLAB v5 file)")
      ->check(CLI::IsMember({"csv", "mat"}))
      ->required();
  ex->add_option("--out", eo.out, "output folder (csv) or file (mat)")->required();

  eval_logger::ReportOptions ro;
  CLI::App* rep = app.add_subcommand("report", "write the session's pictures (SVG) and table");
  rep->add_option("--db", ro.db_path, "database")->required();
  rep->add_option("--out", ro.out, "output folder")->required();
  rep->add_option("--model-states", ro.model_states,
                  "also identify every trial as SS-Imp with N states and write the distances "
                  "(5.12) and (5.2) to the last trainer trial (0 = off)")
      ->check(CLI::Range(0, 8))
      ->capture_default_str();

  eval_logger::RecomputeOptions rc_opt;
  std::string rc_reference, rc_whole = "whole";
  CLI::App* recompute = app.add_subcommand(
      "recompute",
      "evaluate every stored trial again from the stored rows and compare with what was stored "
      "(exit 0: all equal, 1: a difference, listed)");
  recompute->add_option("--db", rc_opt.db_path, "database")->required();
  recompute->add_option("--reference", rc_reference, "the run's --reference (default: as run)");
  recompute->add_option("--time-limit", rc_opt.evaluation.time_limit_s, "the run's --time-limit")
      ->check(cli::FiniteRange(0.1, 3600, "s"))
      ->capture_default_str();
  recompute->add_option("--f-min", rc_opt.evaluation.f_min_N, "the run's --f-min")
      ->check(cli::FiniteRange(0, 1000, "N"))
      ->capture_default_str();
  recompute->add_option("--f-max", rc_opt.evaluation.f_max_N, "the run's --f-max")
      ->check(cli::FiniteRange(0, 1000, "N"))
      ->capture_default_str();
  recompute->add_option("--skillful", rc_opt.evaluation.skillful_percent, "the run's --skillful")
      ->check(cli::FiniteRange(0, 100, "%"))
      ->capture_default_str();
  recompute->add_option("--whole", rc_whole, "the run's --whole")
      ->check(CLI::IsMember({"whole", "wrong"}))
      ->capture_default_str();

  if (const int rc = cli::Parse(app, argc, argv); rc >= 0) return rc;

  return cli::Guarded("eval_logger", [&]() -> int {
    if (ex->parsed()) {
      if (trial_opt->count()) eo.trial = trial;
      const std::size_t n = eval_logger::Export(eo);
      std::printf("eval_logger: exported %zu samples to %s\n", n, eo.out.c_str());
      return 0;
    }
    if (rep->parsed()) {
      const std::size_t n = eval_logger::Report(ro);
      std::printf("eval_logger: report of %zu trials in %s\n", n, ro.out.c_str());
      return 0;
    }
    if (recompute->parsed()) {
      if (!rc_reference.empty()) rc_opt.reference = LoadReference(rc_reference);
      rc_opt.evaluation.whole_meaning =
          rc_whole == "wrong" ? evaluation::WholeMeaning::kWrong : evaluation::WholeMeaning::kWhole;
      const auto trials = eval_logger::Recompute(rc_opt);
      std::size_t differ = 0;
      for (const auto& t : trials) {
        std::printf("%s trial %u flags %u: L %.9g %s, D_ts %.9g: %s", t.user.c_str(), t.trial,
                    t.flags, t.L, t.differences.empty() ? "as stored" : "", t.distance,
                    t.differences.empty() ? "equal" : "DIFFERS:");
        for (const auto& d : t.differences) std::printf(" %s", d.c_str());
        std::printf("\n");
        if (!t.differences.empty()) ++differ;
      }
      std::printf(
          "eval_logger: recomputed %zu trials from the stored rows: %zu equal, %zu differ\n",
          trials.size(), trials.size() - differ, differ);
      return differ == 0 ? 0 : 1;
    }
    if (!reference.empty()) lc.reference = LoadReference(reference);
    lc.evaluation.whole_meaning =
        whole == "wrong" ? evaluation::WholeMeaning::kWrong : evaluation::WholeMeaning::kWhole;
    eval_logger::Validate(lc);
    const transport::TransportConfig tc = net.ToConfig("eval_logger");
    cli::CheckWritable(stats_json, "--stats-json");
    // The database is opened (and checked) before anything subscribes.
    auto store = std::make_unique<eval_logger::Store>(db, eval_logger::Store::Mode::kWrite);
    if (store->migrated_from() != 0) {
      std::fprintf(stderr,
                   "eval_logger: %s: schema version %d migrated to %d (columns added to "
                   "haptic_state: vendor, strategy; every recorded row kept)\n",
                   db.c_str(), store->migrated_from(), eval_logger::kSchemaVersion);
    }
    auto participant = transport::CreateParticipant(tc);
    auto logger = std::make_unique<eval_logger::Logger>(lc, std::move(store), *participant);
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    logger->Start();
    // Feedback pictures after every trial: on their own thread, from the committed database
    // (read-only), woken by each TrialResult the logger publishes — never on the writer thread.
    std::unique_ptr<transport::QueueReader<core::TrialResultMsg>> results;
    std::thread feedback_thread;
    std::atomic<bool> feedback_stop{false};
    if (!feedback.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(feedback, ec);
      cli::CheckWritable(feedback + "/.probe", "--feedback");
      std::remove((feedback + "/.probe").c_str());
      results = std::make_unique<transport::QueueReader<core::TrialResultMsg>>(
          *participant, transport::kTrialResultTopic);
      feedback_thread = std::thread([&] {
        while (!feedback_stop.load()) {
          if (!results->Pop(std::chrono::milliseconds(100))) continue;
          while (results->TryPop()) {
          }
          try {
            eval_logger::ReportOptions fo;
            fo.db_path = db;
            fo.out = feedback;
            fo.f_min_N = lc.evaluation.f_min_N;
            fo.f_max_N = lc.evaluation.f_max_N;
            fo.skillful_percent = lc.evaluation.skillful_percent;
            eval_logger::Report(fo);
          } catch (const std::exception& e) {
            std::fprintf(stderr, "eval_logger: feedback pictures: %s\n", e.what());
          }
        }
      });
    }
    if (!quiet)
      std::fprintf(stderr, "eval_logger: recording into %s over %s\n", db.c_str(), net.dds.c_str());
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration);
    while (!g_stop && !logger->Failed() &&
           (duration == 0 || std::chrono::steady_clock::now() < end)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    feedback_stop.store(true);
    if (feedback_thread.joinable()) feedback_thread.join();
    results.reset();
    logger->Stop();
    const nlohmann::json stats = logger->StatsJson();
    if (!quiet) std::printf("eval_logger: %s\n", stats.dump().c_str());
    if (!stats_json.empty()) {
      std::ofstream f(stats_json);
      f << stats.dump(2) << "\n";
      if (!f) throw core::InputError("--stats-json: cannot write '" + stats_json + "'");
    }
    logger.reset();
    return stats["error"].get<std::string>().empty() ? 0 : 1;
  });
}
