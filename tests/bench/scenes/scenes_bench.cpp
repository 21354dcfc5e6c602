// scenes_bench --json FILE [--iterations N] [--seed K]
//
// Times, per call, with CLOCK_MONOTONIC:
//   fem_solve_us        FemModel::Solve of the default saw blade (40×5 = 200 elements, 480 free
//                       DOFs): banded back-substitution of a random load vector;
//   massspring_step_us  DeformableBoxScene::Update with the sphere pressed into the surface
//                       (contact + springs + one explicit Euler step of 121 nodes);
//   scene_update_us.<name>  every scene's Update() on inputs that keep it in its expensive
//                       state (contact / drilling / pressed / loaded).
// Prints a summary and writes JSON {key: {n, p50, p90, p99, max, mean}} plus the machine and
// model sizes. Benchmarks never assert; compare against the 1 ms haptic period yourself.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "hvt/core/clock.hpp"
#include "hvt/core/error.hpp"
#include "hvt/scenes/factory.hpp"
#include "hvt/scenes/saw_blade.hpp"

namespace hvt::scenes {
namespace {

using nlohmann::json;

json Stats(std::vector<int64_t> ns) {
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
              {"mean", 1e-3 * sum / static_cast<double>(ns.size())}};
}

std::string CpuModel() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown";
}

/// Inputs that keep each scene busy: in contact, pressed, loaded (fixed seed).
std::vector<SceneInput> Inputs(const std::string& name, size_t n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<SceneInput> v(n);
  for (size_t i = 0; i < n; ++i) {
    SceneInput& in = v[i];
    in.t_s = 1e-3 * static_cast<double>(i);
    in.self.v_W = 0.02 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    in.self.f_meas_W = Eigen::Vector3d(3 * u(rng), 3 * u(rng), 40 + 4 * u(rng));
    in.contact_valid = true;
    in.contact.in_contact = true;
    in.peer_valid = true;
    if (name == "drilling") {
      in.self.p_W = Eigen::Vector3d(0, 0, 0.02 + 1e-5 * static_cast<double>(i % 2000));
    } else if (name == "buttons") {
      in.self.p_W = Eigen::Vector3d(0, 0, -0.11 * static_cast<double>(i % 1000) / 1000.0);
    } else if (name == "wall") {
      in.self.p_W = Eigen::Vector3d(0.15 * (u(rng) + 1.0) / 2, 0, 0.065 + 0.004 * u(rng));
    } else if (name == "box") {
      in.self.p_W = Eigen::Vector3d(0.01 * u(rng), 0.01 * u(rng), 0.008 + 0.002 * u(rng));
    } else if (name == "saw") {
      in.self.q_WT = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
      in.self.p_W = Eigen::Vector3d(0.001 * u(rng), 0, 0.1 - 0.001 - 0.0005 * u(rng));
    } else {  // spring, load
      in.self.p_W = 0.05 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      in.peer.p_W = 0.05 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      in.peer.f_meas_W = Eigen::Vector3d(u(rng), u(rng), 10 + u(rng));
    }
  }
  return v;
}

std::vector<int64_t> TimeScene(Scene& scene, const std::vector<SceneInput>& inputs,
                               size_t iterations) {
  SceneOutput out;
  for (size_t k = 0; k < 1000; ++k) scene.Update(inputs[k % inputs.size()], out);  // warm-up
  std::vector<int64_t> ns;
  ns.reserve(iterations);
  for (size_t k = 0; k < iterations; ++k) {
    const SceneInput& in = inputs[k % inputs.size()];
    const int64_t t0 = core::MonotonicNs();
    scene.Update(in, out);
    ns.push_back(core::MonotonicNs() - t0);
  }
  return ns;
}

