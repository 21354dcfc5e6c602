// Training strategies across processes: vr_server, a trainer's and a student's haptic_node
// (simulated trainer and student on simulated displays) and trainer_console's terminal mode
// driving the trial, on both vendors and a mixed pair. Each test reads the nodes' records and
// checks what the strategy does to the forces, in the simulation's own time (record rows),
// never in wall-clock time.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../record_table.hpp"
#include "hvt/proc/process.hpp"
#include "hvt/training/strategy.hpp"

namespace {

using nlohmann::json;

using hvt::testing::ReadCsv;
using hvt::testing::Table;

int StrategyIndex(const std::string& name) {
  const auto& n = hvt::training::StrategyNames();
  return static_cast<int>(std::find(n.begin(), n.end(), name) - n.begin());
}

struct SessionRun {
  std::string dir;
  Table student, trainer;
  json student_stats, trainer_stats;
  std::string console_out;
};

struct Options {
  std::string strategy;
  std::string trainer_dds = "cyclonedds", student_dds = "cyclonedds";
  std::string script;  // console lines
  std::vector<std::string> trainer_extra, student_extra;
  double duration_s = 11.5;
};

SessionRun RunSession(const Options& o) {
  SessionRun r;
  char tmpl[] = "/tmp/hvt_training.XXXXXX";
  r.dir = mkdtemp(tmpl);
  const std::string domain = std::to_string(100 + getpid() % 40);
  const std::string d = r.dir;
  // The console first: every participant that joins after the loops' allocation counters are
  // armed costs Cyclone a few allocations in the next write (README "The 1 kHz thread").
  { std::ofstream(d + "/script.txt") << o.script; }
  hvt::proc::Child console =
      hvt::proc::Spawn({"/bin/sh", "-c",
                        std::string(HVT_CONSOLE) + " --no-http --dds " + o.student_dds +
                            " --domain " + domain + " < " + d + "/script.txt"},
                       d + "/console.log");
  hvt::proc::Child server =
      hvt::proc::Spawn({HVT_VR_SERVER, "--dds", "cyclonedds", "--domain", domain, "--duration",
                        std::to_string(o.duration_s + 6)},
                       d + "/vr.log");
  usleep(1'000'000);  // BVH build
  auto node = [&](const std::string& user, const std::string& role, const std::string& peer,
                  const std::string& dds, const std::string& op,
                  const std::vector<std::string>& extra) {
    std::vector<std::string> a = {HVT_HAPTIC_NODE,
                                  "--user",
                                  user,
                                  "--role",
                                  role,
                                  "--peer",
                                  peer,
                                  "--dds",
                                  dds,
                                  "--domain",
                                  domain,
                                  "--scene",
                                  "drilling",
                                  "--strategy",
                                  o.strategy,
                                  "--duration",
                                  std::to_string(o.duration_s),
                                  "--record",
                                  d + "/" + user + ".csv",
                                  "--stats-json",
                                  d + "/" + user + ".json",
                                  "--session",
                                  "--sound",
                                  "off",
                                  "--warmup-ticks",
                                  "3000",
                                  "--quiet"};
    if (!op.empty()) a.insert(a.end(), {"--operator", op});
    a.insert(a.end(), extra.begin(), extra.end());
    return hvt::proc::Spawn(a, d + "/" + user + ".log");
  };
  hvt::proc::Child trainer = node("trainer", "trainer", "student", o.trainer_dds,
                                  o.trainer_extra.empty() ? "trainer:seed=3" : "", o.trainer_extra);
  hvt::proc::Child student = node("student", "student", "trainer", o.student_dds,
                                  "student:bias=-8,seed=5", o.student_extra);
  EXPECT_EQ(hvt::proc::WaitFor(student, o.duration_s + 40), 0)
      << hvt::proc::ReadFile(d + "/student.log");
  EXPECT_EQ(hvt::proc::WaitFor(trainer, o.duration_s + 40), 0)
      << hvt::proc::ReadFile(d + "/trainer.log");
  hvt::proc::WaitFor(console, 30);
  kill(server.pid, SIGTERM);  // the nodes are done (a shutdown may end them before its bound)
  hvt::proc::WaitFor(server, 30);
  r.console_out = hvt::proc::ReadFile(d + "/console.log");
  r.student = ReadCsv(d + "/student.csv");
  r.trainer = ReadCsv(d + "/trainer.csv");
  r.student_stats = json::parse(hvt::proc::ReadFile(d + "/student.json"));
  r.trainer_stats = json::parse(hvt::proc::ReadFile(d + "/trainer.json"));
  return r;
}

// The longest a console's `start` waits for every tool out of contact and at rest (its
// --rest-wait default) [s].
constexpr double kRestWait = 30;

const char* kTrialScript =
    "wait 4\n"
    "start 1\n"
    "wait 6\n"
    "stop\n"
    "quit\n";

// What a failing test prints: where the run's files are, the console's lines, and the
// nodes' loss and timing figures (a failure on a loaded CI machine must explain itself).
std::string Diag(const SessionRun& r) {
  std::ostringstream o;
  o << "\nrun directory: " << r.dir << "\nconsole:\n" << r.console_out;
  for (const auto* s : {&r.student_stats, &r.trainer_stats}) {
    if (!s->is_object()) continue;
    o << s->value("user", std::string("?")) << ": peer_losses " << s->value("peer_losses", 0)
      << ", missed_deadlines " << s->value("missed_deadlines", 0) << ", loop_allocations "
      << s->value("loop_allocations", 0) << ", stale " << s->value("stale", 0) << "\n";
    if (s->contains("loop_allocation_sites")) {
      for (const auto& site : (*s)["loop_allocation_sites"]) {
        o << "  allocation at " << site.get<std::string>() << "\n";
      }
    }
  }
  return o.str();
}

// Rows of the running trial with a live peer, away from the switching blend.
std::vector<std::size_t> Live(const Table& t, int strategy) {
  std::vector<std::size_t> r;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    if (t.at(i, "trial_running") == 1 && t.at(i, "peer_valid") == 1 && t.at(i, "peer_gain") == 1 &&
        static_cast<int>(t.at(i, "strategy")) == strategy) {
      r.push_back(i);
    }
  }
  return r;
}

