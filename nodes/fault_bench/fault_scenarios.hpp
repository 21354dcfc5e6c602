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

/// Rows of the sensor's running median: the measured force is the median of its own row and
/// the two before and after (per axis, clamped at the record's ends).
constexpr std::size_t kMedianHalfRows = 2;

/// The largest single-tick change of the display force between two consecutive rows in
/// [from_ns, to_ns] (both rows inside), per pair of rows:
/// - both rows impedance (`causality` 0): the force the node commanded, `f_render_*`;
/// - either row admittance (1: the load grip, drilling): the display renders a velocity and
///   `f_render` is 0, so the force the hand actually feels, the sensor's `fx..fz` (simulated
///   display: the simulated arm's spring/damper force on the handle), per axis through a
///   running median of 2·kMedianHalfRows + 1 rows. The median keeps a step (and a monotone
///   rise) tick for tick and removes the sensor's white noise: σ = 0.2 N per axis gives
///   single-tick steps of 1.4 N in 3 s of raw readings with nothing happening. Only a
///   spike that returns within kMedianHalfRows rows is not seen; a 23 kg display under a
///   velocity command cannot move the handle and back within 2 ms.
struct DisplayStep {
  double max_step_N = 0.0;
  std::size_t row = 0;             ///< the later row of the largest step (rows.size(): none)
  std::string source;              ///< "f_render", "f_meas" or "f_render+f_meas" (both kinds)
  double raw_f_meas_step_N = 0.0;  ///< the same admittance pairs on the raw sensor readings
};
DisplayStep MaxDisplayStep(const Record& rec, double from_ns, double to_ns);

}  // namespace hvt::faultbench
