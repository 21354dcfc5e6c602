// Forward-run bench on real recordings of human force and position (the CSVs of
// common/domain/identification/test/testdata/real, see its README.md).
//   identification_forward_bench [--data DIR] [--json FILE] [--neighbors N] [--threads N]
//                                [--models DIR]   (writes every model,
//                                <recording>.<method>.<s>.json)
// For every recording (t, x, xd, f) and every method {kmeans, wkm, ssimp} at 2 and 3 states:
// identifies a model with regressors xd, x, 1 (the skillid defaults otherwise), runs it forward
// along the recorded velocity as the haptic node does (Simulate() without a position, from the
// first recorded x) and compares its force with the recorded one. Prints a table to stdout and
// writes JSON with nested objects
//   identification.forward_ratio.<recording>.<method>.<states>  forward mean|e| / ident mean|e|
//   identification.forward_mean_abs_e_N.<recording>.<method>.<states>
//   identification.ident_mean_abs_e_N.<recording>.<method>.<states>
//   identification.forward_at_recorded_x_mean_abs_e_N...  the model along the recorded x instead
//   identification.error.<recording>.<method>.<states>  (only where identification threw)
// WKM chooses c from the data as skillid does (--neighbors N: c = N for every recording). Progress
// goes to stderr.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench_common.hpp"
#include "hvt/identification/identify.hpp"
#include "hvt/identification/simulate.hpp"

#ifndef HVT_REAL_RECORDINGS_DIR
#define HVT_REAL_RECORDINGS_DIR ""
#endif

namespace {

using namespace hvt::identification;
namespace fs = std::filesystem;

struct Cell {
  double ident = NAN, forward = NAN, at_x = NAN;
  std::string error;
};

std::vector<fs::path> Recordings(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".csv") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

Cell Run(const CsvTable& table, const std::string& method, int states, int neighbors,
         const std::string& models_path) {
  Cell c;
  try {
    IdentifyConfig ic;  // skillid identify's defaults (seed 1, restarts, w = 20)
    ic.method = method;
    ic.states = states;
    ic.regression.regressors = {"xd", "x", "1"};
    // WKM local datasets: skillid's default, c from the data (Identify(): max(10, n/14),
    // doubled while singular), unless --neighbors gives c.
    ic.wkm.neighbors = neighbors > 0 ? neighbors : 0;
    const Regression reg = BuildRegression(table, ic.regression);
    Model m = Identify(reg, ic);
    c.ident = m.mean_abs_error;
    if (!models_path.empty()) SaveModel(m, models_path);
    m.initial_position = reg.position[0];
    SimulationInput in;  // as the haptic node: the velocity only, the position integrated
    in.t = reg.t;
    in.velocity = reg.velocity;
    const SimulationResult r = Simulate(m, in);
    c.forward = (r.force - reg.y).array().abs().mean();
    // Diagnosis: the same model along the recorded position (its own switching, as `skillid
    // report`), which separates switching from the drift of the integrated position.
    in.position = reg.position;
    const SimulationResult rx = Simulate(m, in);
    c.at_x = (rx.force - reg.y).array().abs().mean();
  } catch (const std::exception& e) {
    c.error = e.what();
  }
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = HVT_REAL_RECORDINGS_DIR, json_path, models_dir;
  int neighbors = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--data" && i + 1 < argc) {
      data = argv[++i];
    } else if (a == "--neighbors" && i + 1 < argc) {
      const std::string v = argv[++i];
      char* end = nullptr;
      const long c = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || c < 4 || c > 1000000) {
        std::cerr << "identification_forward_bench: --neighbors '" << v
                  << "' is not a whole number in 4..1000000 (WKM local dataset size c)\n";
        return 2;
      }
      neighbors = static_cast<int>(c);
    } else if (a == "--json" && i + 1 < argc) {
      json_path = argv[++i];
    } else if (a == "--models" && i + 1 < argc) {
      models_dir = argv[++i];
    } else if (a == "--threads" && i + 1 < argc) {
      hvt::bench::TakeThreads(argv, i);
    } else {
      std::cerr << "usage: identification_forward_bench [--data DIR] [--json FILE] "
                   "[--neighbors N] [--threads N] [--models DIR]\n";
      return 2;
    }
  }
  std::error_code ec;
  if (data.empty() || !fs::is_directory(data, ec)) {
    std::cerr << "identification_forward_bench: --data '" << data
              << "' is not a directory (give the folder of the recordings' CSV files)\n";
    return 2;
  }
  const std::vector<fs::path> files = Recordings(data);
  if (files.empty()) {
    std::cerr << "identification_forward_bench: --data '" << data << "' has no .csv files\n";
    return 2;
  }

  const std::vector<std::string> methods = {"kmeans", "wkm", "ssimp"};
  const std::vector<int> state_counts = {2, 3};
  nlohmann::ordered_json ratio, fwd, ident, at_x, errors;
  std::printf("%-20s %-7s %6s %12s %14s %8s %14s\n", "recording", "method", "states", "ident |e| N",
              "forward |e| N", "ratio", "at rec. x |e|");
  for (const fs::path& file : files) {
    const std::string name = file.stem().string();
    CsvTable table;
    try {
      table = ReadCsvFile(file.string());
      table.source = file.filename().string();  // messages name the file, not this machine's path
    } catch (const std::exception& e) {
      std::cerr << "identification_forward_bench: " << e.what() << '\n';
      return 2;
    }
    for (const std::string& method : methods) {
      for (int s : state_counts) {
        std::cerr << "forward_bench: " << name << " " << method << " s=" << s << " ..."
                  << std::endl;
        const std::string key = std::to_string(s);
        const Cell c = Run(
            table, method, s, neighbors,
            models_dir.empty()
                ? std::string()
                : (fs::path(models_dir) / (name + "." + method + "." + key + ".json")).string());
        if (!c.error.empty()) {
          errors[name][method][key] = c.error;
          std::printf("%-20s %-7s %6d  error: %s\n", name.c_str(), method.c_str(), s,
                      c.error.c_str());
          continue;
        }
        const double r = c.forward / c.ident;
        ratio[name][method][key] = r;
        fwd[name][method][key] = c.forward;
        ident[name][method][key] = c.ident;
        at_x[name][method][key] = c.at_x;
        std::printf("%-20s %-7s %6d %12.4g %14.4g %8.3g %14.4g\n", name.c_str(), method.c_str(), s,
                    c.ident, c.forward, r, c.at_x);
        std::fflush(stdout);
      }
    }
  }

  if (!json_path.empty()) {
    nlohmann::ordered_json j;
    auto& id = j["identification"];
    id["forward_ratio"] = ratio;
    id["forward_mean_abs_e_N"] = fwd;
    id["ident_mean_abs_e_N"] = ident;
    id["forward_at_recorded_x_mean_abs_e_N"] = at_x;
    if (!errors.empty()) id["error"] = errors;
    if (!hvt::bench::WriteJson(j, json_path)) return 2;
  }
  return 0;
}