void ExpectNoLoopAllocation(const SessionRun& r) {
  EXPECT_EQ(r.student_stats["loop_allocations"].get<uint64_t>(), 0u)
      << "student loop allocated" << Diag(r);
  EXPECT_EQ(r.trainer_stats["loop_allocations"].get<uint64_t>(), 0u)
      << "trainer loop allocated" << Diag(r);
}

struct Pair {
  const char* trainer;
  const char* student;
};
class Strategies : public ::testing::TestWithParam<Pair> {};

// HVO: the trainer's display renders the student's force (f_e = f_s, thesis §4.2.2).
void CheckHvo(const SessionRun& r) {
  SCOPED_TRACE("hvo");
  const auto live = Live(r.trainer, StrategyIndex("hvo"));
  ASSERT_GT(live.size(), 2000u) << Diag(r);
  double err = 0, peak = 0;
  int n = 0;
  for (std::size_t i : live) {
    const double f_s = r.trainer.at(i, "peer_fz");
    if (f_s < 5.0) continue;
    err += std::abs(r.trainer.at(i, "fdz") + f_s);  // rendered against the hand: f_d = −f_s
    peak = std::max(peak, f_s);
    ++n;
  }
  ASSERT_GT(n, 1000) << "the student never pushed" << Diag(r);
  EXPECT_GT(peak, 20.0) << Diag(r);
  EXPECT_LT(err / n, 0.5) << "mean |f_d + f_s| on the trainer's display [N]" << Diag(r);
  // He warns as the thesis's trainer does (§4.3.5): the student (bias −8 N, plan 32.5 N) is
  // beyond −3 N of the band centre, is told "apply larger force" by the trainer's node and
  // hears it (Cue message).
  int larger = 0, heard = 0;
  for (std::size_t i : live) larger += r.trainer.at(i, "cue_sent") == 1 ? 1 : 0;
  for (std::size_t i : Live(r.student, StrategyIndex("hvo"))) {
    heard += r.student.at(i, "cue_heard") != 0 ? 1 : 0;
  }
  EXPECT_GT(larger, 0) << "the trainer never said 'apply larger force'" << Diag(r);
  EXPECT_GT(heard, 0) << "no cue reached the student" << Diag(r);
}

