// coupling_bench --json FILE [--after S] [--smoke]
//
// The coupled spring scene under delay and loss (issue 10, part 4): two real HapticLoop objects
// (user 1 and user 2, PullSpringScene) on simulated displays with simulated hands, on the
// in-process transport, driven by Tick(now) on a virtual 1 kHz clock — deterministic, no
// sleeping. Each loop's LinkShaper delays (and drops) the peer's state; each loop's
// CouplingTdpa passivates its port, or only observes with TDPA off.
//
// A step: user 1 moves its hook 10 cm along the spring (0.2 m/s, from t = 0.5 s) and holds;
// user 2 holds still. Over delays 0/10/25/50 ms × loss 0/10 %, with and without TDPA:
//   energy_J_max     max over t of (spring energy of the true positions + Σ PC dissipation) [J]
//   amplitude_ratio  half peak-to-peak elongation in the last 2 s / in the first 2 s after
//                    the step is complete (≤ 1: the oscillation does not grow)
//   w_min_J          min over t of the coupling's true two-port energy Σ(E_in − E_out) [J]
// Keys: fault.spring_tdpa.<delay>_<loss>.* and fault.spring_plain.<delay>_<loss>.* for the
// stressed coupling (k = 1000 N/m, hands 800 N/m, 10 Ns/m: where the plain coupling goes
// unstable), fault.spring_default_tdpa/plain.* for the scene's defaults (k = 200 N/m, hands
// 800 N/m, 60 Ns/m). A benchmark: it prints and writes, it never asserts.

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "hvt/core/error.hpp"
#include "hvt/device/simulated_display.hpp"
#include "hvt/haptics/haptic_loop.hpp"
#include "hvt/scenes/two_user.hpp"
#include "hvt/transport/transport.hpp"

