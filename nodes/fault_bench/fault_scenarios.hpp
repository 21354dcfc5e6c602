#pragma once
// fault_bench: fault scenarios run as real processes (haptic_node, vr_server) on loopback,
// measured from the nodes' own trial records (tick times on CLOCK_MONOTONIC, one host).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hvt::faultbench {

struct Options {
  std::string trainer_dds = "cyclonedds";
  std::string student_dds = "cyclonedds";
  std::string workdir;  ///< logs, records, JSON of every process
  int domain = 90;
  bool quiet = false;
  std::vector<std::string> scenarios;  ///< empty = all
};

/// The scenario names, in the order they run.
const std::vector<std::string>& ScenarioNames();

/// Runs one scenario; returns its figures (keys as in the README, without the "fault." prefix
/// of the top-level JSON). Throws std::runtime_error when a process fails.
nlohmann::json RunScenario(const std::string& name, const Options& o);

/// The soak: vr_server and two nodes coupled in the spring scene for `seconds`, with a CPU
/// hog and cyclictest beside them; RSS growth, loop allocations, missed deadlines.
nlohmann::json RunSoak(const Options& o, double seconds, bool realtime);

/// One column-addressable CSV trial record (haptic_node --record).
struct Record {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::size_t Col(const std::string& name) const;  ///< throws naming the column
};
Record ReadRecord(const std::string& path);

}  // namespace hvt::faultbench
