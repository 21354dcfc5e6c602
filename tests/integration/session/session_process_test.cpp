// A training session as processes: the demo (vr_server, trainer model, simulated student,
// eval_logger, session runner); the chain "record a trainer's drilling trial → identify it →
// run it as the trainer with a simulated student"; and the in-silico study's outputs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "../record_table.hpp"
#include "hvt/proc/process.hpp"

namespace {

std::string Bin(const std::string& node) {
  return std::string(HVT_BUILD_DIR) + "/nodes/" + node + "/" + node;
}

std::string TempDir() {
  char tmpl[] = "/tmp/hvt_session_test.XXXXXX";
  return mkdtemp(tmpl);
}

using hvt::testing::ReadCsv;
using hvt::testing::Table;

int RunProcess(const std::vector<std::string>& args, const std::string& log, double timeout_s) {
  hvt::proc::Child c = hvt::proc::Spawn(args, log);
  return hvt::proc::WaitFor(c, timeout_s);
}

TEST(Demo, RunsATrainingSessionAndPrintsEveryTrialsSkillAndDistance) {
  const std::string d = TempDir();
  const int rc = RunProcess({"/usr/bin/env", "HVT_BUILD_DIR=" + std::string(HVT_BUILD_DIR), "bash",
                             std::string(HVT_SOURCE_DIR) + "/launch-scripts/demo", "--no-build",
                             "--trials", "3", "--out", d},
                            d + "/demo.log", 240);
  const std::string out = hvt::proc::ReadFile(d + "/demo.log");
  ASSERT_EQ(rc, 0) << out;
  for (int n = 1; n <= 3; ++n) {
    const std::regex line("trial +" + std::to_string(n) +
                          " +training +fvl_model +L = +[0-9.]+ %  D_ts = [0-9.]+ ");
    EXPECT_TRUE(std::regex_search(out, line)) << "trial " << n << ":\n" << out;
  }
  EXPECT_NE(out.find("demo: database " + d + "/session.db"), std::string::npos) << out;
  EXPECT_NE(hvt::proc::ReadFile(d + "/report/report.md").find("trial"), std::string::npos);
  // The trainer model drove the trainer's display: its record moves along the drill axis.
  const Table t = ReadCsv(d + "/trainer.csv");
  double z_max = 0;
  for (std::size_t i = 0; i < t.rows.size(); ++i) z_max = std::max(z_max, t.at(i, "z"));
  EXPECT_GT(z_max, 0.021) << "the model never reached the bone (its surface is at 2 cm)";

  // Every trial is a real trial, read from what the logger stored: it starts in free space at
  // depth 0 (the tool out of the bone and at rest), the collision comes later, and no trial is
  // a stub of the first (trials after the first once started 25 mm inside the bone and lasted
  // 2.7 s against 6.4 s).
  ASSERT_EQ(RunProcess({Bin("eval_logger"), "export", "--db", d + "/session.db", "--user",
                        "student", "--format", "csv", "--out", d + "/export"},
                       d + "/export.log", 60),
            0)
      << hvt::proc::ReadFile(d + "/export.log");
  const Table trials = ReadCsv(d + "/export/trial.csv");
  const Table states = ReadCsv(d + "/export/haptic_state.csv");
  ASSERT_EQ(trials.rows.size(), 3u) << hvt::proc::ReadFile(d + "/export/trial.csv");
  const double first_s = (trials.at(0, "stop_ns") - trials.at(0, "start_ns")) * 1e-9;
  for (std::size_t i = 0; i < trials.rows.size(); ++i) {
    const int n = static_cast<int>(trials.at(i, "trial"));
    const double start = trials.at(i, "start_ns"), stop = trials.at(i, "stop_ns");
    EXPECT_GT(trials.at(i, "T_simstart"), 0.2) << "trial " << n << " began in contact";
    EXPECT_GE((stop - start) * 1e-9, 0.5 * first_s) << "trial " << n << " is a stub";
    // Its first 20 stored samples (20 ms at 1 kHz, far before T_simstart > 0.2 s): in free
    // space at depth 0. Counted by rows, not by a time window (the logger's trial start is
    // derived from the node's clock; a window's row count depends on the machine's load).
    int first = 0;
    for (std::size_t r = 0; r < states.rows.size() && first < 20; ++r) {
      const double t = states.at(r, "send_ns");
      if (t < start || t > stop) continue;
      ++first;
      EXPECT_EQ(states.at(r, "scene_state"), 0) << "trial " << n << " at " << (t - start) * 1e-9;
      EXPECT_EQ(states.at(r, "progress"), 0) << "trial " << n << " at " << (t - start) * 1e-9;
    }
    EXPECT_EQ(first, 20) << "trial " << n << ": its first samples were not stored";
  }
}

// The console's `start` names its users: sent before the student's node exists, it waits for
// him and the trial starts; for a user who never comes it is refused in one line, no trial.
TEST(Console, AStartWaitsForALateUserAndIsRefusedForOneWhoNeverComes) {
  const std::string d = TempDir();
  const std::string domain = std::to_string(180 + (getpid() + 17) % 40);
  std::ofstream(d + "/script.txt") << "start 1 student\nwait_event trial_start 20 student\n"
                                      "start 2 student ghost\nshutdown\nquit\n";
  hvt::proc::Child console =
      hvt::proc::Spawn({"/bin/sh", "-c",
                        Bin("trainer_console") + " --no-http --dds cyclonedds --domain " + domain +
                            " --start-wait 15 < " + d + "/script.txt"},
                       d + "/console.log");
  // The student's node starts only once the console says it waits for him: he is late.
  for (int i = 0; i < 600; ++i) {
    if (hvt::proc::ReadFile(d + "/console.log").find("start 1: waiting for 'student'") !=
        std::string::npos) {
      break;
    }
    usleep(50'000);
  }
  ASSERT_NE(hvt::proc::ReadFile(d + "/console.log").find("start 1: waiting for 'student'"),
            std::string::npos)
      << hvt::proc::ReadFile(d + "/console.log");
  hvt::proc::Child node = hvt::proc::Spawn({Bin("haptic_node"),
                                            "--user",
                                            "student",
                                            "--role",
                                            "student",
                                            "--scene",
                                            "none",
                                            "--operator",
                                            "idle",
                                            "--session",
                                            "--sound",
                                            "off",
                                            "--duration",
                                            "150",
                                            "--record",
                                            d + "/student.csv",
                                            "--quiet",
                                            "--dds",
                                            "cyclonedds",
                                            "--domain",
                                            domain},
                                           d + "/student.log");
  EXPECT_EQ(hvt::proc::WaitFor(node, 170), 0) << hvt::proc::ReadFile(d + "/student.log");
  EXPECT_EQ(hvt::proc::WaitFor(console, 10), 2) << "the refused start is the script's error";
  const std::string out = hvt::proc::ReadFile(d + "/console.log");
  EXPECT_EQ(out.find("timeout"), std::string::npos) << out;
  EXPECT_NE(out.find("student         trial 1   trial_start"), std::string::npos) << out;
  // One line, naming the user who never came; the present student is not named.
  std::istringstream lines(out);
  int refused = 0;
  for (std::string l; std::getline(lines, l);) {
    if (l.rfind("refused:", 0) != 0) continue;
    ++refused;
    EXPECT_EQ(l, "refused: start 2: no HapticState from 'ghost' within 15 s (--start-wait)");
  }
  EXPECT_EQ(refused, 1) << out;
  // Trial 1 ran on the student's node, trial 2 never did.
  const Table t = ReadCsv(d + "/student.csv");
  double trial_max = 0;
  for (std::size_t i = 0; i < t.rows.size(); ++i) trial_max = std::max(trial_max, t.at(i, "trial"));
  EXPECT_EQ(trial_max, 1.0) << "trial 1 started, trial 2 was refused";
}

TEST(Chain, RecordIdentifyAndRunTheModelAsTheTrainerWithASimulatedStudent) {
  const std::string d = TempDir();
  const std::string domain = std::to_string(180 + getpid() % 40);
  const std::vector<std::string> net = {"--dds", "cyclonedds", "--domain", domain};
  auto with = [&](std::vector<std::string> a, const std::vector<std::string>& more) {
    a.insert(a.end(), more.begin(), more.end());
    return a;
  };
  auto script = [&](const std::string& name, const std::string& text) {
    std::ofstream(d + "/" + name) << text;
    return hvt::proc::Spawn({"/bin/sh", "-c",
                             Bin("trainer_console") + " --no-http --dds cyclonedds --domain " +
                                 domain + " < " + d + "/" + name},
                            d + "/" + name + ".log");
  };
  // 1. Record a (simulated) trainer's drilling trial.
  {
    hvt::proc::Child console =
        script("record.txt", "start 1 trainer\nwait_event sim_stop 30\nstop\nquit\n");
    hvt::proc::Child vr = hvt::proc::Spawn(
        with({Bin("vr_server"), "--duration", "16", "--quiet"}, net), d + "/vr1.log");
    usleep(1'000'000);
    ASSERT_EQ(
        RunProcess(with({Bin("haptic_node"), "--user", "trainer", "--role", "trainer", "--scene",
                         "drilling", "--operator", "trainer:seed=3", "--session", "--sound", "off",
                         "--duration", "13", "--record", d + "/trainer_trial.csv", "--quiet"},
                        net),
                   d + "/record.log", 40),
        0)
        << hvt::proc::ReadFile(d + "/record.log");
    hvt::proc::WaitFor(console, 30);
    hvt::proc::WaitFor(vr, 30);
  }
  // 2. Identify it as it is: the record's trial, its task axis.
  ASSERT_EQ(
      RunProcess({Bin("skillid"), "identify", "--record", d + "/trainer_trial.csv", "--method",
                  "wkm", "--states", "4", "--regressors", "xdd,xd,x,1", "--neighbors", "40",
                  "--time", "ticks", "--out", d + "/model.json", "--quiet"},
                 d + "/identify.log", 120),
      0)
      << hvt::proc::ReadFile(d + "/identify.log");
  const double id_mae =
      nlohmann::json::parse(hvt::proc::ReadFile(d + "/model.json"))["mean_abs_error"];
  ASSERT_EQ(RunProcess({Bin("skillid"), "report", "--model", d + "/model.json", "--record",
                        d + "/trainer_trial.csv", "--time", "ticks"},
                       d + "/report.log", 60),
            0);
  {
    // The forward run integrating the velocity, as the node does, reproduces the trial's force
    // within 3× the identification's error.
    const std::string rep = hvt::proc::ReadFile(d + "/report.log");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(
        rep, m, std::regex("integrating the velocity [^:]*: mean \\|e\\| = ([0-9.e-]+)")))
        << rep;
    EXPECT_LE(std::stod(m[1]), 3.0 * id_mae) << rep;
  }
  // 3. The model as the trainer (FVL-model pause/play) with a simulated student. The trial
  // lasts until both reached the end point (the model waits in its pauses; after the student's
  // end point nothing corrects him and the model plays on), then the console ends the nodes;
  // their --duration is only the bound.
  hvt::proc::Child console = script("train.txt",
                                    "start 1 trainer student\nwait_event sim_stop 55 "
                                    "student\nwait_event sim_stop 30 trainer\nstop\nwait "
                                    "1\nshutdown\nquit\n");
  hvt::proc::Child vr = hvt::proc::Spawn(
      with({Bin("vr_server"), "--duration", "70", "--quiet"}, net), d + "/vr2.log");
  usleep(1'000'000);
  auto node = [&](const std::string& user, const std::vector<std::string>& extra) {
    return hvt::proc::Spawn(
        with(with({Bin("haptic_node"), "--user", user, "--scene", "drilling", "--strategy",
                   "fvl_model", "--session", "--sound", "off", "--duration", "62", "--warmup-ticks",
                   "2000", "--record", d + "/" + user + ".csv", "--stats-json",
                   d + "/" + user + ".json", "--quiet"},
                  net),
             extra),
        d + "/" + user + ".log");
  };
  hvt::proc::Child trainer = node(
      "trainer", {"--role", "trainer", "--peer", "student", "--trainer-model", d + "/model.json",
                  "--reference", d + "/trainer_trial.csv", "--accept-non-passive"});
  hvt::proc::Child student = node("student", {"--role", "student", "--peer", "trainer",
                                              "--operator", "student:bias=-8,seed=5"});
  ASSERT_EQ(hvt::proc::WaitFor(trainer, 80), 0) << hvt::proc::ReadFile(d + "/trainer.log");
  ASSERT_EQ(hvt::proc::WaitFor(student, 10), 0) << hvt::proc::ReadFile(d + "/student.log");
  EXPECT_EQ(hvt::proc::WaitFor(console, 10), 0)
      << "a start refused, or an event timed out: " << hvt::proc::ReadFile(d + "/train.txt.log");
  kill(vr.pid, SIGTERM);
  hvt::proc::WaitFor(vr, 10);
  const std::string console_out = hvt::proc::ReadFile(d + "/train.txt.log");
  EXPECT_EQ(console_out.find("timeout"), std::string::npos) << console_out;
  EXPECT_NE(console_out.find("student         trial 1   sim_stop"), std::string::npos)
      << console_out;
  for (const char* u : {"trainer", "student"}) {
    const auto j = nlohmann::json::parse(hvt::proc::ReadFile(d + "/" + u + ".json"));
    EXPECT_EQ(j["loop_allocations"].get<uint64_t>(), 0u)
        << u << ": " << j.value("loop_allocation_sites", nlohmann::json()).dump(1);
  }
  // The model behaves like its recording: on its own clock (ticks it ran, pauses excluded) it
  // starts drilling and reaches the end point within 20 % of the recording's times, with its
  // drilling force within 20 %, and never commands more than 1.3× the recording's largest.
  struct Run {
    double f_max = 0, f_drill = 0;
    int drill_start = -1, end_point = -1;
  };
  auto run_of = [](const Table& t) {
    Run r;
    int ran = 0, drilling = 0;
    for (std::size_t i = 0; i < t.rows.size(); ++i) {
      if (t.at(i, "trial_running") != 1) continue;
      if (r.end_point < 0) r.f_max = std::max(r.f_max, std::abs(t.at(i, "fz")));
      if (t.at(i, "paused") != 1) ++ran;
      const int ev = static_cast<int>(t.at(i, "events"));
      if ((ev & 2) != 0 && r.drill_start < 0) r.drill_start = ran;
      if ((ev & 4) != 0 && r.end_point < 0) r.end_point = ran;
      if (r.drill_start >= 0 && r.end_point < 0) {
        r.f_drill += t.at(i, "fz");
        ++drilling;
      }
    }
    if (drilling > 0) r.f_drill /= drilling;
    return r;
  };
  const Table t = ReadCsv(d + "/trainer.csv"), s = ReadCsv(d + "/student.csv");
  const Run rec = run_of(ReadCsv(d + "/trainer_trial.csv")), model = run_of(t);
  ASSERT_GT(rec.end_point, 0) << "the recorded trainer reached the end point";
  ASSERT_GT(model.end_point, 0) << "the model reached the end point";
  EXPECT_LE(model.f_max, 1.3 * rec.f_max) << "recorded max " << rec.f_max << " N";
  EXPECT_NEAR(model.drill_start, rec.drill_start, 0.2 * rec.drill_start);
  EXPECT_NEAR(model.end_point, rec.end_point, 0.2 * rec.end_point);
  EXPECT_NEAR(model.f_drill, rec.f_drill, 0.2 * rec.f_drill);
  // The student's node saw pause/play and applied the correction T_c while the model waited.
  int paused = 0;
  double corr = 0;
  for (std::size_t i = 0; i < s.rows.size(); ++i) {
    if (s.at(i, "trial_running") != 1 || s.at(i, "paused") != 1) continue;
    ++paused;
    corr = std::max(corr, std::abs(s.at(i, "corr_z")));
  }
  EXPECT_GT(paused, 10) << "no pause in the trial";
  EXPECT_GT(corr, 0.0) << "no correction while paused";
}

// A trial starts only from the task's start state: a student whose hand pushes the drill into
// the bone from the start (a constant 40 N, never withdrawing) is never started into a trial;
// the runner says who and why, and nothing is scored.
TEST(SessionRun, RefusesATrialWhileTheStudentsToolIsNotOutOfTheBoneAndAtRest) {
  const std::string d = TempDir();
  const std::string domain = std::to_string(140 + getpid() % 30);
  const std::vector<std::string> net = {"--dds", "cyclonedds", "--domain", domain};
  auto with = [&](std::vector<std::string> a) {
    a.insert(a.end(), net.begin(), net.end());
    return a;
  };
  hvt::proc::Child vr =
      hvt::proc::Spawn(with({Bin("vr_server"), "--duration", "60", "--quiet"}), d + "/vr.log");
  usleep(1'000'000);
  hvt::proc::Child student = hvt::proc::Spawn(
      with({Bin("haptic_node"), "--user", "student", "--scene", "drilling", "--operator",
            "force:force=40,ramp=0.3", "--session", "--sound", "off", "--duration", "60"}),
      d + "/student.log");
  const int rc = RunProcess(with({Bin("session"), "run", "--protocol", "control", "--trials", "2",
                                  "--start-timeout", "2"}),
                            d + "/session.log", 60);
  const std::string out = hvt::proc::ReadFile(d + "/session.log");
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("session: trial 1 not started: student's tool is not out of contact and at "
                     "rest after 2 s: "),
            std::string::npos)
      << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  for (hvt::proc::Child* c : {&student, &vr}) {
    kill(c->pid, SIGINT);
    hvt::proc::WaitFor(*c, 15);
  }
  const std::string node = hvt::proc::ReadFile(d + "/student.log");
  EXPECT_EQ(node.find("trial 1 started"), std::string::npos) << "no start was sent:\n" << node;
}

