#include "fault_scenarios.hpp"

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "hvt/core/clock.hpp"
#include "hvt/proc/process.hpp"

namespace hvt::faultbench {
namespace {

using nlohmann::json;

void Sleep(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

struct Run {
  const Options& o;
  std::string name;
  std::string Path(const std::string& leaf) const { return o.workdir + "/" + name + "_" + leaf; }

  std::vector<std::string> Node(const std::string& user, const std::string& role,
                                const std::string& peer, const std::string& dds,
                                const std::string& scene, const std::string& op, double duration,
                                const std::string& leaf) const {
    std::vector<std::string> a = {proc::FindSibling("haptic_node"),
                                  "--user",
                                  user,
                                  "--role",
                                  role,
                                  "--peer",
                                  peer,
                                  "--dds",
                                  dds,
                                  "--domain",
                                  std::to_string(o.domain),
                                  "--operator",
                                  op,
                                  "--duration",
                                  std::to_string(duration),
                                  "--record",
                                  Path(leaf + ".csv"),
                                  "--stats-json",
                                  Path(leaf + ".json"),
                                  "--sound",
                                  "off"};
    if (!scene.empty()) a.insert(a.end(), {"--scene", scene});
    return a;
  }
  proc::Child Spawn(const std::vector<std::string>& args, const std::string& leaf) const {
    return proc::Spawn(args, Path(leaf + ".log"));
  }
  std::vector<std::string> VrServer(double duration) const {
    return {proc::FindSibling("vr_server"), "--dds",      o.trainer_dds,           "--domain",
            std::to_string(o.domain),       "--duration", std::to_string(duration)};
  }
  void Finish(proc::Child& c, const std::string& leaf, double timeout = 60) const {
    const int rc = proc::WaitFor(c, timeout);
    if (rc != 0) {
      throw std::runtime_error(name + ": " + leaf + " exited with " + std::to_string(rc) + ": " +
                               proc::ReadFile(Path(leaf + ".log")));
    }
  }
  static void Kill9(proc::Child& c) {
    kill(c.pid, SIGKILL);
    proc::WaitFor(c, 5);
  }
  /// SIGSTOP, `seconds`, SIGCONT: the whole process (loop, DDS threads) stalls and resumes.
  /// Returns the SIGCONT time on CLOCK_MONOTONIC (the records' clock).
  static int64_t Stall(proc::Child& c, double seconds) {
    kill(c.pid, SIGSTOP);
    Sleep(seconds);
    kill(c.pid, SIGCONT);
    return core::MonotonicNs();
  }
  std::size_t CountLines(const std::string& leaf, const std::string& needle) const {
    std::istringstream in(proc::ReadFile(Path(leaf + ".log")));
    std::size_t n = 0;
    for (std::string l; std::getline(in, l);) {
      if (l.find(needle) != std::string::npos) ++n;
    }
    return n;
  }
};

double Ms(double dt_ns) { return dt_ns * 1e-6; }

double Norm3(const std::vector<double>& r, std::size_t i) {
  return std::sqrt(r[i] * r[i] + r[i + 1] * r[i + 1] + r[i + 2] * r[i + 2]);
}

constexpr double kRecoupleWindowS = 3.0;  // the window after a return
constexpr double kRecoupleTargetN = 1.0;  // largest single-tick step of the display force

/// First row at or after `after_ns` where `col` is 0, then the first row after it where `col`
/// is 1 again: the return of the peer (peer_valid) or of vr_server (contact_fresh). Throws
/// when there is none.
std::size_t ReturnRow(const Record& rec, const std::string& col, int64_t after_ns,
                      const std::string& what) {
  const std::size_t t = rec.Col("t_ns"), c = rec.Col(col);
  bool gone = false;
  for (std::size_t i = 0; i < rec.rows.size(); ++i) {
    if (static_cast<int64_t>(rec.rows[i][t]) < after_ns) continue;
    if (rec.rows[i][c] == 0) gone = true;
    if (gone && rec.rows[i][c] == 1) return i;
  }
  throw std::runtime_error(what + ": no return (" + col + " never went 0 then 1)");
}

/// Largest change between two consecutive rows in [from_ns, to_ns) of the 3-vector whose x
/// column is `col` [N], and the row where it happened (rows.size() if none).
std::pair<double, std::size_t> MaxStep(const Record& rec, std::size_t col, double from_ns,
                                       double to_ns) {
  const std::size_t t = rec.Col("t_ns");
  double max_step = 0.0;
  std::size_t at = rec.rows.size();
  for (std::size_t i = 1; i < rec.rows.size(); ++i) {
    if (rec.rows[i][t] < from_ns || rec.rows[i - 1][t] < from_ns) continue;
    if (rec.rows[i][t] > to_ns) break;
    double sq = 0.0;
    for (std::size_t d = 0; d < 3; ++d) {
      const double df = rec.rows[i][col + d] - rec.rows[i - 1][col + d];
      sq += df * df;
    }
    if (std::sqrt(sq) > max_step) {
      max_step = std::sqrt(sq);
      at = i;
    }
  }
  return {max_step, at};
}

/// fault.recouple_max_step_N: the largest change of the display force (MaxDisplayStep: what
/// the node commanded in impedance rows, the sensor's median-filtered force in admittance
/// rows) between two consecutive ticks in the 3 s after the return at row `back`, with where
/// it happened and which column it came from. The same over the 3 s before the fault (at
/// `fault_ns`; 0 = none) is the baseline of an undisturbed coupling. f_peer (the
/// peer-dependent force; in admittance rows the force-equivalent that drives v_d, the peer's
/// measured force included) is reported beside, with its own baseline.
json RecoupleFigures(const Record& rec, std::size_t back, const std::string& what,
                     int64_t fault_ns) {
  const std::size_t t = rec.Col("t_ns"), gain = rec.Col("peer_gain");
  const std::size_t fp = rec.Col("f_peer_x");
  const double t0 = rec.rows[back][t];
  const double end = t0 + kRecoupleWindowS * 1e9;
  if (rec.rows.back()[t] < end) {
    throw std::runtime_error(what + ": the record ends " +
                             std::to_string((end - rec.rows.back()[t]) * 1e-9) +
                             " s before the end of the window after the return");
  }
  const DisplayStep d = MaxDisplayStep(rec, t0, end);
  json j;
  j["recouple_max_step_N"] = d.max_step_N;
  j["recouple_target_N"] = kRecoupleTargetN;
  j["recouple_step_met"] = d.max_step_N <= kRecoupleTargetN;
  j["recouple_force_source"] = d.source;
  j["recouple_max_step_at_ms"] = d.row < rec.rows.size() ? Ms(rec.rows[d.row][t] - t0) : 0.0;
  j["recouple_max_step_peer_gain"] = d.row < rec.rows.size() ? rec.rows[d.row][gain] : 0.0;
  j["recouple_max_step_raw_f_meas_N"] = d.raw_f_meas_step_N;
  j["recouple_max_step_f_peer_N"] = MaxStep(rec, fp, t0, end).first;
  if (fault_ns > 0) {
    const double f = static_cast<double>(fault_ns);
    const DisplayStep b = MaxDisplayStep(rec, f - kRecoupleWindowS * 1e9, f);
    j["baseline_max_step_N"] = b.max_step_N;
    j["baseline_max_step_raw_f_meas_N"] = b.raw_f_meas_step_N;
    j["baseline_max_step_f_peer_N"] = MaxStep(rec, fp, f - kRecoupleWindowS * 1e9, f).first;
  }
  return j;
}

void Merge(json& into, const json& from) {
  for (auto& [k, v] : from.items()) into[k] = v;
}

/// Loss, force fade and excursion around the last fresh peer sample before a kill.
json PeerLossFigures(const Record& rec, std::size_t axis_col) {
  const std::size_t t = rec.Col("t_ns"), fresh = rec.Col("peer_fresh"),
                    valid = rec.Col("peer_valid"), fp = rec.Col("f_peer_x");
  std::size_t last = rec.rows.size();
  for (std::size_t i = rec.rows.size(); i-- > 0;) {
    if (rec.rows[i][fresh] == 1) {
      last = i;
      break;
    }
  }
  if (last == rec.rows.size()) throw std::runtime_error("the peer never coupled");
  std::size_t detect = rec.rows.size(), zero = rec.rows.size();
  double excursion = 0.0, max_after = 0.0;
  for (std::size_t i = last + 1; i < rec.rows.size(); ++i) {
    const auto& r = rec.rows[i];
    if (detect == rec.rows.size() && r[valid] == 0) detect = i;
    if (detect != rec.rows.size() && zero == rec.rows.size() && Norm3(r, fp) == 0.0) zero = i;
    if (zero != rec.rows.size()) max_after = std::max(max_after, Norm3(r, fp));
    excursion = std::max(excursion, std::abs(r[axis_col] - rec.rows[last][axis_col]));
  }
  if (detect == rec.rows.size() || zero == rec.rows.size()) {
    throw std::runtime_error("the loss was not detected or the force never reached zero");
  }
  double gap = 0.0;  // the loop's largest tick interval from the last sample to the zero force
  for (std::size_t i = last + 1; i <= zero; ++i) {
    gap = std::max(gap, rec.rows[i][t] - rec.rows[i - 1][t]);
  }
  json j;
  j["max_tick_gap_ms"] = Ms(gap);
  j["force_before_N"] = Norm3(rec.rows[last], fp);
  j["peer_loss_detect_ms"] = Ms(rec.rows[detect][t] - rec.rows[last][t]);
  j["peer_force_zero_ms"] = Ms(rec.rows[zero][t] - rec.rows[detect][t]);
  j["force_zero_after_last_sample_ms"] = Ms(rec.rows[zero][t] - rec.rows[last][t]);
  j["max_force_after_zero_N"] = max_after;
  j["position_excursion_m"] = excursion;
  j["rows_after_fault"] = rec.rows.size() - last - 1;
  return j;
}

json PeerKill(const Run& r, const std::string& scene, const std::string& trainer_op,
              const std::string& student_op, const std::string& axis) {
  proc::Child s = r.Spawn(
      r.Node("student", "student", "trainer", r.o.student_dds, scene, student_op, 5.0, "student"),
      "student");
  proc::Child t = r.Spawn(
      r.Node("trainer", "trainer", "student", r.o.trainer_dds, scene, trainer_op, 20.0, "trainer"),
      "trainer");
  Sleep(3.0);
  Run::Kill9(t);
  r.Finish(s, "student");
  const Record rec = ReadRecord(r.Path("student.csv"));
  json j = PeerLossFigures(rec, rec.Col(axis));
  j["warning_lines"] = r.CountLines("student", "peer 'trainer' lost");
  // Losses the node declared: the kill's, plus one for every stall of the VM longer than the
  // peer timeout before it (each one line, ramped out and back in).
  j["peer_losses"] = json::parse(proc::ReadFile(r.Path("student.json")))["peer_losses"];
  return j;
}

json Restart(const Run& r) {
  const std::string op = "track:to=0.05,speed=0.05,axis=x";
  proc::Child s = r.Spawn(
      r.Node("student", "student", "trainer", r.o.student_dds, "spring", "idle", 9.0, "student"),
      "student");
  proc::Child t1 = r.Spawn(
      r.Node("trainer", "trainer", "student", r.o.trainer_dds, "spring", op, 20.0, "trainer1"),
      "trainer1");
  Sleep(2.5);
  const int64_t kill_ns = core::MonotonicNs();  // the loop's records use the same clock
  Run::Kill9(t1);
  Sleep(0.5);
  proc::Child t2 = r.Spawn(
      r.Node("trainer", "trainer", "student", r.o.trainer_dds, "spring", op, 6.0, "trainer2"),
      "trainer2");
  r.Finish(t2, "trainer2");
  r.Finish(s, "student");
  const Record rec = ReadRecord(r.Path("student.csv"));
  const Record rec2 = ReadRecord(r.Path("trainer2.csv"));
  const std::size_t t = rec.Col("t_ns"), fresh = rec.Col("peer_fresh"),
                    valid = rec.Col("peer_valid"), gain = rec.Col("peer_gain");
  // The loss the kill caused (a transient loss of the first trainer before it, on a loaded
  // machine, is counted but is not the restart), then the first sample of the new incarnation.
  std::size_t lost = rec.rows.size(), back = rec.rows.size(), full = rec.rows.size(),
              coupled = rec.rows.size();
  bool was_valid = false;
  int losses_before_kill = 0;
  for (std::size_t i = 0; i < rec.rows.size(); ++i) {
    const auto& row = rec.rows[i];
    if (lost == rec.rows.size()) {
      const bool loss = was_valid && row[valid] == 0;
      if (row[valid] == 1) was_valid = true;
      if (!loss) continue;
      was_valid = false;
      if (static_cast<int64_t>(row[t]) < kill_ns) {
        ++losses_before_kill;
        continue;
      }
      lost = i;
      continue;
    }
    if (back == rec.rows.size() && row[fresh] == 1) back = i;
    if (back != rec.rows.size() && coupled == rec.rows.size() && row[valid] == 1 && row[gain] > 0.0)
      coupled = i;
    if (coupled != rec.rows.size() && row[gain] >= 1.0) {
      full = i;
      break;
    }
  }
  if (lost == rec.rows.size() || back == rec.rows.size() || coupled == rec.rows.size()) {
    throw std::runtime_error("restart: the new trainer was never coupled");
  }
  const json stats = json::parse(proc::ReadFile(r.Path("student.json")));
  json j;
  j["peer_resume_ms"] = Ms(rec.rows[coupled][t] - rec.rows[back][t]);
  j["discovery_ms"] = Ms(rec.rows[back][t] - rec2.rows.front()[rec2.Col("t_ns")]);
  j["ramp_in_ms"] = full < rec.rows.size() ? Ms(rec.rows[full][t] - rec.rows[coupled][t]) : -1.0;
  j["losses_before_kill"] = losses_before_kill;
  j["peer_restarts"] = stats["peer_restarts"];
  j["sequence_backwards"] = stats["rejected"]["sequence_backwards"];
  j["restart_lines"] = r.CountLines("student", "restarted (incarnation");
  j["tdpa_rebases"] = stats["tdpa"]["rebases"];
  Merge(j, RecoupleFigures(rec, back, "restart", kill_ns));
  return j;
}

json VrServerKill(const Run& r) {
  proc::Child vr = r.Spawn(r.VrServer(30.0), "vr1");
  Sleep(1.0);  // BVH build
  proc::Child s = r.Spawn(r.Node("student", "student", "trainer", r.o.student_dds, "drilling",
                                 "force:force=42,ramp=1,start=1.5", 12.0, "student"),
                          "student");
  Sleep(5.0);  // drilling has started (collision ≈ 2.5 s after start)
  const int64_t t_kill = core::MonotonicNs();
  Run::Kill9(vr);
  Sleep(1.0);
  const int64_t t_restart = core::MonotonicNs();
  proc::Child vr2 = r.Spawn(r.VrServer(9.0), "vr2");
  r.Finish(s, "student");
  r.Finish(vr2, "vr2");
  const Record rec = ReadRecord(r.Path("student.csv"));
  const std::size_t t = rec.Col("t_ns"), cf = rec.Col("contact_fresh"), z = rec.Col("z"),
                    st = rec.Col("scene_state");
  std::size_t lost = rec.rows.size(), back = rec.rows.size();
  for (std::size_t i = 0; i < rec.rows.size(); ++i) {
    if (rec.rows[i][t] < t_kill) continue;
    if (lost == rec.rows.size() && rec.rows[i][cf] == 0) lost = i;
    if (lost != rec.rows.size() && rec.rows[i][cf] == 1) {
      back = i;
      break;
    }
  }
  if (lost == rec.rows.size()) throw std::runtime_error("vr_server loss was not detected");
  json j;
  j["contact_loss_detect_ms"] = Ms(rec.rows[lost][t] - t_kill);
  j["scene_state_at_loss"] = rec.rows[lost][st];
  const std::size_t until = back < rec.rows.size() ? back : rec.rows.size() - 1;
  j["drilled_while_lost_m"] = rec.rows[until][z] - rec.rows[lost][z];
  j["lost_for_ms"] = Ms(rec.rows[until][t] - rec.rows[lost][t]);
  j["restart_pickup_ms"] = back < rec.rows.size() ? Ms(rec.rows[back][t] - t_restart) : -1.0;
  j["lost_lines"] = r.CountLines("student", "vr_server lost (no Contact");
  j["back_lines"] = r.CountLines("student", "vr_server back:");
  j["contact_losses"] =
      json::parse(proc::ReadFile(r.Path("student.json"))).value("contact_losses", -1);
  if (back < rec.rows.size()) Merge(j, RecoupleFigures(rec, back, "vr_server_kill", t_kill));
  return j;
}

/// A stall of the peer (SIGSTOP for 200 ms, then SIGCONT): the student loses it, and it
/// comes back with its counters where they were.
json PeerStall(const Run& r, const std::string& scene, const std::string& trainer_op,
               const std::string& student_op) {
  proc::Child s = r.Spawn(
      r.Node("student", "student", "trainer", r.o.student_dds, scene, student_op, 7.5, "student"),
      "student");
  proc::Child t = r.Spawn(
      r.Node("trainer", "trainer", "student", r.o.trainer_dds, scene, trainer_op, 8.0, "trainer"),
      "trainer");
  Sleep(3.0);
  const int64_t t_stop = core::MonotonicNs();
  const int64_t t_cont = Run::Stall(t, 0.2);
  r.Finish(s, "student");
  r.Finish(t, "trainer");
  const Record rec = ReadRecord(r.Path("student.csv"));
  const std::size_t back = ReturnRow(rec, "peer_valid", t_stop, r.name);
  const json stats = json::parse(proc::ReadFile(r.Path("student.json")));
  json j;
  j["stalled_ms"] = Ms(static_cast<double>(t_cont - t_stop));
  j["back_after_cont_ms"] = Ms(rec.rows[back][rec.Col("t_ns")] - static_cast<double>(t_cont));
  j["peer_losses"] = stats["peer_losses"];
  j["tdpa_rebases"] = stats["tdpa"]["rebases"];
  Merge(j, RecoupleFigures(rec, back, r.name, t_stop));
  // The stalled node itself: the first tick after its gap, and its display force over the
  // 3 s from there (everything the peer did meanwhile arrives at once).
  const Record own = ReadRecord(r.Path("trainer.csv"));
  const std::size_t tn = own.Col("t_ns");
  std::size_t resumed = own.rows.size();
  for (std::size_t i = 1; i < own.rows.size(); ++i) {
    if (own.rows[i][tn] > static_cast<double>(t_stop) &&
        own.rows[i][tn] - own.rows[i - 1][tn] > 0.1e9) {
      resumed = i;
      break;
    }
  }
  if (resumed == own.rows.size()) {
    throw std::runtime_error(r.name + ": the stalled node's record has no gap of 100 ms");
  }
  const double t_res = own.rows[resumed][tn];
  j["stalled_node_gap_ms"] = Ms(t_res - own.rows[resumed - 1][tn]);
  const DisplayStep own_step =
      MaxDisplayStep(own, own.rows[resumed - 1][tn], t_res + kRecoupleWindowS * 1e9);
  j["stalled_node_max_step_N"] = own_step.max_step_N;
  j["stalled_node_force_source"] = own_step.source;
  const json own_stats = json::parse(proc::ReadFile(r.Path("trainer.json")));
  j["stalled_node_self_stalls"] = own_stats.value("self_stalls", 0);
  return j;
}

/// A stall of vr_server while the student drills: contacts stop for 200 ms, then resume.
json VrServerStall(const Run& r) {
  proc::Child vr = r.Spawn(r.VrServer(30.0), "vr");
  Sleep(1.0);  // BVH build
  proc::Child s = r.Spawn(r.Node("student", "student", "trainer", r.o.student_dds, "drilling",
                                 "force:force=42,ramp=1,start=1.5", 9.5, "student"),
                          "student");
  Sleep(5.0);  // drilling
  const int64_t t_stop = core::MonotonicNs();
  const int64_t t_cont = Run::Stall(vr, 0.2);
  r.Finish(s, "student");
  kill(vr.pid, SIGTERM);
  proc::WaitFor(vr, 10);
  const Record rec = ReadRecord(r.Path("student.csv"));
  const std::size_t back = ReturnRow(rec, "contact_fresh", t_stop, r.name);
  json j;
  j["stalled_ms"] = Ms(static_cast<double>(t_cont - t_stop));
  j["scene_state_at_return"] = rec.rows[back][rec.Col("scene_state")];
  j["contact_losses"] =
      json::parse(proc::ReadFile(r.Path("student.json"))).value("contact_losses", -1);
  Merge(j, RecoupleFigures(rec, back, r.name, t_stop));
  return j;
}

json Duplicate(const Run& r) {
  // Two trainers under one name; the second ends after 4 s (the duplicate ends), the first
  // stays and is coupled again once the duplicate hold is over.
  proc::Child s = r.Spawn(
      r.Node("student", "student", "trainer", r.o.student_dds, "spring", "idle", 8.5, "student"),
      "student");
  proc::Child a = r.Spawn(r.Node("trainer", "trainer", "student", r.o.trainer_dds, "spring",
                                 "track:to=0.05,speed=0.05,axis=x", 8.5, "trainer_a"),
                          "trainer_a");
  proc::Child b = r.Spawn(
      r.Node("trainer", "trainer", "student", r.o.student_dds, "spring", "idle", 4.0, "trainer_b"),
      "trainer_b");
  r.Finish(b, "trainer_b");
  r.Finish(a, "trainer_a");
  r.Finish(s, "student");
  const Record rec = ReadRecord(r.Path("student.csv"));
  const Record rec_b = ReadRecord(r.Path("trainer_b.csv"));
  const std::size_t valid = rec.Col("peer_valid"), fp = rec.Col("f_peer_x"), t = rec.Col("t_ns");
  const double b_end = rec_b.rows.back()[rec_b.Col("t_ns")];
  std::size_t rendered = 0;  // from 2 s on while both were live
  for (std::size_t i = 2000; i < rec.rows.size() && rec.rows[i][t] <= b_end; ++i) {
    if (rec.rows[i][valid] == 1 || Norm3(rec.rows[i], fp) > 0.0) ++rendered;
  }
  const json stats = json::parse(proc::ReadFile(r.Path("student.json")));
  json j;
  j["peer_duplicates"] = stats["peer_duplicates"];
  j["rejected_duplicate"] = stats["rejected"]["duplicate_user"];
  j["ticks_rendered_after_2s"] = rendered;
  j["duplicate_lines"] = r.CountLines("student", "two nodes are live");
  const std::size_t back = ReturnRow(rec, "peer_valid", static_cast<int64_t>(b_end), r.name);
  j["back_after_end_ms"] = Ms(rec.rows[back][t] - b_end);
  Merge(j, RecoupleFigures(rec, back, r.name, 0));  // the duplicate was live from the start
  return j;
}

json Never(const Run& r) {
  proc::Child s =
      r.Spawn(r.Node("student", "student", "nobody", r.o.student_dds, "", "idle", 4.0, "student"),
              "student");
  r.Finish(s, "student");
  json j;
  j["warning_lines"] = r.CountLines("student", "no valid sample from peer 'nobody'");
  return j;
}

long RssKb(pid_t pid) {
  std::istringstream in(proc::ReadFile("/proc/" + std::to_string(pid) + "/status"));
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("VmRSS:", 0) == 0) return std::strtol(l.c_str() + 6, nullptr, 10);
  }
  return -1;
}

}  // namespace

