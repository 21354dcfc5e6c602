// eval_logger — records every topic of a training session into one SQLite database, evaluates
// every trial (thesis Ch. 5) from what it stored and publishes a TrialResult; exports and reports.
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

/// The flags of `run`.
struct RunArgs {
  hvt::cli::TransportOptions net;
  hvt::eval_logger::LoggerConfig lc;
  std::string db, stats_json, reference, whole = "whole", feedback;
  double duration = 0;
  bool quiet = false;
};

CLI::App* AddRun(CLI::App& app, RunArgs& a) {
  using hvt::cli::FiniteRange;
  auto& ev = a.lc.evaluation;
  CLI::App* run = app.add_subcommand("run", "record a session and evaluate its trials");
  a.net.AddTo(*run);
  run->add_option("--db", a.db, "SQLite database (created, or appended if it has this schema)")
      ->required();
  run->add_option("--duration", a.duration, "run time [s]; 0 = until SIGINT/SIGTERM")
      ->check(hvt::cli::DurationSeconds(0.01))
      ->capture_default_str();
  run->add_option("--batch-ms", a.lc.batch_period_ms, "commit period [ms] (kill -9 loses ≤ one)")
      ->check(FiniteRange(1, 100, "ms"))
      ->capture_default_str();
  run->add_option("--time-limit", ev.time_limit_s, "trial time limit [s]")
      ->check(FiniteRange(0.1, 3600, "s"))
      ->capture_default_str();
  run->add_option("--f-min", ev.f_min_N, "correct thrust band, lower bound [N]")
      ->check(FiniteRange(0, 1000, "N"))
      ->capture_default_str();
  run->add_option("--f-max", ev.f_max_N, "correct thrust band, upper bound [N]")
      ->check(FiniteRange(0, 1000, "N"))
      ->capture_default_str();
  run->add_option("--skillful", ev.skillful_percent, "skillful level L [%] (5.3)")
      ->check(FiniteRange(0, 100, "%"))
      ->capture_default_str();
  run->add_option("--weights", a.lc.weights,
                  "D_ts weights: table52 (thesis Table 5.2) | first-trials (eq. 5.9)")
      ->check(CLI::IsMember({"table52", "first-trials"}))
      ->capture_default_str();
  run->add_option("--first-trials", a.lc.first_trials,
                  "with --weights first-trials: first trials per student (5.9)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  run->add_option("--reference", a.reference,
                  "trainer reference p_t as JSON {\"features\": [7 numbers]}; default: mean of "
                  "the finished trainer trials in the database");
  run->add_option("--whole", a.whole,
                  "meaning of F_w, v_w, T_w: whole (thesis Table 5.1) | wrong (force outside "
                  "the band)")
      ->check(CLI::IsMember({"whole", "wrong"}))
      ->capture_default_str();
  run->add_option("--completion-wait-ms", a.lc.completion_wait_ms,
                  "evaluate a closed trial once its samples up to the stop are stored, waiting at "
                  "most this long (then flag 1024)")
      ->check(FiniteRange(0, 10000, "ms"))
      ->capture_default_str();
  run->add_option("--stats-json", a.stats_json, "write the logger's figures to this file on exit");
  run->add_option("--feedback", a.feedback,
                  "after every trial, write the student's between-trial feedback pictures "
                  "(Fig. 5.4: force of the previous vs the last trial with the band, drill "
                  "depths, L of every trial so far) and the session table into this folder");
  run->add_flag("--quiet", a.quiet, "print nothing but errors");
  return run;
}

/// The flags of `export`.
struct ExportArgs {
  hvt::eval_logger::ExportOptions eo;
  uint32_t trial = 0;
  CLI::Option* trial_opt = nullptr;
};

CLI::App* AddExport(CLI::App& app, ExportArgs& a) {
  CLI::App* ex = app.add_subcommand("export", "write samples, events and trials as CSV or .mat");
  ex->add_option("--db", a.eo.db_path, "database")->required();
  a.trial_opt = ex->add_option("--trial", a.trial, "only this trial");
  ex->add_option("--user", a.eo.user, "only this user");
  ex->add_option("--format", a.eo.format, "csv (a folder of files) | mat (MATLAB v5 file)")
      ->check(CLI::IsMember({"csv", "mat"}))
      ->required();
  ex->add_option("--out", a.eo.out, "output folder (csv) or file (mat)")->required();
  return ex;
}