int Run(const std::string& json_path, size_t iterations, unsigned seed) {
  std::mt19937 rng(seed);
  json report;
  report["machine"] = {{"cpu", CpuModel()},
                       {"hardware_threads", std::thread::hardware_concurrency()}};
  report["iterations"] = iterations;

  // FEM back-substitution alone.
  const SawBladeConfig saw_cfg;
  const int64_t f0 = core::MonotonicNs();
  const auto model = BuildSawBladeModel(saw_cfg);
  const int64_t f1 = core::MonotonicNs();
  const fem::FemModel& fem = *model->fem;
  Eigen::VectorXd f(fem.num_dofs()), u(fem.num_dofs()), s(fem.num_free_dofs());
  std::normal_distribution<double> g;
  std::vector<int64_t> ns;
  ns.reserve(iterations);
  for (size_t k = 0; k < iterations + 1000; ++k) {
    for (int i = 0; i < 16; ++i) f[static_cast<int>(rng() % fem.num_dofs())] = g(rng);
    const int64_t t0 = core::MonotonicNs();
    fem.Solve(f, u, s);
    const int64_t t1 = core::MonotonicNs();
    if (k >= 1000) ns.push_back(t1 - t0);
  }
  report["fem_solve_us"] = Stats(ns);
  report["fem_model"] = {{"elements", fem.mesh().elements.size()},
                         {"nodes", fem.mesh().nodes.size()},
                         {"free_dofs", fem.num_free_dofs()},
                         {"half_bandwidth", fem.factor().bandwidth()},
                         {"build_and_factor_ms", 1e-6 * static_cast<double>(f1 - f0)}};

  for (const auto& name : SceneNames()) {
    auto scene = MakeScene(name, json(), DeviceLimits{});
    const auto inputs = Inputs(name, 4096, rng);
    auto times = TimeScene(*scene, inputs, iterations);
    if (name == "box") report["massspring_step_us"] = Stats(times);
    report["scene_update_us"][name] = Stats(std::move(times));
  }

  std::printf("scenes_bench: %zu iterations on %s\n", iterations, CpuModel().c_str());
  std::printf("  %-28s p50 %8.2f us  p99 %8.2f us  max %8.2f us\n", "fem_solve (200 el.)",
              report["fem_solve_us"]["p50"].get<double>(),
              report["fem_solve_us"]["p99"].get<double>(),
              report["fem_solve_us"]["max"].get<double>());
  std::printf("  %-28s p50 %8.2f us  p99 %8.2f us  max %8.2f us\n", "massspring_step (11x11)",
              report["massspring_step_us"]["p50"].get<double>(),
              report["massspring_step_us"]["p99"].get<double>(),
              report["massspring_step_us"]["max"].get<double>());
  for (const auto& name : SceneNames()) {
    const json& j = report["scene_update_us"][name];
    std::printf("  %-28s p50 %8.2f us  p99 %8.2f us  max %8.2f us\n", ("update " + name).c_str(),
                j["p50"].get<double>(), j["p99"].get<double>(), j["max"].get<double>());
  }
  std::ofstream out(json_path);
  if (!out) throw core::InputError(json_path + ": cannot open for writing");
  out << report.dump(2) << "\n";
  return 0;
}

}  // namespace
}  // namespace hvt::scenes

int main(int argc, char** argv) {
  CLI::App app{"Benchmark the haptic scenes (Update cost, FEM solve, mass-spring step)"};
  std::string json_path;
  size_t iterations = 20000;
  unsigned seed = 1;
  app.add_option("--json", json_path, "write the results to this JSON file")->required();
  app.add_option("--iterations", iterations, "timed calls per measurement")
      ->check(CLI::Range(size_t{1}, size_t{100000000}));
  app.add_option("--seed", seed, "random seed of the inputs");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : hvt::core::kExitUsage;
  }
  try {
    return hvt::scenes::Run(json_path, iterations, seed);
  } catch (const hvt::core::InputError& e) {
    std::fprintf(stderr, "scenes_bench: %s\n", e.what());
    return hvt::core::kExitUsage;
  }
}
