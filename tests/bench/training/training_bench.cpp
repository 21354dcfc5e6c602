// training_bench [--json FILE] [--iterations N] [--smoke] [--seed K] [--trace DIR]
//
// 1. Cost, per call (steady_clock), of every training strategy's Apply() on a drilling-like
//    input (thrust ≈ 40 N with a wobble and σ = 0.5 N sensor noise, the peer moving), on the
//    node where the strategy does its work (trainer node for hvo, hvo_model, hvo_adaptive;
//    student node otherwise), and of TrainerModelDevice Write()+Read() (drilling model of
//    Table 3.4 along a piecewise-linear reference, pausing now and then). Heap allocations
//    during the timed loops are counted (hvt::alloc_counter) and reported.
//      strategy_step_us.<name>.{p50,p90,p99,max,mean,n,allocations,batch_mean_us}
//    (batch_mean_us: the loop timed as a whole, without the ≈ 30 ns per-call clock reads)
//      trainer_model_step_us.{p50,…,allocations}
// 2. Thesis §4.3.3 / Fig. 4.11–4.12: the FVL trainer model correcting a simulated student,
//    feed-forward (the model never pauses) vs pause/play (eq. 4.2: the model pauses while
//    |f_t − f_s| ≥ f_tol), for the push-button (model Table 3.6, impedance VE, T_c = γ1·e) and
//    bone drilling (model Table 3.4 from the collision on, admittance VE v = Λf², T_c = γ2·e).
//    The student moves with v_s = α·v_t (v_t the trainer model's velocity: 0 while it pauses)
//    plus his reaction S_r to T_c by eq. 4.8 (K_p, lag T_s, dead time τ; an impedance
//    correction force acts through the arm's damping b_arm), p_s = ∫v_s dt + ν; his force is
//    the VE's output plus sensor noise. The real fvl_model strategy and TrainerModelDevice
//    run in the loop. A run ends when the trainer model or the student completes the travel
//    (button through to the wall at 10 cm; drilling end point 5 cm past the entry), or at the
//    time cap (4× the nominal duration). Extra mode pauseplay_student_ref: the student moves
//    with α·v_t,ref and does not stop when the model pauses.
//      fvl_pause_play.<button|drilling>.<feedforward|pauseplay>.{squared_error [N²s],
//        duration_s, end_force_N (student), end_trainer_force_N, paused_s, finished, pauses,
//        pauses_ended_by_student, pause_error_change_N}
//    (pauses: pauses that ended; ended by the student when shorter than max_pause_s;
//    pause_error_change_N: mean |f_t − f_s| at a pause's last tick minus at its first).
//    --trace DIR: every run as DIR/<task>_<mode>.csv and .svg (f_t, f_s, pause over time).
//    The figures are deterministic (fixed seed, virtual 1 ms ticks): table_from_json.py
//    prints common/protocols/training/README.md's table from them.
//    Printed beside the thesis finding: pause/play has the lower squared error and the longer
//    duration; the end force reached ca. 35 N with pause/play vs ca. 45 N feed-forward.
// A benchmark: prints and writes, never asserts.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "hvt/core/error.hpp"
#include "hvt/plot/svg_plot.hpp"
#include "hvt/rt/alloc_counter.hpp"
#include "hvt/scenes/drilling.hpp"
#include "hvt/scenes/push_button.hpp"
#include "hvt/training/reference_models.hpp"
#include "hvt/training/strategy.hpp"
#include "hvt/training/trainer_model_device.hpp"

namespace hvt::training {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

json Stats(std::vector<int64_t> ns, uint64_t allocations) {
  if (ns.empty()) return json{{"n", 0}};
  std::sort(ns.begin(), ns.end());
  auto q = [&](double p) {
    return 1e-3 * static_cast<double>(ns[static_cast<size_t>(p * (ns.size() - 1))]);
  };
  double sum = 0.0;
  for (auto v : ns) sum += static_cast<double>(v);
  return json{{"n", ns.size()},
              {"p50", q(0.50)},
              {"p90", q(0.90)},
              {"p99", q(0.99)},
              {"max", 1e-3 * static_cast<double>(ns.back())},
              {"mean", 1e-3 * sum / static_cast<double>(ns.size())},
              {"allocations", allocations}};
}

std::string CpuModel() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown";
}