json RunSoak(const Options& o, double seconds, bool realtime) {
  const Run r{o, "soak"};
  auto node = [&](const std::string& user, const std::string& peer, const std::string& dds,
                  const std::string& op, int cpu) {
    std::vector<std::string> a = r.Node(user, user, peer, dds, "spring", op, seconds, user);
    if (realtime) a.insert(a.end(), {"--rt", "--cpu", std::to_string(cpu)});
    return a;
  };
  proc::Child vr = r.Spawn(r.VrServer(seconds + 8.0), "vr");
  Sleep(1.0);
  proc::Child t =
      r.Spawn(node("trainer", "student", o.trainer_dds, "sine:amplitude=3,frequency=0.5,axis=x", 1),
              "trainer");
  proc::Child s =
      r.Spawn(node("student", "trainer", o.student_dds, "sine:amplitude=2,frequency=0.3,axis=x", 0),
              "student");
  // A CPU hog beside the session, and cyclictest for the machine's own wake-up tail.
  proc::Child hog = proc::Spawn({"sh", "-c", "exec sha256sum /dev/zero"}, r.Path("hog.log"));
  proc::Child cyc = proc::Spawn({"cyclictest", "-m", "-t1", "-p80", "-i1000", "-q", "-h", "1000",
                                 "-D", std::to_string(static_cast<long>(seconds))},
                                r.Path("cyclictest.log"));
  const double warm = std::min(10.0, seconds / 4.0);
  Sleep(warm);
  json rss;
  for (auto* c : {&vr, &t, &s})
    rss[c == &vr ? "vr_server" : c == &t ? "trainer" : "student"]["start_kb"] = RssKb(c->pid);
  const int64_t t0 = core::MonotonicNs();
  while (core::MonotonicNs() - t0 < static_cast<int64_t>((seconds - warm - 2.0) * 1e9)) {
    Sleep(5.0);
    if (!o.quiet) {
      std::fprintf(stderr, "  soak: %.0f of %.0f s\n", warm + (core::MonotonicNs() - t0) * 1e-9,
                   seconds);
    }
  }
  for (auto* c : {&vr, &t, &s})
    rss[c == &vr ? "vr_server" : c == &t ? "trainer" : "student"]["end_kb"] = RssKb(c->pid);
  r.Finish(t, "trainer", seconds + 30);
  r.Finish(s, "student", seconds + 30);
  r.Finish(vr, "vr", 60);
  proc::WaitFor(cyc, 30);
  kill(hog.pid, SIGKILL);
  proc::WaitFor(hog, 5);
  json j;
  j["seconds"] = seconds;
  j["realtime"] = realtime;
  double max_growth = 0.0;
  for (auto& [k, v] : rss.items()) {
    v["growth_kb"] = v["end_kb"].get<long>() - v["start_kb"].get<long>();
    max_growth = std::max(max_growth, v["growth_kb"].get<double>());
  }
  j["rss"] = rss;
  j["rss_growth_kb_max"] = max_growth;
  uint64_t ticks = 0, missed = 0, allocations = 0;
  for (const char* who : {"trainer", "student"}) {
    const json st = json::parse(proc::ReadFile(r.Path(std::string(who) + ".json")));
    j[who]["ticks"] = st["ticks"];
    j[who]["missed_deadlines"] = st["missed_deadlines"];
    j[who]["loop_allocations"] = st["loop_allocations"];
    j[who]["peer_losses"] = st["peer_losses"];
    for (const char* q : {"p50", "p99", "max"}) {
      j[who]["period_jitter_us"][q] = st["period_jitter_us"].value(q, -1.0);
    }
    ticks += st["ticks"].get<uint64_t>();
    missed += st["missed_deadlines"].get<uint64_t>();
    allocations += st["loop_allocations"].is_null() ? 0 : st["loop_allocations"].get<uint64_t>();
  }
  j["loop_allocations"] = allocations;
  j["missed_deadlines"] = missed;
  // cyclictest: -h 1000 puts every wake-up later than 1 ms into the overflow count.
  long over = -1, samples = 0;
  std::istringstream in(proc::ReadFile(r.Path("cyclictest.log")));
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("# Histogram Overflows:", 0) == 0) over = std::strtol(l.c_str() + 22, nullptr, 10);
    if (l.rfind("# Total:", 0) == 0) samples = std::strtol(l.c_str() + 8, nullptr, 10);
  }
  j["cyclictest_over_1ms"] = over;
  j["cyclictest_samples"] = samples;
  j["cyclictest_over_1ms_scaled_to_ticks"] =
      samples > 0 ? static_cast<double>(over) * static_cast<double>(ticks) / samples : -1.0;
  return j;
}