CLI::App* AddReport(CLI::App& app, hvt::eval_logger::ReportOptions& ro) {
  CLI::App* rep = app.add_subcommand("report", "write the session's pictures (SVG) and table");
  rep->add_option("--db", ro.db_path, "database")->required();
  rep->add_option("--out", ro.out, "output folder")->required();
  rep->add_option("--model-states", ro.model_states,
                  "also identify every trial as SS-Imp with N states and write the distances "
                  "(5.12) and (5.2) to the last trainer trial (0 = off)")
      ->check(CLI::Range(0, 8))
      ->capture_default_str();
  return rep;
}

/// The flags of `recompute`.
struct RecomputeArgs {
  hvt::eval_logger::RecomputeOptions opt;
  std::string reference, whole = "whole";
};

CLI::App* AddRecompute(CLI::App& app, RecomputeArgs& a) {
  using hvt::cli::FiniteRange;
  auto& ev = a.opt.evaluation;
  CLI::App* recompute = app.add_subcommand(
      "recompute",
      "evaluate every stored trial again from the stored rows and compare with what was stored "
      "(exit 0: all equal, 1: a difference, listed)");
  recompute->add_option("--db", a.opt.db_path, "database")->required();
  recompute->add_option("--reference", a.reference, "the run's --reference (default: as run)");
  recompute->add_option("--time-limit", ev.time_limit_s, "the run's --time-limit")
      ->check(FiniteRange(0.1, 3600, "s"))
      ->capture_default_str();
  recompute->add_option("--f-min", ev.f_min_N, "the run's --f-min")
      ->check(FiniteRange(0, 1000, "N"))
      ->capture_default_str();
  recompute->add_option("--f-max", ev.f_max_N, "the run's --f-max")
      ->check(FiniteRange(0, 1000, "N"))
      ->capture_default_str();
  recompute->add_option("--skillful", ev.skillful_percent, "the run's --skillful")
      ->check(FiniteRange(0, 100, "%"))
      ->capture_default_str();
  recompute->add_option("--whole", a.whole, "the run's --whole")
      ->check(CLI::IsMember({"whole", "wrong"}))
      ->capture_default_str();
  return recompute;
}

hvt::evaluation::WholeMeaning Whole(const std::string& whole) {
  return whole == "wrong" ? hvt::evaluation::WholeMeaning::kWrong
                          : hvt::evaluation::WholeMeaning::kWhole;
}

int Recompute(RecomputeArgs& a) {
  if (!a.reference.empty()) a.opt.reference = LoadReference(a.reference);
  a.opt.evaluation.whole_meaning = Whole(a.whole);
  const auto trials = hvt::eval_logger::Recompute(a.opt);
  std::size_t differ = 0;
  for (const auto& t : trials) {
    std::printf("%s trial %u flags %u: L %.9g %s, D_ts %.9g: %s", t.user.c_str(), t.trial, t.flags,
                t.L, t.differences.empty() ? "as stored" : "", t.distance,
                t.differences.empty() ? "equal" : "DIFFERS:");
    for (const auto& d : t.differences) std::printf(" %s", d.c_str());
    std::printf("\n");
    if (!t.differences.empty()) ++differ;
  }
  std::printf("eval_logger: recomputed %zu trials from the stored rows: %zu equal, %zu differ\n",
              trials.size(), trials.size() - differ, differ);
  return differ == 0 ? 0 : 1;
}