// FD v1: the student's display renders the trainer's force; the student sees the avatar.
// The student's display renders the trainer's force f_t (FD v1, FD-model): over the live rows
// where f_t ≥ 5 N (at least `min_rows`), |f_d + f_t| is below 0.5 N on average and f_t peaks
// above `min_peak_N`.
void ExpectStudentRendersTrainersForce(const SessionRun& r, const char* strategy, int min_rows,
                                       double min_peak_N, const char* who) {
  const auto live = Live(r.student, StrategyIndex(strategy));
  ASSERT_GT(live.size(), 2000u) << Diag(r);
  double err = 0, peak = 0;
  int n = 0;
  for (std::size_t i : live) {
    const double f_t = r.student.at(i, "peer_fz");
    if (f_t < 5.0) continue;
    err += std::abs(r.student.at(i, "fdz") + f_t);
    peak = std::max(peak, f_t);
    ++n;
  }
  ASSERT_GT(n, min_rows) << who << " never pushed" << Diag(r);
  EXPECT_GT(peak, min_peak_N) << Diag(r);
  EXPECT_LT(err / n, 0.5) << "mean |f_d + f_t| on the student's display [N]" << Diag(r);
}

void CheckFd1(const SessionRun& r) {
  SCOPED_TRACE("fd1");
  // The skilled trainer pushes in the 37–44 N band.
  ExpectStudentRendersTrainersForce(r, "fd1", 1000, 30.0, "the trainer");
}

// The trainer's position where the strategy measures Δy from: the peer position the loop held
// when the trial started (the first row of the trial), not the first live row. After a peer
// loss the coupling ramps back in over hundreds of ms, and a trial started during that ramp has
// its first live row later, with the trainer already moved (9.4 mm once, on a loaded machine).
double PeerYAtTrialStart(const Table& t, int strategy) {
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    if (t.at(i, "trial_running") == 1 && static_cast<int>(t.at(i, "strategy")) == strategy) {
      return t.at(i, "peer_y");
    }
  }
  ADD_FAILURE() << "no row of a trial with strategy " << strategy;
  return 0.0;
}

// FD v2: f_s,ref = f0 + β·Δy, Δy the trainer's displacement across the task axis.
void CheckFd2(const SessionRun& r) {
  SCOPED_TRACE("fd2");
  const auto live = Live(r.student, StrategyIndex("fd2"));
  ASSERT_GT(live.size(), 2000u) << Diag(r);
  const hvt::training::StrategyParams p;
  const double y0 = PeerYAtTrialStart(r.student, StrategyIndex("fd2"));
  double err = 0, dy_max = 0;
  for (std::size_t i : live) {
    const double dy = r.student.at(i, "peer_y") - y0;
    dy_max = std::max(dy_max, std::abs(dy));
    err += std::abs(-r.student.at(i, "fdz") - (p.f0_N + p.beta_N_per_m * dy));
  }
  EXPECT_LT(err / live.size(), 0.5) << "mean |f_d − (f0 + β·Δy)| [N]" << Diag(r);
  EXPECT_GT(dy_max, 0.002) << "the trainer never showed a correction" << Diag(r);
}

