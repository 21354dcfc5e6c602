// fault_bench — what a person holding a haptic display gets when something fails: the peer
// killed (spring and load coupling), the peer restarted, two nodes under one name, a peer that
// never appears, vr_server killed and restarted during drilling, the trainer and vr_server
// stalled 200 ms (SIGSTOP/SIGCONT). Real processes on loopback; every figure comes from the
// nodes' own trial records. Prints a table, writes --json.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fault_scenarios.hpp"
#include "hvt/cli/cli.hpp"

int main(int argc, char** argv) {
  using namespace hvt;
  CLI::App app{
      "fault_bench: runs haptic_node and vr_server as processes on loopback and injects faults\n"
      "(kill -9 of the trainer during spring and load coupling, a restarted trainer, two nodes\n"
      "under one user name, a peer that never appears, kill -9 and restart of vr_server while\n"
      "drilling, a 200 ms SIGSTOP/SIGCONT stall of the trainer (spring, load) and of vr_server).\n"
      "Reports fault.peer_loss_detect_ms, fault.peer_force_zero_ms, fault.peer_resume_ms,\n"
      "fault.recouple_max_step_N per scenario with a return (target 1 N) and the figures of\n"
      "every scenario, measured from the student's trial record (CLOCK_MONOTONIC tick times).",
      "fault_bench"};
  faultbench::Options o;
  std::string json_path, only;
  app.add_option("--trainer-dds", o.trainer_dds, "vendor of the trainer and vr_server")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}))
      ->capture_default_str();
  app.add_option("--student-dds", o.student_dds, "vendor of the student")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}))
      ->capture_default_str();
  app.add_option("--domain", o.domain, "DDS domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  std::string names;
  for (const auto& n : faultbench::ScenarioNames()) names += (names.empty() ? "" : ",") + n;
  app.add_option("--scenarios", only, "comma-separated subset of: " + names);
  app.add_option("--workdir", o.workdir,
                 "existing folder for logs and records (default: a new temp folder)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--json", json_path, "write every figure to this JSON file");
  app.add_flag("--quiet", o.quiet, "no progress lines");
  double soak_s = 0.0;
  bool soak_no_rt = false;
  app.add_option("--soak", soak_s,
                 "instead of the fault scenarios: a soak of this many seconds (600 = the issue's "
                 "10 minutes) with vr_server, both nodes, a CPU hog and cyclictest")
      ->check(cli::FiniteRange(20.0, 86400.0, "s"));
  app.add_flag("--soak-no-rt", soak_no_rt, "soak without --rt on the nodes");
  if (const int rc = cli::Parse(app, argc, argv); rc >= 0) return rc;

  return cli::Guarded("fault_bench", [&]() -> int {
    cli::CheckWritable(json_path, "--json");
    if (o.workdir.empty()) {
      char tmpl[] = "/tmp/hvt_fault_bench.XXXXXX";
      if (!mkdtemp(tmpl)) throw core::InputError("cannot create a temp folder");
      o.workdir = tmpl;
    }
    if (soak_s > 0) {
      nlohmann::json out;
      out["soak"] = faultbench::RunSoak(o, soak_s, !soak_no_rt);
      const auto& k = out["soak"];
      std::printf(
          "soak %.0f s: RSS growth max %.0f kB, loop allocations %llu, missed deadlines "
          "%llu (cyclictest over 1 ms, scaled to the nodes' ticks: %.1f)\n",
          soak_s, k["rss_growth_kb_max"].get<double>(),
          static_cast<unsigned long long>(k["loop_allocations"].get<uint64_t>()),
          static_cast<unsigned long long>(k["missed_deadlines"].get<uint64_t>()),
          k["cyclictest_over_1ms_scaled_to_ticks"].get<double>());
      if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
      return 0;
    }
    std::vector<std::string> run;
    if (only.empty()) {
      run = faultbench::ScenarioNames();
    } else {
      std::stringstream ss(only);
      for (std::string n; std::getline(ss, n, ',');) {
        bool known = false;
        for (const auto& k : faultbench::ScenarioNames()) known |= k == n;
        if (!known) throw core::InputError("--scenarios: unknown '" + n + "'; accepted: " + names);
        run.push_back(n);
      }
    }
    nlohmann::json out;
    out["machine"] = {{"cpus", sysconf(_SC_NPROCESSORS_ONLN)}};
    out["trainer_dds"] = o.trainer_dds;
    out["student_dds"] = o.student_dds;
    out["workdir"] = o.workdir;
    for (const auto& n : run) {
      if (!o.quiet) std::fprintf(stderr, "fault_bench: %s …\n", n.c_str());
      out["scenarios"][n] = faultbench::RunScenario(n, o);
      if (!o.quiet) std::fprintf(stderr, "  %s\n", out["scenarios"][n].dump().c_str());
    }
    // The keys and targets.
    const auto& sc = out["scenarios"];
    struct Target {
      const char* key;
      const char* scenario;
      const char* field;
      double limit;
    };
    const Target targets[] = {
        {"fault.peer_loss_detect_ms", "spring_kill", "peer_loss_detect_ms", 20.0},
        {"fault.peer_force_zero_ms", "spring_kill", "peer_force_zero_ms", 50.0},
        {"fault.peer_resume_ms", "restart", "peer_resume_ms", 100.0}};
    std::printf("%-44s %10s %10s  %s\n", "target", "measured", "limit", "");
    for (const auto& t : targets) {
      if (!sc.contains(t.scenario)) continue;
      const double v = sc[t.scenario][t.field].get<double>();
      out[t.key] = v;
      std::printf("%-44s %10.1f %10.1f  %s\n", t.key, v, t.limit, v <= t.limit ? "met" : "NOT MET");
    }
    if (sc.contains("load_kill")) {
      out["fault.load.peer_force_zero_ms"] = sc["load_kill"]["peer_force_zero_ms"];
      out["fault.load.position_excursion_m"] = sc["load_kill"]["position_excursion_m"];
    }
    if (sc.contains("vr_server_kill")) {
      out["fault.contact_loss_detect_ms"] = sc["vr_server_kill"]["contact_loss_detect_ms"];
    }
    // Every scenario with a return of the peer or of vr_server (restart, stall, end of a
    // duplicate): the largest single-tick step of the student's display force in the 3 s
    // after the return, each against its own target.
    bool recouple_met = true;
    for (const auto& n : run) {
      if (!sc[n].contains("recouple_max_step_N")) continue;
      const double v = sc[n]["recouple_max_step_N"].get<double>();
      const double limit = sc[n]["recouple_target_N"].get<double>();
      out["fault.recouple_max_step_N"][n] = v;
      out["fault.recouple_max_step_N.target"][n] = limit;
      recouple_met = recouple_met && v <= limit;
      const std::string key = "fault.recouple_max_step_N[" + n + "]";
      std::printf("%-44s %10.3f %10.1f  %s\n", key.c_str(), v, limit,
                  v <= limit ? "met" : "NOT MET");
    }
    if (out.contains("fault.recouple_max_step_N")) out["fault.recouple_met"] = recouple_met;
    if (!json_path.empty()) {
      std::ofstream f(json_path);
      f << out.dump(2) << "\n";
    }
    return 0;
  });
}