const std::vector<std::string>& ScenarioNames() {
  static const std::vector<std::string> n = {"spring_kill",    "load_kill",  "restart",
                                             "vr_server_kill", "duplicate",  "never",
                                             "spring_stall",   "load_stall", "vr_server_stall"};
  return n;
}

json RunScenario(const std::string& name, const Options& o) {
  const Run r{o, name};
  // The student holds his grip (a hand of 800 N/m at 0); the trainer pulls or pushes.
  if (name == "spring_kill") {
    return PeerKill(r, "spring", "track:to=0.05,speed=0.05,axis=x", "track:to=0,speed=0.01,axis=x",
                    "x");
  }
  if (name == "load_kill") {
    return PeerKill(r, "load", "force:force=20,ramp=0.2,axis=y", "idle", "y");
  }
  if (name == "restart") return Restart(r);
  if (name == "vr_server_kill") return VrServerKill(r);
  if (name == "duplicate") return Duplicate(r);
  if (name == "never") return Never(r);
  if (name == "spring_stall") {
    return PeerStall(r, "spring", "track:to=0.05,speed=0.05,axis=x",
                     "track:to=0,speed=0.01,axis=x");
  }
  if (name == "load_stall") {
    // The student holds his grip (arm 800 N/m, 60 Ns/m at 0): the load renders by motion, so
    // his measured force is the display force (an idle hand feels nothing, the sensor shows
    // only its noise).
    return PeerStall(r, "load", "force:force=20,ramp=0.2,axis=y", "track:to=0,speed=0.01,axis=y");
  }
  if (name == "vr_server_stall") return VrServerStall(r);
  throw std::invalid_argument("unknown scenario " + name);
}