// FVL: the student's velocity reference shifts by v_c = γ·Δy (drilling is admittance).
void CheckFvl(const SessionRun& r) {
  SCOPED_TRACE("fvl");
  const auto live = Live(r.student, StrategyIndex("fvl"));
  ASSERT_GT(live.size(), 2000u) << Diag(r);
  const hvt::training::StrategyParams p;
  const double y0 = PeerYAtTrialStart(r.student, StrategyIndex("fvl"));
  // While drilling (admittance) v_c = γ·Δy [m/s]; in free space (impedance) f_c = γ_f·Δy [N].
  double err = 0, corr_max = 0;
  int n = 0;
  for (std::size_t i : live) {
    if (r.student.at(i, "causality") != 1) continue;
    const double dy = r.student.at(i, "peer_y") - y0;
    err += std::abs(r.student.at(i, "corr_z") - p.gamma_per_s * dy);
    corr_max = std::max(corr_max, std::abs(r.student.at(i, "corr_z")));
    ++n;
  }
  ASSERT_GT(n, 1000) << "the student never drilled" << Diag(r);
  EXPECT_LT(err / n, 2e-4) << "mean |v_c − γ·Δy| [m/s] (Δy from the trial start)" << Diag(r);
  EXPECT_GT(corr_max, 2e-4) << "no correction reached the student" << Diag(r);
}

// The four multi-user strategies of thesis §4.2, one trial each in one session (the console
// switches the strategy between trials), so each vendor pair starts its processes once.
TEST_P(Strategies, HvoFd1FvlFd2OneTrialEachInOneSession) {
  Options o;
  o.strategy = "control";
  o.trainer_dds = GetParam().trainer;
  o.student_dds = GetParam().student;
  o.script = "wait 4\n";
  for (const char* name : {"hvo", "fd1", "fvl", "fd2"}) {
    o.script += std::string("strategy ") + name + "\nwait 1\nstart\nwait 6\nstop\nwait 1.5\n";
  }
  // Each later start waits until both people have withdrawn and rest (the console's start
  // gate, at most kRestWait); the nodes' --duration is only the bound, shutdown ends them.
  o.script += "shutdown\nquit\n";
  o.duration_s = 4 + 4 * 8.5 + 3 * kRestWait + 1;
  const SessionRun r = RunSession(o);
  ExpectNoLoopAllocation(r);
  CheckHvo(r);
  CheckFd1(r);
  CheckFvl(r);
  CheckFd2(r);
}

INSTANTIATE_TEST_SUITE_P(VendorMatrix, Strategies,
                         ::testing::Values(Pair{"cyclonedds", "cyclonedds"},
                                           Pair{"fastdds", "fastdds"},
                                           Pair{"fastdds", "cyclonedds"}),
                         [](const auto& info) {
                           return std::string(info.param.trainer) + "_" + info.param.student;
                         });

// The identified trainer model as the trainer (--trainer-model, the shipped drilling model).
std::vector<std::string> ModelTrainer() {
  const std::string m = std::string(HVT_SOURCE_DIR) + "/common/protocols/training/models/";
  return {"--trainer-model", m + "drilling_trainer.json", "--reference",
          m + "drilling_trainer_reference.csv", "--accept-non-passive"};
}

// HVO-model: the model's node sends "apply larger / less force" by f_t − f_s; the student's
// node hears it (recorded as cue_heard).
TEST(ModelStrategies, HvoModelTheStudentHearsTheModelsCues) {
  Options o;
  o.strategy = "hvo_model";
  o.trainer_extra = ModelTrainer();
  o.script = kTrialScript;
  const SessionRun r = RunSession(o);
  ExpectNoLoopAllocation(r);
  int heard = 0, sent = 0;
  for (std::size_t i = 0; i < r.student.rows.size(); ++i) {
    if (r.student.at(i, "trial_running") == 1 && r.student.at(i, "cue_heard") != 0) ++heard;
  }
  for (std::size_t i = 0; i < r.trainer.rows.size(); ++i) {
    if (r.trainer.at(i, "cue_sent") != 0) ++sent;
  }
  EXPECT_GT(sent, 0) << "the model never sent a cue" << Diag(r);
  EXPECT_GT(heard, 0) << "no cue reached the student" << Diag(r);
  EXPECT_GT(r.trainer_stats["training"]["cues_sent"].get<uint64_t>(), 0u);
  EXPECT_GT(r.student_stats["training"]["cues_heard"].get<uint64_t>(), 0u);
}