/// results.csv of the study as rows of named text cells.
std::vector<std::map<std::string, std::string>> ReadStudyRows(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::vector<std::string> head;
  std::getline(f, line);
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) head.push_back(c);
  }
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::map<std::string, std::string> row;
    std::size_t i = 0;
    for (std::string c; std::getline(ss, c, ',') && i < head.size(); ++i) row[head[i]] = c;
    if (i == head.size() - 1 && !line.empty() && line.back() == ',') row[head[i++]] = "";
    if (i == head.size()) rows.push_back(row);
  }
  return rows;
}

TEST(Study, WritesTheTablesPicturesAndBenchKeysOfEveryGroupWithRealTrials) {
  const std::string d = TempDir();
  const std::vector<std::string> groups = {"control", "hvo-model", "hvo", "hvo-nocue"};
  ASSERT_EQ(RunProcess({Bin("session"), "study", "--groups", "control,hvo-model,hvo,hvo-nocue",
                        "--students", "2", "--max-trials", "4", "--seed", "7", "--out", d},
                       d + "/study.log", 180),
            0)
      << hvt::proc::ReadFile(d + "/study.log");
  const auto rows = ReadStudyRows(d + "/results.csv");
  ASSERT_EQ(rows.size(), 4u * 2u * 4u);  // groups × students × trials (4 < the earliest stop)
  for (const auto& r : rows) {
    const int trial = std::stoi(r.at("trial"));
    const std::string where =
        r.at("group") + " student " + r.at("student") + " trial " + r.at("trial");
    EXPECT_EQ(r.at("phase"), trial <= 3 ? "pre" : "training") << where;  // the study protocol
    // Every trial is real: it starts from the start state (out of contact, at rest), the
    // student meets the bone after the approach, not at t = 0, and drills.
    ASSERT_FALSE(r.at("T_simstart_s").empty()) << where;
    EXPECT_GT(std::stod(r.at("T_simstart_s")), 0.2) << where;
    EXPECT_GT(std::stod(r.at("duration_s")), std::stod(r.at("T_simstart_s")) + 1.0) << where;
    if (trial >= 2) {
      EXPECT_GE(std::stod(r.at("start_wait_s")), 0.2) << where;  // rest ≥ 0.2 s
    }
    // HVO's trainer speaks through the cue path in its training trial; without cues he
    // does not; nobody else does.
    const int cues = std::stoi(r.at("cues"));
    if (r.at("group") == "hvo" && trial == 4) {
      EXPECT_GT(cues, 0) << where;
    } else if (r.at("group") != "hvo-model") {
      EXPECT_EQ(cues, 0) << where;
    }
  }
  for (const char* f : {"summary.md", "summary.csv", "dts_per_trial.svg", "trials_to_criterion.svg",
                        "force_control.svg", "force_hvo-model.svg"}) {
    EXPECT_NE(hvt::proc::ReadFile(d + "/" + f).size(), 0u) << f;
  }
  // The bench keys, nested objects.
  const auto j = nlohmann::json::parse(hvt::proc::ReadFile(d + "/study.json"));
  for (const auto& g : groups) {
    const auto& t = j.at("study").at(g).at("trials_to_criterion");
    for (const char* k : {"median", "ci95_low", "ci95_high"}) {
      ASSERT_TRUE(t.at(k).is_number()) << g << " " << k;
    }
    EXPECT_LE(t.at("ci95_low").get<double>(), t.at("median").get<double>()) << g;
    EXPECT_GE(t.at("ci95_high").get<double>(), t.at("median").get<double>()) << g;
    EXPECT_DOUBLE_EQ(t.at("median").get<double>(), 5.0) << g;  // never reached in 4: censored
    for (const char* n : {"1", "4"}) {
      EXPECT_TRUE(j["study"][g]["L_at_trial"][n]["median"].is_number()) << g << " " << n;
    }
  }
  EXPECT_TRUE(j.at("study").at("ablation").at("hvo").at("delta_trials").is_number());
  EXPECT_GT(j.at("study").at("checks").at("min_T_simstart_s_trial2plus").get<double>(), 0.2);
  EXPECT_EQ(
      RunProcess({Bin("session"), "study", "--groups", "lecture", "--out", d}, d + "/bad.log", 30),
      2);
  EXPECT_NE(hvt::proc::ReadFile(d + "/bad.log").find("accepted: control"), std::string::npos);
  EXPECT_EQ(RunProcess({Bin("session"), "study", "--learner", "bayes", "--out", d},
                       d + "/bad_learner.log", 30),
            2);
  EXPECT_NE(hvt::proc::ReadFile(d + "/bad_learner.log").find("emken"), std::string::npos);
}