// ---- 1. step cost ------------------------------------------------------------------------

json TimeStrategy(const std::string& name, int n, uint32_t seed) {
  auto s = MakeStrategy(name);
  const bool trainer_side = name == "hvo" || name == "hvo_model" || name == "hvo_adaptive";
  scenes::SceneInput scene;
  scene.peer_valid = true;
  StrategyInput in;
  in.role = trainer_side ? Role::kTrainer : Role::kStudent;
  in.scene = &scene;
  StrategyParams p;
  p.haptic = true;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.5);
  // Inputs precomputed so that the timed loop holds only Apply().
  std::vector<Eigen::Vector3d> f_self(static_cast<size_t>(n)), f_peer(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double t = 1e-3 * k;
    f_self[static_cast<size_t>(k)] =
        Eigen::Vector3d(noise(rng), noise(rng), 40.0 + 4.0 * std::sin(1.3 * t) + noise(rng));
    f_peer[static_cast<size_t>(k)] =
        Eigen::Vector3d(noise(rng), noise(rng), 40.0 + 2.0 * std::cos(0.9 * t) + noise(rng));
  }
  std::vector<int64_t> ns(static_cast<size_t>(n));
  scenes::SceneOutput out;
  StrategyEffects fx;
  const uint64_t before = rt::AllocCounter::ArmedAllocations();
  rt::AllocCounter::ArmThisThread();
  for (int k = 0; k < n; ++k) {
    const size_t i = static_cast<size_t>(k);
    scene.t_s = 1e-3 * k;
    scene.self.f_meas_W = f_self[i];
    scene.peer.f_meas_W = f_peer[i];
    scene.peer.p_W = Eigen::Vector3d(0.0, 0.02 * std::sin(0.5 * scene.t_s), 0.0);
    out.causality = scenes::Causality::kAdmittance;
    out.v_d_W = Eigen::Vector3d(0.0, 0.0, 5.67e-6 * f_self[i].z() * f_self[i].z());
    out.f_d_W.setZero();
    fx = StrategyEffects{};
    const auto t0 = Clock::now();
    s->Apply(p, in, out, fx);
    const auto t1 = Clock::now();
    ns[i] = std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count();
  }
  rt::AllocCounter::DisarmThisThread();
  const uint64_t allocations = rt::AllocCounter::ArmedAllocations() - before;
  // The same loop timed as a whole: the mean without the per-call clock reads.
  s->Reset();
  const auto b0 = Clock::now();
  for (int k = 0; k < n; ++k) {
    const size_t i = static_cast<size_t>(k);
    scene.self.f_meas_W = f_self[i];
    scene.peer.f_meas_W = f_peer[i];
    out.causality = scenes::Causality::kAdmittance;
    out.v_d_W.z() = 5.67e-6 * f_self[i].z() * f_self[i].z();
    fx = StrategyEffects{};
    s->Apply(p, in, out, fx);
  }
  const auto b1 = Clock::now();
  json j = Stats(std::move(ns), allocations);
  j["batch_mean_us"] =
      1e-3 * std::chrono::duration_cast<std::chrono::nanoseconds>(b1 - b0).count() / n;
  return j;
}