// FD-model: the model performs; the student's display renders f_t (the model's force).
TEST(ModelStrategies, FdModelTheStudentFeelsTheModelsForce) {
  Options o;
  o.strategy = "fd_model";
  o.trainer_extra = ModelTrainer();
  o.script = kTrialScript;
  const SessionRun r = RunSession(o);
  ExpectNoLoopAllocation(r);
  ExpectStudentRendersTrainersForce(r, "fd_model", 500, 20.0, "the model");
}

// The adaptive trainer (§4.3.5) with the model as the trainer, one trial each in its own
// session (a later trial would wait for the model to leave the bone: the console's start gate).
// HVO-adaptive: the model's node estimates the student's K_p (eq. 4.4) and escalates its cues;
// a student 8 N short of the trainer, beyond much_factor × the 3 N threshold, hears "apply much
// larger force". FVL-adaptive: while paused, the student's correction is γ̄·(f_t − f_s) with
// γ̄/γ = K_p,ref/K_p (eq. 4.5) bounded by adapt_max, as the record's gain_scale says.
TEST(ModelStrategies, AdaptiveTrainerEstimatesKpEscalatesCuesAndScalesTheCorrection) {
  auto run = [](const std::string& name) {
    Options o;
    o.strategy = "control";
    o.trainer_extra = ModelTrainer();
    o.script = "wait 4\nstrategy " + name + "\nwait 1\nstart\nwait 6\nstop\nwait 1.5\nquit\n";
    o.duration_s = 4 + 8.5 + 1;
    const SessionRun r = RunSession(o);
    ExpectNoLoopAllocation(r);
    return r;
  };
  const hvt::training::StrategyParams p;
  {
    const SessionRun r = run("hvo_adaptive");
    SCOPED_TRACE("hvo_adaptive");
    const auto live = Live(r.trainer, StrategyIndex("hvo_adaptive"));
    ASSERT_GT(live.size(), 2000u) << Diag(r);
    int estimated = 0, much = 0;
    for (std::size_t i : live) {
      if (r.trainer.at(i, "kp_estimate") > 0) ++estimated;
      const int cue = static_cast<int>(r.trainer.at(i, "cue_sent"));
      if (cue == hvt::training::kCueApplyMuchLarger || cue == hvt::training::kCueApplyMuchLess) {
        ++much;
      }
    }
    EXPECT_GT(estimated, 0) << "the model's node never estimated K_p" << Diag(r);
    EXPECT_GT(much, 0) << "no escalated cue was sent" << Diag(r);
    int heard_much = 0;
    for (std::size_t i : Live(r.student, StrategyIndex("hvo_adaptive"))) {
      const int cue = static_cast<int>(r.student.at(i, "cue_heard"));
      if (cue == hvt::training::kCueApplyMuchLarger || cue == hvt::training::kCueApplyMuchLess) {
        ++heard_much;
      }
    }
    EXPECT_GT(heard_much, 0) << "no escalated cue reached the student" << Diag(r);
  }
  {
    const SessionRun r = run("fvl_adaptive");
    SCOPED_TRACE("fvl_adaptive");
    const auto live = Live(r.student, StrategyIndex("fvl_adaptive"));
    ASSERT_GT(live.size(), 2000u) << Diag(r);
    int paused = 0, checked = 0;
    double err = 0, scale_min = 1e9, scale_max = 0;
    for (std::size_t i : live) {
      const double scale = r.student.at(i, "gain_scale");
      scale_min = std::min(scale_min, scale);
      scale_max = std::max(scale_max, scale);
      EXPECT_GE(scale, 1.0 / p.adapt_max - 1e-9);
      EXPECT_LE(scale, p.adapt_max + 1e-9);
      if (r.student.at(i, "paused") != 1) continue;
      ++paused;
      if (r.student.at(i, "causality") != 1) continue;  // drilling: velocity correction
      const double e = r.student.at(i, "force_error");
      // eq. 4.3 corrects while |e| ≥ f_tol; inside the play hysteresis the model is still
      // paused but T_c is 0 (common/protocols/training/README.md).
      if (std::abs(e) < p.f_tol_N) continue;
      err += std::abs(r.student.at(i, "corr_z") - scale * p.gamma2_mps_per_N * e);
      ++checked;
    }
    EXPECT_GT(paused, 0) << "the model never paused" << Diag(r);
    if (checked > 0) {
      EXPECT_LT(err / checked, 1e-6) << "mean |T_c − γ̄₂·(f_t − f_s)| [m/s]" << Diag(r);
    }
    EXPECT_GT(scale_max - scale_min, 0.0) << "γ̄/γ never adapted" << Diag(r);
  }
}

