#pragma once
/// haptic_node as an app object: a plain config (from flags and/or a JSON file with unknown
/// keys refused) and an app that wires participant, device (a simulated display with its
/// simulated person, or the identified trainer model), scene, strategy, loop, recorder, event
/// reporter and training control. main() only parses and runs; tests build the app in-process.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hvt/cli/transport_options.hpp"
#include "hvt/device/device.hpp"
#include "hvt/haptics/event_reporter.hpp"
#include "hvt/haptics/haptic_loop.hpp"
#include "hvt/haptics/recorder.hpp"
#include "hvt/haptics/training_control.hpp"
#include "hvt/scenes/scene.hpp"
#include "hvt/transport/transport.hpp"

namespace hvt::haptic_node {

/// Everything haptic_node can be told. Field names are the JSON keys of --config and the flag
/// names without "--" and with '_' for '-'.
struct HapticNodeConfig {
  std::string user, role = "student", peer;
  std::string dds = "cyclonedds";
  int domain = 0;
  std::string op = "sine:amplitude=3,frequency=0.5";  ///< --operator
  std::string scene = "none", scene_config;
  std::string strategy = "control";
  std::vector<std::string> params;  ///< --param NAME=VALUE (training::ParameterNames())
  std::string trainer_model, reference;
  bool accept_non_passive = false;
  double model_velocity_mps = 0.01;
  double rate = 1000.0, duration = 0.0;
  int payload = 0, priority = 80, cpu = -1, warmup_ticks = 200;
  uint64_t seed = 1;
  bool realtime = false, quiet = false, session = false;
  std::string rt_dds = "fifo", publish = "auto";
  std::string stats_json, record, sound = "auto";
  double peer_timeout_ms = 20.0, contact_timeout_ms = 50.0;
  double link_delay_ms = 0.0, link_jitter_ms = 0.0, link_loss = 0.0;
  std::string tdpa = "on";
  std::string kinematics;  ///< --kinematics FILE (device/kinematics.hpp); empty: identity
  std::string virtual_coupling = "off";  ///< --virtual-coupling off|on|k=K,b=B,m=M
};

/// Registers every flag (and --config FILE) on `app`; `net` takes the transport flags.
void AddFlags(CLI::App& app, HapticNodeConfig& c, cli::TransportOptions& net,
              std::string& config_file);
/// Applies a JSON object of HapticNodeConfig fields over `c`. Throws core::InputError naming
/// `source` and the key for an unknown key or a mistyped value.
void ApplyConfigJson(const nlohmann::json& j, const std::string& source, HapticNodeConfig& c);
/// The config as JSON (what --config accepts).
[[nodiscard]] nlohmann::json ToJson(const HapticNodeConfig& c);
/// The strategy parameters of `c.params` ("NAME=VALUE"). Throws core::InputError naming the
/// parameter and its accepted range.
training::StrategyParams ParseParams(const std::vector<std::string>& params);
/// --virtual-coupling "on" or "k=K,b=B,m=M" (any subset). Throws core::InputError naming the
/// part and the accepted forms.
scenes::CoupledProxyConfig ParseVirtualCoupling(const std::string& spec);

class HapticNodeApp {
 public:
  /// Builds everything (throws core::InputError for bad input, before any DDS set-up where
  /// possible). `participant` null: one is created from `net`; otherwise the app uses it (tests
  /// on the in-process transport). `log` may be null.
  HapticNodeApp(const HapticNodeConfig& c, const cli::TransportOptions& net,
                transport::Participant* participant = nullptr, std::FILE* log = stderr);
  ~HapticNodeApp();
  void Start();
  bool running() const { return loop_->running(); }
  void RequestStop() { loop_->RequestStop(); }
  /// Joins the loop and the helpers, writes --stats-json, returns the loop's figures.
  nlohmann::json Finish();

  haptics::HapticLoop& loop() { return *loop_; }
  haptics::TrainingControl& control() { return *control_; }
  device::Device& device() { return *device_; }
  const HapticNodeConfig& config() const { return c_; }

 private:
  HapticNodeConfig c_;
  std::FILE* log_;
  std::unique_ptr<transport::Participant> own_participant_;
  transport::Participant* participant_ = nullptr;
  std::unique_ptr<device::Device> device_;
  std::unique_ptr<scenes::Scene> scene_;
  std::unique_ptr<haptics::HapticLoop> loop_;
  std::unique_ptr<haptics::TrialRecorder> recorder_;
  std::unique_ptr<haptics::EventReporter> reporter_;
  std::unique_ptr<haptics::TrainingControl> control_;
  bool finished_ = false;
};

/// main(): parses argv, runs until --duration or SIGINT/SIGTERM, prints the summary.
[[nodiscard]] int Main(int argc, char** argv);

}  // namespace hvt::haptic_node