json TimeTrainerModel(int n) {
  TrainerModelDeviceConfig c;
  c.accept_non_passive = true;  // Table 3.4's initial state has d < 0
  c.reference.t_s = {0.0, 1.2, 1.3, 6.3};
  c.reference.v_mps = {0.02, 0.02, 0.01, 0.01};
  TrainerModelDevice d(DrillingTrainerModel(), c);
  device::DeviceCommand cmd;
  core::ToolState s;
  std::vector<int64_t> ns(static_cast<size_t>(n));
  const uint64_t before = rt::AllocCounter::ArmedAllocations();
  rt::AllocCounter::ArmThisThread();
  for (int k = 0; k < n; ++k) {
    cmd.shown.trial = 1 + static_cast<uint32_t>(k / 8000);  // a new trial every 8 s
    cmd.shown.pause = k % 1000 >= 900;
    const auto t0 = Clock::now();
    d.Write(cmd);
    d.Read(s);
    const auto t1 = Clock::now();
    ns[static_cast<size_t>(k)] =
        std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count();
  }
  rt::AllocCounter::DisarmThisThread();
  return Stats(std::move(ns), rt::AllocCounter::ArmedAllocations() - before);
}

// ---- 2. §4.3.3 simulation ----------------------------------------------------------------

struct SimConfig {
  bool button = true;
  bool pause_play = false;
  /// false (thesis): v_s = α·v_t with v_t the model's velocity (0 while paused); true: the
  /// student follows α·v_t,ref and does not stop when the model pauses (extra variant).
  bool student_follows_reference = false;
  double alpha = 0.7;              ///< v_s = α·v_t: the student is too slow
  double kp = 1.0;                 ///< eq. 4.8 student gain
  double lag_s = 0.2;              ///< eq. 4.8 T_s
  double dead_time_s = 0.15;       ///< eq. 4.8 τ
  double b_arm_Nspm = 100.0;       ///< impedance correction force → velocity through the arm
  double position_noise_m = 2e-4;  ///< ν on p_s
  double force_noise_N = 0.3;      ///< student force sensor noise
  uint32_t seed = 1;
  std::string trace;  ///< CSV of the run (t, x_t, x_s, v_t, v_s, f_t, f_s, T_c, pause, state)
};

struct SimResult {
  double squared_error = 0.0, duration_s = 0.0, end_force_N = 0.0, end_trainer_force_N = 0.0;
  double paused_s = 0.0;
  bool finished = false;
  // The mechanism of pause/play (pause/play modes only): pauses that ended, how many ended
  // because the student came back within tolerance (the others: max_pause_s ran out), and the
  // mean change of |f_t − f_s| from a pause's first to its last tick (< 0: he caught up).
  int pauses = 0, pauses_ended_by_student = 0;
  double pause_error_change_N = 0.0;
  std::vector<double> t, f_t, f_s, pause;  ///< the run, with --trace (for the SVG)
};