struct Refusal {
  const char* name;
  std::vector<std::string> args;  // DIR = a fresh folder of this case, BIN/ = the build's nodes
  const char* must_mention;
  const char* must_not_exist;  // under DIR, after the refusal ("" = nothing to check)
};
void PrintTo(const Refusal& r, std::ostream* os) { *os << r.name; }

class Refusals : public ::testing::TestWithParam<Refusal> {};

// Every refusal is one line and exit code 2, and creates nothing (item 5 of the hardening).
TEST_P(Refusals, OneLineExitCode2AndNothingCreated) {
  const std::string d = TempDir();
  std::ofstream(d + "/a_file") << "x\n";
  std::ofstream(d + "/bad_model.json") << "{\"format\": \xff}\n";
  std::vector<std::string> argv;
  for (std::string a : GetParam().args) {
    for (const char* key : {"DIR", "BIN/"}) {
      const auto at = a.find(key);
      if (at == std::string::npos) continue;
      a.replace(at, std::strlen(key),
                std::string(key) == "DIR" ? d : std::string(HVT_BUILD_DIR) + "/nodes/");
    }
    argv.push_back(a);
  }
  const int rc = RunProcess(argv, d + "/out.log", 60);
  const std::string out = hvt::proc::ReadFile(d + "/out.log");
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find(GetParam().must_mention), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  if (*GetParam().must_not_exist != '\0') {
    const std::string p = d + "/" + GetParam().must_not_exist;
    EXPECT_NE(access(p.c_str(), F_OK), 0) << p << " was created";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cli, Refusals,
    ::testing::Values(
        Refusal{"StudyMissingModel",
                {"BIN/session/session", "study", "--trainer-model", "/nonexistent.json", "--out",
                 "DIR/new"},
                "/nonexistent.json",
                "new"},
        Refusal{"StudyMalformedModel",
                {"BIN/session/session", "study", "--trainer-model", "DIR/bad_model.json", "--out",
                 "DIR/new"},
                "bad_model.json",
                "new"},
        Refusal{"StudyNegativeSeed",
                {"BIN/session/session", "study", "--seed", "-5", "--out", "DIR/new"},
                "--seed",
                "new"},
        Refusal{"StudyOutIsAFile",
                {"BIN/session/session", "study", "--out", "DIR/a_file"},
                "is not a folder",
                ""},
        Refusal{"StudyOutInAMissingFolder",
                {"BIN/session/session", "study", "--out", "DIR/missing/new"},
                "does not exist",
                "missing"},
        Refusal{"RunBadTrainerName",
                {"BIN/session/session", "run", "--trainer", "tr ainer"},
                "--trainer",
                ""},
        Refusal{"RunZeroTrials", {"BIN/session/session", "run", "--trials", "0"}, "--trials", ""},
        Refusal{"RunBadStudentName",
                {"BIN/session/session", "run", "--student", "st\xffudent"},
                "--student",
                ""},
        Refusal{"FaultBenchMissingWorkdir",
                {"BIN/fault_bench/fault_bench", "--workdir", "/nonexistent/dir"},
                "--workdir",
                ""},
        Refusal{"VrServerBadBind",
                {"BIN/vr_server/vr_server", "--http", "0", "--http-bind", "999.1.1.1"},
                "--http-bind",
                ""},
        Refusal{"ConsoleBadBind",
                {"BIN/trainer_console/trainer_console", "--http", "0", "--http-bind", "999.1.1.1"},
                "--http-bind",
                ""}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
