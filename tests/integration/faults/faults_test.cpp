// A fault must never leave a force on a person's hand: fault_bench runs the processes, this
// test checks the figures against what the watchdogs guarantee in the loop's own time
// (timeout and ramp, plus at most one late tick of the loop), never against wall-clock luck.
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "hvt/proc/process.hpp"

namespace {

using nlohmann::json;

json RunBench(const std::string& trainer, const std::string& student, int domain,
              const std::string& scenarios = "") {
  char tmpl[] = "/tmp/hvt_faults_test.XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  std::vector<std::string> args = {HVT_FAULT_BENCH,
                                   "--trainer-dds",
                                   trainer,
                                   "--student-dds",
                                   student,
                                   "--domain",
                                   std::to_string(domain),
                                   "--workdir",
                                   dir,
                                   "--json",
                                   dir + "/faults.json",
                                   "--quiet"};
  if (!scenarios.empty()) args.insert(args.end(), {"--scenarios", scenarios});
  hvt::proc::Child c = hvt::proc::Spawn(args, dir + "/bench.log");
  const int rc = hvt::proc::WaitFor(c, 280);
  EXPECT_EQ(rc, 0) << hvt::proc::ReadFile(dir + "/bench.log");
  if (rc != 0) return json();
  return json::parse(hvt::proc::ReadFile(dir + "/faults.json"));
}

void CheckPeerLoss(const json& s, const char* what) {
  SCOPED_TRACE(what);
  const double gap = s["max_tick_gap_ms"].get<double>();
  EXPECT_GT(s["force_before_N"].get<double>(), 0.5) << "no coupling force before the fault";
  // Loss: first tick at or after 20 ms without a fresh valid sample.
  EXPECT_LE(s["peer_loss_detect_ms"].get<double>(), 20.0 + gap);
  // Ramp: 30 ms of loop time from full to zero.
  EXPECT_LE(s["peer_force_zero_ms"].get<double>(), 30.0 + gap);
  EXPECT_EQ(s["max_force_after_zero_N"].get<double>(), 0.0);
  EXPECT_LT(s["position_excursion_m"].get<double>(), 0.05) << "the device ran away";
  // One line per loss the node declared. The kill is one; a stall of the loaded VM longer than
  // the peer timeout before it is another, declared and ramped back in as the protocol says
  // (seen: a 23 ms tick 0.6 s before the kill), so the count is not pinned to 1.
  EXPECT_GE(s["peer_losses"].get<int>(), 1) << "the kill was not declared a loss";
  EXPECT_EQ(s["warning_lines"].get<int>(), s["peer_losses"].get<int>())
      << "one warning line per loss";
}

// After any return of the peer or of vr_server (restart, 200 ms stall, end of a duplicate,
// restarted vr_server) the coupling starts fresh: the passivity budget is re-based and the
// force comes back through the ramps, so no single tick changes the display force by more
// than 1 N in the 3 s after the return (the student's record, tick by tick).
void CheckRecouple(const json& s, const char* what) {
  SCOPED_TRACE(what);
  ASSERT_TRUE(s.contains("recouple_max_step_N")) << s.dump();
  EXPECT_LE(s["recouple_max_step_N"].get<double>(), 1.0) << s.dump();
}

void CheckStall(const json& s, const char* what) {
  SCOPED_TRACE(what);
  EXPECT_GE(s["peer_losses"].get<int>(), 1) << "a 200 ms stall is a loss (20 ms timeout)";
  EXPECT_GE(s["tdpa_rebases"].get<int>(), 1) << "the return must re-base the budget";
  CheckRecouple(s, what);
}

// The scenarios with a return, on one vendor pair.
const char* const kRecoupleScenarios =
    "restart,duplicate,vr_server_kill,spring_stall,load_stall,vr_server_stall";

void CheckReturns(const json& j) {
  ASSERT_TRUE(j.contains("scenarios"));
  const json& sc = j["scenarios"];
  CheckRecouple(sc["restart"], "restart");
  EXPECT_GE(sc["restart"]["tdpa_rebases"].get<int>(), 1) << "a new incarnation re-bases";
  CheckRecouple(sc["duplicate"], "duplicate end");
  CheckRecouple(sc["vr_server_kill"], "vr_server restarted");
  CheckStall(sc["spring_stall"], "spring stall");
  CheckStall(sc["load_stall"], "load stall");
  CheckRecouple(sc["vr_server_stall"], "vr_server stall");
  EXPECT_GE(sc["vr_server_stall"]["contact_losses"].get<int>(), 1);
  EXPECT_EQ(j["fault.recouple_met"], true);
}

void CheckAll(const json& j) {
  ASSERT_TRUE(j.contains("scenarios"));
  const json& sc = j["scenarios"];
  CheckPeerLoss(sc["spring_kill"], "spring");
  CheckPeerLoss(sc["load_kill"], "load");

  const json& r = sc["restart"];
  EXPECT_LE(r["peer_resume_ms"].get<double>(), 100.0);
  EXPECT_EQ(r["peer_restarts"].get<int>(), 1);
  EXPECT_EQ(r["sequence_backwards"].get<int>(), 0);
  EXPECT_GE(r["restart_lines"].get<int>(), 1);
  EXPECT_GT(r["ramp_in_ms"].get<double>(), 100.0) << "coupling must ramp back in, not step\n"
                                                  << r.dump();

  const json& v = sc["vr_server_kill"];
  EXPECT_EQ(v["scene_state_at_loss"].get<double>(), 2.0) << "the loss must hit while drilling";
  EXPECT_GT(v["drilled_while_lost_m"].get<double>(), 0.001)
      << "drilling continues on its own depth integration while vr_server is lost";
  EXPECT_GE(v["restart_pickup_ms"].get<double>(), 0.0) << "a restarted vr_server is picked up";
  // One line per loss the node declared and one when it is back. The kill is one loss; a
  // stall of the loaded VM longer than the contact timeout is another (seen: vr_server silent
  // for 101 ms 2.5 s before the kill, lost and back within 52 ms), so the count is not pinned.
  EXPECT_GE(v["contact_losses"].get<int>(), 1) << "the kill was not declared a loss";
  EXPECT_EQ(v["lost_lines"].get<int>(), v["contact_losses"].get<int>()) << "one line per loss";
  EXPECT_EQ(v["back_lines"].get<int>(), v["lost_lines"].get<int>()) << "every loss came back";

  const json& d = sc["duplicate"];
  EXPECT_GE(d["peer_duplicates"].get<int>(), 1);
  EXPECT_EQ(d["ticks_rendered_after_2s"].get<int>(), 0) << "a duplicate must never be rendered";
  EXPECT_GE(d["duplicate_lines"].get<int>(), 1);

  EXPECT_EQ(sc["never"]["warning_lines"].get<int>(), 1);
  CheckReturns(j);
}

TEST(Faults, CycloneDdsPair) { CheckAll(RunBench("cyclonedds", "cyclonedds", 91)); }
TEST(Faults, MixedVendors) { CheckAll(RunBench("fastdds", "cyclonedds", 92)); }
TEST(Faults, FastDdsPairRecouplesWithoutAForceStep) {
  CheckReturns(RunBench("fastdds", "fastdds", 93, kRecoupleScenarios));
}

}  // namespace