SimResult Simulate(const SimConfig& c) {
  constexpr double kDt = 1e-3;
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // travel / thrust axis
  identification::Model model = c.button ? PushButtonTrainerModel() : DrillingTrainerModel();
  TrainerModelDeviceConfig dc;
  dc.accept_non_passive = true;  // both tables have a non-passive state
  double travel_m = 0.0, nominal_s = 0.0;
  if (c.button) {
    dc.v_ref_mps = 0.02;  // 10 cm in 5 s (expert trials 4.5–6 s)
    travel_m = 0.10;
  } else {
    // From the collision (sw12) on: the drilling phase, state 1 of Table 3.4 at its entry
    // threshold. The state is set, not only the position: a run that starts on the 0 → 1
    // threshold never crosses it (a crossing starts below it), and the model stayed in state 0,
    // the approach (f ≈ 449·x − 260·ẋ − 33.5: 19.6 N at the entry, a position spring).
    model.initial_state = 1;
    model.initial_position = 0.124;
    dc.v_ref_mps = 0.01;  // 42 N ⇒ 1 cm/s (eq. 2.23)
    travel_m = 0.05;      // to the end point 5 cm past the entry
  }
  nominal_s = travel_m / dc.v_ref_mps;
  TrainerModelDevice trainer(model, dc);
  scenes::PushButtonConfig bc;
  bc.push_dir_W = axis;
  scenes::PushButtonScene button(bc, scenes::DeviceLimits{});
  const double lambda = scenes::DrillingConfig{}.lambda;

  auto fvl = MakeStrategy("fvl_model");
  StrategyParams p;
  scenes::SceneInput scene;
  scene.peer_valid = true;
  StrategyInput in;
  in.role = Role::kStudent;
  in.scene = &scene;
  in.task_axis_W = axis;

  std::mt19937 rng(c.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const int delay = static_cast<int>(std::lround(c.dead_time_s / kDt));
  std::vector<double> u_hist(static_cast<size_t>(delay + 1), 0.0);  // eq. 4.8 dead time
  size_t u_head = 0;
  double x_s = c.button ? 0.0 : 0.0, s_r = 0.0;  // student travel past the start, reaction
  device::DeviceCommand cmd;
  cmd.shown.trial = 1;
  core::ToolState t_state;
  trainer.Write(cmd);
  trainer.Read(t_state);
  const Eigen::Vector3d start = t_state.p_W;
  SimResult r;
  bool pause = false;
  int pause_start = -1;  // tick of the running pause's first tick
  double pause_start_abs_e = 0.0, last_abs_e = 0.0, change_sum = 0.0;
  const int cap = static_cast<int>(std::lround(4.0 * nominal_s / kDt));
  std::ofstream trace;
  if (!c.trace.empty()) {
    trace.open(c.trace);
    if (!trace) throw core::InputError("--trace: cannot write '" + c.trace + "'");
    trace << "t,x_t,x_s,v_t,v_s,f_t,f_s,T_c,pause,state\n";
  }
  int k = 0;
  for (; k < cap; ++k) {
    // Trainer model: advances unless paused (pause/play only).
    cmd.shown.pause = c.pause_play && pause;
    trainer.Write(cmd);
    trainer.Read(t_state);
    const double f_t = t_state.f_meas_W.dot(axis);
    const double v_t = c.student_follows_reference ? dc.v_ref_mps : t_state.v_W.dot(axis);
    const double x_t = (t_state.p_W - start).dot(axis);
    // Student: v_s = α·v_t + S_r; p_s = ∫v_s + ν; force = VE output + noise.
    const double v_s = c.alpha * v_t + s_r;
    x_s += v_s * kDt;
    const double p_s = x_s + c.position_noise_m * n01(rng);
    // Done when the button is through (the wall) / the end point is reached, by the model or
    // the student (this tick no longer counts).
    if (x_t >= travel_m || p_s >= travel_m) {
      r.finished = true;
      break;
    }
    double f_ve = 0.0;
    if (c.button) {
      uint32_t layer = 0;
      f_ve = button.Force(p_s, v_s, &layer, nullptr);
    } else {
      f_ve = v_s > 0.0 ? std::sqrt(v_s / lambda) : 0.0;  // inverse of eq. 2.23
    }
    const double f_s = f_ve + c.force_noise_N * n01(rng);
    // The strategy on the student node.
    scene.t_s = k * kDt;
    scene.self.f_meas_W = f_s * axis;
    scene.peer.f_meas_W = f_t * axis;
    scenes::SceneOutput out;
    out.causality = c.button ? scenes::Causality::kImpedance : scenes::Causality::kAdmittance;
    StrategyEffects fx;
    fvl->Apply(p, in, out, fx);
    const double e = f_t - f_s;
    if (c.pause_play && fx.pause_model != pause) {
      if (fx.pause_model) {
        pause_start = k;
        pause_start_abs_e = std::abs(e);
      } else if (pause_start >= 0) {
        // Ended this tick: by the student unless it lasted max_pause_s (the strategy's cap).
        ++r.pauses;
        if ((k - pause_start) * kDt < p.max_pause_s - 0.5 * kDt) ++r.pauses_ended_by_student;
        change_sum += last_abs_e - pause_start_abs_e;
      }
    }
    last_abs_e = std::abs(e);
    pause = fx.pause_model;
    const double t_c = fx.correction_W.dot(axis);  // eq. 4.3: force (button) or velocity
    const double u = c.button ? t_c / c.b_arm_Nspm : t_c;
    // eq. 4.8: T_s·Ṡ_r + S_r = K_p·u(t − τ).
    u_hist[u_head] = u;
    u_head = (u_head + 1) % u_hist.size();
    const double u_delayed = u_hist[u_head];
    s_r += kDt / c.lag_s * (c.kp * u_delayed - s_r);
    r.squared_error += e * e * kDt;
    if (trace.is_open()) {
      trace << k * kDt << "," << x_t << "," << p_s << "," << v_t << "," << v_s << "," << f_t << ","
            << f_s << "," << t_c << "," << pause << "," << trainer.state() << "\n";
      r.t.push_back(k * kDt);
      r.f_t.push_back(f_t);
      r.f_s.push_back(f_s);
      r.pause.push_back(pause ? 1.0 : 0.0);
    }
    r.end_force_N = f_s;
    r.end_trainer_force_N = f_t;
  }
  r.duration_s = k * kDt;
  if (r.pauses > 0) r.pause_error_change_N = change_sum / r.pauses;
  r.paused_s = c.pause_play ? trainer.paused_ticks() * kDt : 0.0;
  return r;
}

int Main(int argc, char** argv) {
  CLI::App app{
      "training_bench: cost of every training strategy and of the trainer model device, and "
      "the thesis §4.3.3 FVL feed-forward vs pause/play simulation (JSON to stdout or --json)"};
  std::string json_path;
  int iterations = 100000;
  bool smoke = false;
  uint32_t seed = 1;
  std::string trace_dir;
  app.add_option("--json", json_path, "write the JSON to this file (default: stdout)");
  app.add_option("--iterations", iterations, "timed calls per strategy")
      ->check(CLI::Range(100, 10000000))
      ->capture_default_str();
  app.add_option("--seed", seed, "noise seed of the simulation")->capture_default_str();
  app.add_option("--trace", trace_dir,
                 "write the §4.3.3 runs as CSV files <task>_<mode>.csv (t, x_t, x_s, v_t, v_s, "
                 "f_t, f_s, T_c, pause, state) and SVG plots <task>_<mode>.svg into this "
                 "directory");
  app.add_flag("--smoke", smoke, "2 000 timed calls per strategy (ctest)");
  CLI11_PARSE(app, argc, argv);
  if (smoke) iterations = 2000;
  if (!trace_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(trace_dir, ec);
    if (ec) throw core::InputError("--trace: cannot create directory '" + trace_dir + "'");
  }
  if (!json_path.empty()) {
    std::ofstream probe(json_path, std::ios::app);
    if (!probe) throw core::InputError("--json: cannot write '" + json_path + "'");
  }
  FILE* text = json_path.empty() ? stderr : stdout;  // the summary never mixes with JSON
  json out;
  out["machine"] = {{"cpu", CpuModel()}, {"cores", std::thread::hardware_concurrency()}};
  out["config"] = {
      {"iterations", iterations}, {"seed", seed}, {"alloc_counter", rt::AllocCounter::Available()}};
  std::fprintf(text, "strategy Apply() per call [us]:\n");
  for (const auto& name : StrategyNames()) {
    const json j = TimeStrategy(name, iterations, seed);
    out["strategy_step_us." + name] = j;
    std::fprintf(text, "  %-14s p50 %6.3f  p99 %6.3f  max %9.3f  batch %6.3f  allocations %llu\n",
                 name.c_str(), j["p50"].get<double>(), j["p99"].get<double>(),
                 j["max"].get<double>(), j["batch_mean_us"].get<double>(),
                 static_cast<unsigned long long>(j["allocations"].get<uint64_t>()));
  }
  const json tm = TimeTrainerModel(iterations);
  out["trainer_model_step_us"] = tm;
  std::fprintf(text, "  %-14s p50 %6.3f  p99 %6.3f  max %7.3f  allocations %llu\n", "trainer_model",
               tm["p50"].get<double>(), tm["p99"].get<double>(), tm["max"].get<double>(),
               static_cast<unsigned long long>(tm["allocations"].get<uint64_t>()));

  std::fprintf(text,
               "\nthesis §4.3.3 / Fig. 4.11–4.12, FVL trainer model (alpha 0.7, K_p 1, T_s 0.2 "
               "s, tau 0.15 s, f_tol 3 N):\n");
  std::fprintf(text, "  %-9s %-22s %14s %10s %9s %9s %8s %5s %14s %9s\n", "task", "mode",
               "sq_err[N2s]", "duration_s", "end_f_s", "end_f_t", "paused_s", "done",
               "pauses(student)", "d|e|_N");
  for (const bool button : {true, false}) {
    const std::string task = button ? "button" : "drilling";
    SimResult res[3];
    for (const int pp : {0, 1, 2}) {
      SimConfig c;
      c.button = button;
      c.pause_play = pp > 0;
      c.student_follows_reference = pp == 2;
      c.seed = seed;
      const std::string mode = pp == 0   ? "feedforward"
                               : pp == 1 ? "pauseplay"
                                         : "pauseplay_student_ref";
      if (!trace_dir.empty()) c.trace = trace_dir + "/" + task + "_" + mode + ".csv";
      const SimResult r = Simulate(c);
      res[pp] = r;
      if (!trace_dir.empty()) {
        // Forces and the pause flag over time, beside the CSV.
        plot::Plot pl;
        pl.title = "thesis 4.3.3, " + task + ", " + mode + " (pause flag x 10 N)";
        pl.x_label = "t [s]";
        pl.y_label = "force [N]";
        std::vector<double> pause10(r.pause.size());
        for (size_t i = 0; i < r.pause.size(); ++i) pause10[i] = 10.0 * r.pause[i];
        pl.series = {{"f_t (trainer model)", r.t, r.f_t, false},
                     {"f_s (student)", r.t, r.f_s, false},
                     {pp == 0 ? "pause decision (not applied)" : "pause", r.t, pause10, false}};
        const std::string svg = trace_dir + "/" + task + "_" + mode + ".svg";
        std::ofstream f(svg);
        if (!f) throw core::InputError("--trace: cannot write '" + svg + "'");
        f << plot::RenderSvg(pl);
      }
      out["fvl_pause_play." + task + "." + mode] = {
          {"squared_error", r.squared_error},
          {"duration_s", r.duration_s},
          {"end_force_N", r.end_force_N},
          {"end_trainer_force_N", r.end_trainer_force_N},
          {"paused_s", r.paused_s},
          {"finished", r.finished},
          {"pauses", r.pauses},
          {"pauses_ended_by_student", r.pauses_ended_by_student},
          {"pause_error_change_N", r.pause_error_change_N}};
      std::fprintf(text, "  %-9s %-22s %14.1f %10.2f %9.1f %9.1f %8.2f %5s %9d (%3d) %9.1f\n",
                   task.c_str(), mode.c_str(), r.squared_error, r.duration_s, r.end_force_N,
                   r.end_trainer_force_N, r.paused_s, r.finished ? "yes" : "cap", r.pauses,
                   r.pauses_ended_by_student, r.pause_error_change_N);
    }
    std::fprintf(text,
                 "  %-9s thesis (push-button): pause/play lower squared error (here %s) and "
                 "longer (here %s); end force ca. 35 N pause/play vs ca. 45 N feed-forward "
                 "(here %.1f vs %.1f N)\n",
                 "", res[1].squared_error < res[0].squared_error ? "yes" : "NO",
                 res[1].duration_s > res[0].duration_s ? "yes" : "NO", res[1].end_force_N,
                 res[0].end_force_N);
  }
  out["fvl_pause_play.thesis"] = {
      {"finding", "pause/play: lower squared error, longer duration (Fig. 4.12)"},
      {"end_force_N", {{"pauseplay", 35.0}, {"feedforward", 45.0}}}};
  if (json_path.empty()) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::ofstream f(json_path);
    f << out.dump(2) << "\n";
  }
  return 0;
}

}  // namespace
}  // namespace hvt::training

int main(int argc, char** argv) {
  try {
    return hvt::training::Main(argc, argv);
  } catch (const hvt::core::InputError& e) {
    std::fprintf(stderr, "training_bench: %s\n", e.what());
    return hvt::core::kExitUsage;
  }
}