/// Feedback pictures after every trial: on their own thread, from the committed database
/// (read-only), woken by each TrialResult the logger publishes — never on the writer thread.
class FeedbackPictures {
 public:
  FeedbackPictures(const RunArgs& a, hvt::transport::Participant& participant) {
    if (a.feedback.empty()) return;
    std::error_code ec;
    std::filesystem::create_directories(a.feedback, ec);
    hvt::cli::CheckWritable(a.feedback + "/.probe", "--feedback");
    std::remove((a.feedback + "/.probe").c_str());
    results_ = std::make_unique<hvt::transport::QueueReader<hvt::core::TrialResultMsg>>(
        participant, hvt::transport::kTrialResultTopic);
    hvt::eval_logger::ReportOptions fo;
    fo.db_path = a.db;
    fo.out = a.feedback;
    fo.f_min_N = a.lc.evaluation.f_min_N;
    fo.f_max_N = a.lc.evaluation.f_max_N;
    fo.skillful_percent = a.lc.evaluation.skillful_percent;
    thread_ = std::thread([this, fo] { Loop(fo); });
  }
  ~FeedbackPictures() { Stop(); }
  void Stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
    results_.reset();
  }

 private:
  void Loop(const hvt::eval_logger::ReportOptions& fo) {
    while (!stop_.load()) {
      if (!results_->Pop(std::chrono::milliseconds(100))) continue;
      while (results_->TryPop()) {
      }
      try {
        hvt::eval_logger::Report(fo);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "eval_logger: feedback pictures: %s\n", e.what());
      }
    }
  }
  std::unique_ptr<hvt::transport::QueueReader<hvt::core::TrialResultMsg>> results_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

int Run(RunArgs& a) {
  using namespace hvt;
  if (!a.reference.empty()) a.lc.reference = LoadReference(a.reference);
  a.lc.evaluation.whole_meaning = Whole(a.whole);
  eval_logger::Validate(a.lc);
  const transport::TransportConfig tc = a.net.ToConfig("eval_logger");
  cli::CheckWritable(a.stats_json, "--stats-json");
  // The database is opened (and checked) before anything subscribes.
  auto store = std::make_unique<eval_logger::Store>(a.db, eval_logger::Store::Mode::kWrite);
  if (store->migrated_from() != 0) {
    std::fprintf(stderr,
                 "eval_logger: %s: schema version %d migrated to %d (columns added to "
                 "haptic_state: vendor, strategy; every recorded row kept)\n",
                 a.db.c_str(), store->migrated_from(), eval_logger::kSchemaVersion);
  }
  auto participant = transport::CreateParticipant(tc);
  auto logger = std::make_unique<eval_logger::Logger>(a.lc, std::move(store), *participant);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  logger->Start();
  FeedbackPictures feedback(a, *participant);
  if (!a.quiet) {
    std::fprintf(stderr, "eval_logger: recording into %s over %s\n", a.db.c_str(),
                 a.net.dds.c_str());
  }
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(a.duration);
  while (!g_stop && !logger->Failed() &&
         (a.duration == 0 || std::chrono::steady_clock::now() < end)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  feedback.Stop();
  logger->Stop();
  const nlohmann::json stats = logger->StatsJson();
  if (!a.quiet) std::printf("eval_logger: %s\n", stats.dump().c_str());
  if (!a.stats_json.empty()) {
    std::ofstream f(a.stats_json);
    f << stats.dump(2) << "\n";
    if (!f) throw core::InputError("--stats-json: cannot write '" + a.stats_json + "'");
  }
  logger.reset();
  return stats["error"].get<std::string>().empty() ? 0 : 1;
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
  RunArgs run_args;
  ExportArgs export_args;
  eval_logger::ReportOptions ro;
  RecomputeArgs recompute_args;
  AddRun(app, run_args);
  CLI::App* ex = AddExport(app, export_args);
  CLI::App* rep = AddReport(app, ro);
  CLI::App* recompute = AddRecompute(app, recompute_args);
  if (const int rc = cli::Parse(app, argc, argv); rc >= 0) return rc;

  return cli::Guarded("eval_logger", [&]() -> int {
    if (ex->parsed()) {
      auto& eo = export_args.eo;
      if (export_args.trial_opt->count()) eo.trial = export_args.trial;
      const std::size_t n = eval_logger::Export(eo);
      std::printf("eval_logger: exported %zu samples to %s\n", n, eo.out.c_str());
      return 0;
    }
    if (rep->parsed()) {
      const std::size_t n = eval_logger::Report(ro);
      std::printf("eval_logger: report of %zu trials in %s\n", n, ro.out.c_str());
      return 0;
    }
    if (recompute->parsed()) return Recompute(recompute_args);
    return Run(run_args);
  });
}