namespace hvt {
namespace {

struct Case {
  double k_Npm;
  double grip_k_Npm;
  double grip_d_Nspm;
  double delay_ms;
  double loss;
  bool tdpa;
};

struct Result {
  double energy_J_max = 0.0, amplitude_ratio = 0.0, w_min_J = 0.0, dissipated_J = 0.0;
  double amplitude_first_m = 0.0, amplitude_last_m = 0.0;
  uint64_t dropped = 0;
};

Result Run(const Case& c, double after_s, int domain) {
  constexpr double kDt = 1e-3;
  constexpr double kStart = 0.5, kStep = -0.10, kSpeed = 0.2;
  transport::TransportConfig tc;
  tc.vendor = transport::Vendor::kInProcess;
  tc.domain_id = domain;
  auto part = transport::CreateParticipant(tc);

  scenes::DeviceLimits sd;
  device::SimulatedDisplayConfig dc;
  sd.b_md_Nspm = dc.kd_Ns_per_m;
  sd.max_force_N = dc.limits.max_force_N;
  sd.max_velocity_mps = dc.limits.max_velocity_mps;
  sd.moving_mass_kg = dc.mass_kg;
  std::unique_ptr<device::SimulatedDisplay> dev[2];
  std::unique_ptr<scenes::PullSpringScene> scene[2];
  std::unique_ptr<haptics::HapticLoop> loop[2];
  const char* names[2] = {"student", "trainer"};
  for (int i = 0; i < 2; ++i) {
    char op[200];
    std::snprintf(op, sizeof op, "track:to=%g,speed=%g,stiffness=%g,damping=%g,axis=x,start=%g",
                  i == 0 ? kStep : 0.0, kSpeed, c.grip_k_Npm, c.grip_d_Nspm, kStart);
    device::SimulatedDisplayConfig d = dc;
    d.human = device::ParseOperator(op);
    d.seed = 10 + static_cast<uint64_t>(i);
    dev[i] = std::make_unique<device::SimulatedDisplay>(d);
    scenes::PullSpringConfig s;
    s.user = i + 1;
    s.k_Npm = c.k_Npm;
    scene[i] = std::make_unique<scenes::PullSpringScene>(s, sd);
    haptics::HapticLoopConfig lc;
    lc.user = names[i];
    lc.peer = names[1 - i];
    lc.role = i == 0 ? core::WireRole::kStudent : core::WireRole::kTrainer;
    lc.publish = haptics::HapticLoopConfig::Publish::kInline;  // the in-process transport delivers
                                                               // on the writer's thread
    lc.scene_device = sd;
    lc.link.delay_ms = c.delay_ms;
    lc.link.loss = c.loss;
    lc.link.seed = 100 + static_cast<uint64_t>(i);
    lc.tdpa.enable = c.tdpa;
    loop[i] = std::make_unique<haptics::HapticLoop>(lc, *part, *dev[i], *scene[i]);
  }
  const double t_hold = kStart + std::abs(kStep) / kSpeed;
  const long n_end = std::lround((t_hold + after_s) / kDt);
  double first_min = 1e9, first_max = -1e9, last_min = 1e9, last_max = -1e9;
  Result r;
  core::ToolState st[2];
  Eigen::Vector3d p0[2];
  for (int i = 0; i < 2; ++i) {
    dev[i]->Read(st[i]);
    p0[i] = st[i].p_W;
  }
  for (long n = 0; n < n_end; ++n) {
    const int64_t now = (n + 1) * 1'000'000;  // virtual clock; 0 means "not started" to a loop
    for (auto& l : loop) l->Tick(now);
    for (int i = 0; i < 2; ++i) dev[i]->Read(st[i]);
    const double e = (st[1].p_W - p0[1]).x() - (st[0].p_W - p0[0]).x();  // elongation (+: apart)
    double w = 0.0, dissipated = 0.0;
    for (auto& l : loop) {
      w += l->tdpa().energy_in_J() - l->tdpa().energy_out_J();
      dissipated += l->tdpa().dissipated_J();
    }
    const double f_spring = std::min(c.k_Npm * std::abs(e), sd.max_force_N);
    const double stored = f_spring < sd.max_force_N
                              ? 0.5 * c.k_Npm * e * e
                              : 0.5 * sd.max_force_N * sd.max_force_N / c.k_Npm +
                                    sd.max_force_N * (std::abs(e) - sd.max_force_N / c.k_Npm);
    r.energy_J_max = std::max(r.energy_J_max, stored + dissipated);
    r.w_min_J = std::min(r.w_min_J, w);
    r.dissipated_J = dissipated;
    const double t = static_cast<double>(n + 1) * kDt;
    if (t >= t_hold && t < t_hold + 2.0) {
      first_min = std::min(first_min, e);
      first_max = std::max(first_max, e);
    }
    if (t >= t_hold + after_s - 2.0) {
      last_min = std::min(last_min, e);
      last_max = std::max(last_max, e);
    }
  }
  r.amplitude_first_m = 0.5 * (first_max - first_min);
  r.amplitude_last_m = 0.5 * (last_max - last_min);
  r.amplitude_ratio = r.amplitude_last_m / std::max(r.amplitude_first_m, 1e-9);
  const nlohmann::json stats = loop[0]->StatsJson();
  r.dropped = stats["link"]["dropped"].get<uint64_t>();
  for (auto& l : loop) l.reset();  // readers and writers before the participant
  return r;
}

std::string Machine() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown";
}

int Main(int argc, char** argv) {
  CLI::App app{"Coupled spring scene under delay and loss, with and without TDPA"};
  std::string json_path;
  double after_s = 8.0;
  bool smoke = false;
  app.add_option("--json", json_path, "write the results to this JSON file");
  app.add_option("--after", after_s, "simulated time after the step [s], >= 2")
      ->check(CLI::Range(2.0, 600.0))
      ->capture_default_str();
  app.add_flag("--smoke", smoke, "short run (2 s after the step) for ctest");
  CLI11_PARSE(app, argc, argv);
  if (smoke) after_s = 2.0;
  if (!json_path.empty()) {
    std::ofstream probe(json_path, std::ios::app);
    if (!probe) {
      std::fprintf(stderr, "coupling_bench: cannot write '%s'\n", json_path.c_str());
      return core::kExitUsage;
    }
  }
  nlohmann::json out;
  out["machine"] = {{"cpu", Machine()}, {"cores", std::thread::hardware_concurrency()}};
  out["config"] = {{"after_s", after_s},
                   {"step_m", -0.10},
                   {"stressed", {{"k_Npm", 1000.0}, {"grip_Npm", 800.0}, {"grip_Nspm", 10.0}}},
                   {"default", {{"k_Npm", 200.0}, {"grip_Npm", 800.0}, {"grip_Nspm", 60.0}}}};
  int domain = 0;
  std::printf("%-22s %6s %5s %14s %16s %10s %10s\n", "set", "delay", "loss", "energy_J_max",
              "amplitude_ratio", "w_min_J", "diss_J");
  for (const bool stressed : {true, false}) {
    for (const bool tdpa : {true, false}) {
      const std::string set =
          std::string(stressed ? "spring_" : "spring_default_") + (tdpa ? "tdpa" : "plain");
      for (const double d : {0.0, 10.0, 25.0, 50.0}) {
        for (const double loss : {0.0, 0.1}) {
          const Case c{stressed ? 1000.0 : 200.0, 800.0, stressed ? 10.0 : 60.0, d, loss, tdpa};
          const Result r = Run(c, after_s, domain++);
          const std::string key = std::to_string(static_cast<int>(d)) + "_" +
                                  std::to_string(static_cast<int>(std::lround(loss * 100)));
          out["fault." + set + "." + key] = {{"energy_J_max", r.energy_J_max},
                                             {"amplitude_ratio", r.amplitude_ratio},
                                             {"amplitude_first_m", r.amplitude_first_m},
                                             {"amplitude_last_m", r.amplitude_last_m},
                                             {"w_min_J", r.w_min_J},
                                             {"dissipated_J", r.dissipated_J},
                                             {"dropped", r.dropped}};
          std::printf("%-22s %4.0fms %4.0f%% %14.3f %16.3f %10.3f %10.3f\n", set.c_str(), d,
                      100 * loss, r.energy_J_max, r.amplitude_ratio, r.w_min_J, r.dissipated_J);
        }
      }
    }
  }
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    f << out.dump(2) << "\n";
  }
  return 0;
}

}  // namespace
}  // namespace hvt

int main(int argc, char** argv) {
  try {
    return hvt::Main(argc, argv);
  } catch (const hvt::core::InputError& e) {
    std::fprintf(stderr, "coupling_bench: %s\n", e.what());
    return hvt::core::kExitUsage;
  }
}
