// switch_bench: every switch pair of docs/measurements/switches.md, one mid-trial switch each
// on the product's loop objects (switch_harness.hpp), printed as nested JSON:
//   {"switch": {"control_to_fd1": {"max_df_after_N": …, …}, …}}
//   build/nodes/session/switch_bench [--at SECONDS] [--student INDEX]
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "switch_harness.hpp"

int main(int argc, char** argv) {
  double at = 4.0;
  unsigned student = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--at" && i + 1 < argc) {
      at = std::atof(argv[++i]);
    } else if (a == "--student" && i + 1 < argc) {
      student = static_cast<unsigned>(std::atoi(argv[++i]));
    } else {
      std::cerr << "switch_bench: unknown argument '" << a
                << "' (accepted: --at SECONDS, --student INDEX)\n";
      return 2;
    }
  }
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {"control", "fd1"}, {"fd1", "fvl"}, {"fvl", "control"}, {"control", "fd2"}, {"hvo", "fvl"},
      {"control", ""},    {"fvl", ""},    {"fd1", ""},        {"fd2", ""},        {"hvo", ""}};
  nlohmann::json js;
  int domain = 3100;
  for (const auto& [from, to] : pairs) {
    const auto r = hvt::session_runner::test::RunSwitch(from, to, at, domain++, student);
    nlohmann::json& o = js["switch"][from + "_to_" + (to.empty() ? "none" : to)];
    o["switched"] = r.switched;
    o["max_df_before_N"] = r.max_df_before_N;
    o["max_df_after_N"] = r.max_df_after_N;
    o["max_df_after_t_s"] = r.max_df_after_t_s;
    o["overshoot"] = r.overshoot;
    o["max_depth_m"] = r.max_depth_m;
    o["max_feed_after_mps"] = r.max_feed_after_mps;
    o["max_feed_after_t_s"] = r.max_feed_after_t_s;
    o["min_thrust_after_N"] = r.min_thrust_after_N;
    o["min_pressed_after_N"] = r.min_pressed_after_N < 1e8 ? r.min_pressed_after_N : 0.0;
    o["student_retract_m"] = r.student_retract_m;
    o["trainer_cross_from_start_m"] = r.trainer_cross_from_start_m;
    o["trainer_cross_from_switch_m"] = r.trainer_cross_from_switch_m;
    o["trainer_cross_speed_mps"] = r.trainer_cross_speed_mps;
    o["trainer_retract_m"] = r.trainer_retract_m;
    o["trial_s"] = r.trial_s;
  }
  js["switch_at_s"] = at;
  js["student_index"] = student;
  std::cout << js.dump(2) << "\n";
  return 0;
}