DisplayStep MaxDisplayStep(const Record& rec, double from_ns, double to_ns) {
  const std::size_t t = rec.Col("t_ns"), causality = rec.Col("causality"),
                    fr = rec.Col("f_render_x"), fm = rec.Col("fx");
  const std::size_t n = rec.rows.size();
  // Axis `a` of the sensor's force at row i, median of the rows i ± kMedianHalfRows.
  auto median = [&](std::size_t i, std::size_t a) {
    double w[2 * kMedianHalfRows + 1];
    std::size_t k = 0;
    const std::size_t lo = i >= kMedianHalfRows ? i - kMedianHalfRows : 0;
    for (std::size_t r = lo; r < n && r <= i + kMedianHalfRows; ++r) w[k++] = rec.rows[r][fm + a];
    std::nth_element(w, w + k / 2, w + k);
    return w[k / 2];
  };
  DisplayStep d;
  d.row = n;
  bool impedance = false, admittance = false;
  for (std::size_t i = 1; i < n; ++i) {
    if (rec.rows[i][t] < from_ns || rec.rows[i - 1][t] < from_ns) continue;
    if (rec.rows[i][t] > to_ns) break;
    const bool adm = rec.rows[i][causality] == 1 || rec.rows[i - 1][causality] == 1;
    double sq = 0.0, raw = 0.0;
    for (std::size_t a = 0; a < 3; ++a) {
      const double df =
          adm ? median(i, a) - median(i - 1, a) : rec.rows[i][fr + a] - rec.rows[i - 1][fr + a];
      sq += df * df;
      if (adm) raw += std::pow(rec.rows[i][fm + a] - rec.rows[i - 1][fm + a], 2);
    }
    (adm ? admittance : impedance) = true;
    d.raw_f_meas_step_N = std::max(d.raw_f_meas_step_N, std::sqrt(raw));
    if (std::sqrt(sq) > d.max_step_N) {
      d.max_step_N = std::sqrt(sq);
      d.row = i;
    }
  }
  d.source = admittance && impedance ? "f_render+f_meas" : admittance ? "f_meas" : "f_render";
  return d;
}

std::size_t Record::Col(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return i;
  }
  throw std::runtime_error("record has no column '" + name + "'");
}

Record ReadRecord(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot read record " + path);
  Record r;
  std::string line;
  std::getline(f, line);
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) r.columns.push_back(c);
  while (std::getline(f, line)) {
    std::vector<double> v;
    v.reserve(r.columns.size());
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) v.push_back(std::strtod(c.c_str(), nullptr));
    if (v.size() == r.columns.size()) r.rows.push_back(std::move(v));
  }
  return r;
}

}  // namespace hvt::faultbench