// A switch in the middle of a trial, sent by the console: bumpless on the student's display.
TEST(StrategySwitch, MidTrialFromTheConsoleIsBumpless) {
  Options o;
  o.strategy = "control";
  o.script =
      "wait 4\n"
      "start 1\n"
      "wait 4\n"
      "strategy fd2\n"
      "wait 2\n"
      "stop\n"
      "quit\n";
  const SessionRun r = RunSession(o);
  ExpectNoLoopAllocation(r);
  const Table& t = r.student;
  std::size_t sw = 0;
  for (std::size_t i = 1; i < t.rows.size(); ++i) {
    if (t.at(i, "strategy") != t.at(i - 1, "strategy")) {
      sw = i;
      break;
    }
  }
  ASSERT_GT(sw, 100u) << "no strategy switch in the student's record\n" << Diag(r);
  EXPECT_EQ(static_cast<int>(t.at(sw, "strategy")), StrategyIndex("fd2"));
  EXPECT_EQ(t.at(sw, "trial_running"), 1) << "the switch came mid-trial";
  // The force on the hand along the drill axis: what an impedance output renders (−f_d, the
  // hand balances it), or under an admittance output the hand's own force, which the device
  // resists by moving at v(f) (the runner starts an impedance blend from −f_meas).
  auto fd = [&](std::size_t i) {
    return t.at(i, "causality") == 0 ? -t.at(i, "fdz") : t.at(i, "fz");
  };
  // The switch is from control (admittance: the force on the hand is the hand's own, fz) to
  // FD v2 (impedance, ≈ 40 N). The runner starts the blend from −f_meas, the reaction that holds
  // the hand where it is, so the step the hand feels at the switching tick is its own force's
  // change over that tick plus the display's share, fd(sw) − fz(sw) = w·(f_new − f_meas) with w
  // the blend's smoothstep weight after one tick. Only the share is the display's; the hand's
  // own change is sensor noise and tremor (on a loaded VM a late tick doubles it, and it beat
  // the largest of the 100 changes before it once: 0.593 against 0.587 N).
  // The weight after one 1 ms tick of the 200 ms blend is 7.5e-5: the share stays below 0.01 N
  // for any |f_new − f_meas| up to 100 N (plus the record's 6 significant digits); without
  // the blend it would be the whole difference, ≈ 3 N here.
  const hvt::training::StrategyParams p;
  const double x1 = 1.0 / p.blend_ms;  // one tick of the blend
  const double share_max = (3.0 * x1 * x1 - 2.0 * x1 * x1 * x1) * 100.0 + 1e-3;
  const double step = fd(sw) - fd(sw - 1);
  const double own = t.at(sw, "fz") - t.at(sw - 1, "fz");
  EXPECT_LE(std::abs(step - own), share_max)
      << "the display's share of the force step at the switch [N] (step " << step
      << " N, the hand's own change " << own << " N)";
  // …and the new strategy is in force once the blend is over.
  const std::size_t after = sw + 400;
  ASSERT_LT(after, t.rows.size());
  EXPECT_GT(-t.at(after, "fdz"), 20.0) << "FD v2 presses the student after the blend" << Diag(r);
  EXPECT_NE(r.console_out.find("strategy_switch"), std::string::npos) << Diag(r);
}

}  // namespace
