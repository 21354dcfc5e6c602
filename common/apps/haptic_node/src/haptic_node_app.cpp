#include "hvt/haptic_node/haptic_node_app.hpp"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "hvt/cli/cli.hpp"
#include "hvt/cli/json_config.hpp"
#include "hvt/core/error.hpp"
#include "hvt/core/input_file.hpp"
#include "hvt/device/kinematics.hpp"
#include "hvt/device/simulated_display.hpp"
#include "hvt/haptics/cue_stream.hpp"
#include "hvt/identification/model.hpp"
#include "hvt/scenes/factory.hpp"
#include "hvt/training/strategy.hpp"
#include "hvt/training/trainer_model_device.hpp"

namespace hvt::haptic_node {
namespace {

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

std::string Join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

// The JSON fields of HapticNodeConfig: one entry per field, used by ApplyConfigJson and ToJson.
// clang-format off
#define HVT_NODE_FIELDS(X)                                                                    \
  X(user) X(role) X(peer) X(dds) X(domain) X(op) X(scene) X(scene_config) X(strategy)         \
  X(params) X(trainer_model) X(reference) X(accept_non_passive) X(model_velocity_mps) X(rate) \
  X(duration) X(payload) X(priority) X(cpu) X(warmup_ticks) X(seed) X(realtime) X(quiet)     \
  X(session) X(rt_dds) X(publish) X(stats_json) X(record) X(sound) X(peer_timeout_ms)         \
  X(contact_timeout_ms) X(link_delay_ms) X(link_jitter_ms) X(link_loss) X(tdpa) X(kinematics)     \
  X(virtual_coupling)
// clang-format on

}  // namespace

training::StrategyParams ParseParams(const std::vector<std::string>& params) {
  training::StrategyParams p;
  for (const auto& kv : params) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw core::InputError("--param '" + kv + "': expected NAME=VALUE; parameters: " +
                             Join(training::ParameterNames(), ", "));
    }
    const std::string name = kv.substr(0, eq), text = kv.substr(eq + 1);
    double value = 0.0;
    try {
      std::size_t used = 0;
      value = std::stod(text, &used);
      if (used != text.size()) throw std::invalid_argument(text);
    } catch (const std::exception&) {
      throw core::InputError("--param " + name + ": '" + text + "' is not a number");
    }
    if (!training::SetParameter(p, name, value)) training::ValidateParameter(name, value);
  }
  return p;
}

scenes::CoupledProxyConfig ParseVirtualCoupling(const std::string& spec) {
  scenes::CoupledProxyConfig c;
  if (spec == "on") return c;
  const std::string accepted = "off, on, or k=K,b=B,m=M (N/m, Ns/m, kg)";
  std::size_t pos = 0;
  while (pos <= spec.size()) {
    const std::size_t comma = std::min(spec.find(',', pos), spec.size());
    const std::string kv = spec.substr(pos, comma - pos);
    const std::size_t eq = kv.find('=');
    const std::string key = kv.substr(0, eq);
    double* field = key == "k"   ? &c.coupling.k_Npm
                    : key == "b" ? &c.coupling.b_Nspm
                    : key == "m" ? &c.proxy_mass_kg
                                 : nullptr;
    if (eq == std::string::npos || field == nullptr) {
      throw core::InputError("--virtual-coupling '" + spec + "': '" + kv + "' not understood; " +
                             accepted);
    }
    try {
      std::size_t used = 0;
      *field = std::stod(kv.substr(eq + 1), &used);
      if (used != kv.size() - eq - 1) throw std::invalid_argument(kv);
    } catch (const std::exception&) {
      throw core::InputError("--virtual-coupling '" + spec + "': '" + kv.substr(eq + 1) +
                             "' is not a number");
    }
    pos = comma + 1;
  }
  try {
    scenes::CoupledProxy check(c);  // validates the values
  } catch (const core::InputError& e) {
    throw core::InputError("--virtual-coupling '" + spec + "': " + e.what());
  }
  return c;
}

void ApplyConfigJson(const nlohmann::json& j, const std::string& source, HapticNodeConfig& c) {
  // Through the flags' own options and validators (one code path): a value the command line
  // refuses is refused in the file too, naming the file and the key.
  static const std::vector<cli::ConfigKey> kKeys = [] {
    // The keys are HapticNodeConfig's field names; most are the flag with '_' for '-'.
    const std::map<std::string, std::string> renamed = {{"op", "operator"},
                                                        {"params", "param"},
                                                        {"model_velocity_mps", "model-velocity"},
                                                        {"realtime", "rt"},
                                                        {"peer_timeout_ms", "peer-timeout"},
                                                        {"contact_timeout_ms", "contact-timeout"}};
    std::vector<cli::ConfigKey> keys;
#define X(f) keys.push_back({#f, ""});
    HVT_NODE_FIELDS(X)
#undef X
    for (cli::ConfigKey& k : keys) {
      const auto r = renamed.find(k.key);
      k.flag = r != renamed.end() ? r->second : k.key;
      std::replace(k.flag.begin(), k.flag.end(), '_', '-');
    }
    return keys;
  }();
  CLI::App app{"", "haptic_node"};
  cli::TransportOptions net;
  net.dds = c.dds;
  net.domain = c.domain;
  std::string ignored;
  AddFlags(app, c, net, ignored);
  cli::ApplyJsonConfig(app, j, source, kKeys);
  c.dds = net.dds;
  c.domain = net.domain;
}

nlohmann::json ToJson(const HapticNodeConfig& c) {
  nlohmann::json j;
#define X(f) j[#f] = c.f;
  HVT_NODE_FIELDS(X)
#undef X
  return j;
}

void AddFlags(CLI::App& app, HapticNodeConfig& c, cli::TransportOptions& net,
              std::string& config_file) {
  app.add_option("--config", config_file,
                 "JSON file of settings (keys = flag names with '_'; unknown keys are refused); "
                 "flags given on the command line override it");
  app.add_option("--user", c.user, std::string("this user's name (") + core::kUserNameRule + ")")
      ->check(cli::UserName());
  app.add_option("--role", c.role, "student | trainer (the trainer is user 2, thesis Ch. 4)")
      ->check(CLI::IsMember({"student", "trainer"}));
  app.add_option("--peer", c.peer, "the other user's name; its state is taken directly from DDS")
      ->check(cli::UserName(true));
  net.AddTo(app);
  app.add_option("--rate", c.rate, "loop rate [Hz]")
      ->check(cli::FiniteRange(10.0, 10000.0, "Hz"))
      ->capture_default_str();
  app.add_option("--duration", c.duration, "run time [s]; 0 = until SIGINT/SIGTERM")
      ->check(cli::DurationSeconds(0.01))
      ->capture_default_str();
  app.add_option("--peer-timeout", c.peer_timeout_ms,
                 "the peer is lost after this long without a fresh valid sample [ms]; its "
                 "forces then ramp to zero within 50 ms, and back in when it returns")
      ->check(cli::FiniteRange(1.0, 1000.0, "ms"))
      ->capture_default_str();
  app.add_option("--contact-timeout", c.contact_timeout_ms,
                 "a Contact older than this is stale: vr_server is lost [ms]")
      ->check(cli::FiniteRange(1.0, 10000.0, "ms"))
      ->capture_default_str();
  app.add_option("--payload", c.payload, "extra bytes per HapticState (benchmarks)")
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
  app.add_option("--operator", c.op,
                 "simulated person at the simulated display: idle | sine[:amplitude=N,"
                 "frequency=HZ] | force[:force=N,ramp=S] | track[:to=M,speed=MPS,stiffness=NPM] "
                 "(keys axis=x|y|z, tremor=N, start=S) | student[:kp=1/S,ts=S,tau=S,bias=N,"
                 "plan=N,seed=K] | trainer[:force=N,observe=y,hold=0|1,seed=K] | "
                 "population:seed=S,index=I (common/domain/device/README.md)")
      ->capture_default_str();
  app.add_option("--scene", c.scene, "virtual environment:" + scenes::SceneHelp())
      ->check(CLI::IsMember(scenes::SceneNames()))
      ->capture_default_str();
  app.add_option("--scene-config", c.scene_config,
                 "JSON file with the scene's parameters (unknown keys are refused; default: the "
                 "thesis values, see common/domain/scenes/config/)");
  app.add_option(
      "--kinematics", c.kinematics,
      "JSON file mapping this display into the scene (eq. 2.28-2.31): mount_rpy_deg, "
      "offset_m, scale, tool_rpy_deg | calibrate_tool_rpy_deg (common/domain/device/README.md); "
      "default: the display's frame is the scene's");
  app.add_option("--strategy", c.strategy,
                 "training strategy at start-up (TrainingCommand switches it at run time):" +
                     training::StrategyHelp())
      ->check(CLI::IsMember(training::StrategyNames()))
      ->capture_default_str();
  app.add_option(
      "--param", c.params,
      "strategy parameter NAME=VALUE (repeat): " + Join(training::ParameterNames(), ", "));
  app.add_option("--trainer-model", c.trainer_model,
                 "with --role trainer: the identified trainer model (skillid identify's JSON) "
                 "drives this node's device instead of a person");
  app.add_option("--reference", c.reference,
                 "with --trainer-model: the trainer's reference velocity (CSV: t,xd, or a "
                 "haptic_node record); default: constant --model-velocity");
  app.add_option("--model-velocity", c.model_velocity_mps,
                 "with --trainer-model and no --reference: constant reference velocity [m/s]")
      ->check(cli::FiniteRange(-1.0, 1.0, "m/s"))
      ->capture_default_str();
  app.add_flag("--accept-non-passive", c.accept_non_passive,
               "accept a trainer model with a non-passive state (the passivity monitor stays on)");
  app.add_flag("--session", c.session,
               "a session runner or trainer_console starts the trials: the simulated person "
               "waits for the first (without it he performs on his own from the start)");
  app.add_option("--seed", c.seed, "seed of the simulated sensor noise and people")
      ->check(cli::NonNegativeInteger())
      ->capture_default_str();
  app.add_flag("--rt", c.realtime,
               "SCHED_FIFO + mlockall + CPU affinity (warns and continues if not permitted)");
  app.add_option("--priority", c.priority, "SCHED_FIFO priority with --rt")
      ->check(CLI::Range(1, 99))
      ->capture_default_str();
  app.add_option("--cpu", c.cpu, "CPU to pin the loop to with --rt (-1 = any)")
      ->check(cli::CpuIndex())
      ->capture_default_str();
  app.add_option("--warmup-ticks", c.warmup_ticks,
                 "ticks before the loop's allocation counter is armed (tests wait out discovery: "
                 "Cyclone allocates in the first write after each new remote match)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  app.add_option("--rt-dds", c.rt_dds,
                 "with --rt: fifo = the DDS threads SCHED_FIFO too (below the loop); cfs = they "
                 "stay SCHED_OTHER")
      ->check(CLI::IsMember({"fifo", "cfs"}))
      ->capture_default_str();
  app.add_option("--publish", c.publish,
                 "auto: write() on the loop thread when the writer is real-time safe, else a "
                 "publisher thread; thread: always the thread; inline: always the loop "
                 "(benchmarks; may allocate inside DDS)")
      ->check(CLI::IsMember({"auto", "thread", "inline"}))
      ->capture_default_str();
  app.add_flag_callback(
      "--publish-inline", [&c] { c.publish = "inline"; }, "same as --publish inline");
  app.add_option("--stats-json", c.stats_json,
                 "write the loop's figures to this JSON file on exit");
  app.add_option("--record", c.record,
                 "record every tick to this CSV file (columns: common/loop/haptics/README.md)");
  app.add_option("--sound", c.sound,
                 "acoustic cues: auto (audio device if present, else beside --record as "
                 "FILE.cues.wav), device, off, or a .wav path for the cue stream")
      ->capture_default_str();
  app.add_option("--link-delay-ms", c.link_delay_ms,
                 "extra one-way delay on received peer state [ms] (tests, experiments)")
      ->check(cli::FiniteRange(0.0, 1000.0, "ms"))
      ->capture_default_str();
  app.add_option("--link-jitter-ms", c.link_jitter_ms,
                 "extra delay uniform in [0, jitter] on received peer state [ms]")
      ->check(cli::FiniteRange(0.0, 1000.0, "ms"))
      ->capture_default_str();
  app.add_option("--link-loss", c.link_loss,
                 "probability of dropping a received peer sample [0, 1]")
      ->check(cli::FiniteRange(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--virtual-coupling", c.virtual_coupling,
                 "virtual coupling between the display and impedance scenes (thesis Fig. 2.8): "
                 "off, on (k=2000 N/m, b=60 Ns/m, proxy m=1 kg), or k=K,b=B,m=M")
      ->capture_default_str();
  app.add_option("--tdpa", c.tdpa, "time-domain passivity control of the user-user coupling")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  app.add_flag("--quiet", c.quiet, "print nothing but errors");
}

namespace {

/// The flags' cross-checks that need no file: user names, role, strategy vs peer, model.
void CheckConfig(const HapticNodeConfig& c) {
  if (c.user.empty()) {
    throw core::InputError(std::string("--user is required (") + core::kUserNameRule + ")");
  }
  for (const auto& [flag, name] : {std::pair{"--user", c.user}, std::pair{"--peer", c.peer}}) {
    if (!name.empty() && !core::IsValidUserName(name)) {
      throw core::InputError(std::string(flag) + ": '" + core::Printable(name) +
                             "' is not a user name; accepted: " + core::kUserNameRule);
    }
  }
  if (c.role != "student" && c.role != "trainer") {
    throw core::InputError("--role must be student or trainer, got '" + c.role + "'");
  }
  if (c.peer.empty() && c.strategy != "control" && c.strategy != "enhanced") {
    throw core::InputError(
        "--strategy " + c.strategy +
        " is a multi-user strategy and needs --peer NAME (the trainer is user 2)");
  }
  if (!c.trainer_model.empty() && c.role != "trainer") {
    throw core::InputError("--trainer-model needs --role trainer (the model acts as the trainer)");
  }
  if (!c.reference.empty() && c.trainer_model.empty()) {
    throw core::InputError("--reference needs --trainer-model");
  }
}

/// The device: a simulated display with its simulated person, or the trainer model (a warning
/// on `log` for an accepted non-passive state).
std::unique_ptr<device::Device> MakeDevice(const HapticNodeConfig& c,
                                           const scenes::SceneTraits& traits, std::FILE* log) {
  device::SimulatedDisplayConfig dc;
  dc.period_s = 1.0 / c.rate;
  dc.seed = c.seed;
  // One DeviceLimits for device and scenes; b_md is the inner loop's damping (eq. 2.20).
  dc.limits.b_md_Nspm = dc.kd_Ns_per_m;
  dc.limits.haptic_rate_Hz = c.rate;
  dc.limits.moving_mass_kg = dc.mass_kg;
  if (!c.trainer_model.empty()) {
    const identification::Model model = identification::LoadModel(c.trainer_model);
    training::TrainerModelDeviceConfig mc;
    mc.task_axis_W = traits.task_axis_W;
    mc.period_s = dc.period_s;
    mc.limits = dc.limits;
    mc.v_ref_mps = c.model_velocity_mps;
    mc.accept_non_passive = c.accept_non_passive;
    if (!c.reference.empty()) mc.reference = training::LoadReference(c.reference);
    auto dev = std::make_unique<training::TrainerModelDevice>(model, mc);
    if (dev->has_non_passive_state() && log) {
      std::fprintf(log,
                   "haptic_node: warning: %s has a non-passive state (accepted with "
                   "--accept-non-passive); the passivity monitor stays on\n",
                   c.trainer_model.c_str());
    }
    return dev;
  }
  dc.human = device::ParseOperator(c.op);
  return std::make_unique<device::SimulatedDisplay>(dc);
}

/// The loop's configuration from the flags (checks the link shaper's: one line, exit 2).
haptics::HapticLoopConfig MakeLoopConfig(const HapticNodeConfig& c,
                                         const device::DeviceLimits& scene_device,
                                         const scenes::SceneTraits& traits, bool coupled,
                                         const scenes::CoupledProxyConfig& proxy,
                                         const training::StrategyParams& params) {
  haptics::HapticLoopConfig lc;
  lc.user = c.user;
  lc.peer = c.peer;
  lc.role = c.role == "trainer" ? core::WireRole::kTrainer : core::WireRole::kStudent;
  lc.rate_hz = c.rate;
  lc.duration_s = c.duration;
  lc.payload_bytes = static_cast<uint16_t>(c.payload);
  lc.realtime.enable = c.realtime;
  lc.realtime.priority = c.priority;
  lc.realtime.cpu = c.cpu;
  lc.realtime.fifo_other_threads = c.rt_dds == "fifo";
  lc.warmup_ticks = c.warmup_ticks;
  using Publish = haptics::HapticLoopConfig::Publish;
  lc.publish = c.publish == "inline"   ? Publish::kInline
               : c.publish == "thread" ? Publish::kThread
                                       : Publish::kAuto;
  lc.scene_device = scene_device;
  lc.expects_contact = traits.needs_contact;
  lc.peer_timeout_ms = c.peer_timeout_ms;
  lc.contact_timeout_ms = c.contact_timeout_ms;
  lc.link.delay_ms = c.link_delay_ms;
  lc.link.jitter_ms = c.link_jitter_ms;
  lc.link.loss = c.link_loss;
  lc.link.seed = c.seed;
  lc.link.sample_rate_hz = c.rate;
  transport::ValidateLinkShaperConfig(lc.link);  // before any DDS set-up: one line, exit 2
  // TDPA guards the user-user coupling of two-user scenes; a single-user scene renders its own
  // law untouched.
  lc.tdpa.enable = c.tdpa == "on" && traits.two_user;
  lc.virtual_coupling = coupled;
  lc.coupled_proxy = proxy;
  lc.strategy = c.strategy;
  lc.strategy_params = params;
  lc.model_trainer = !c.trainer_model.empty();
  lc.session = c.session;
  lc.scene_traits = traits;
  return lc;
}

}  // namespace

HapticNodeApp::HapticNodeApp(const HapticNodeConfig& c, const cli::TransportOptions& net,
                             transport::Participant* participant, std::FILE* log)
    : c_(c), log_(c.quiet ? nullptr : log) {
  CheckConfig(c);
  const transport::TransportConfig tc = net.ToConfig("haptic_node_" + c.user, c.user);
  if (!tc.security_dir.empty() && tc.security_identity != c.user) {
    // security-setup's permissions let an identity publish state only as its own user.
    throw core::InputError("--secure-identity '" + core::Printable(tc.security_identity) +
                           "' may not publish as --user '" + c.user +
                           "': under --secure a haptic node's identity is its user name");
  }
  cli::CheckWritable(c.stats_json, "--stats-json");
  const training::StrategyParams params = ParseParams(c.params);

  // The scene and its traits (task axis, band): no scene name is spelled here.
  nlohmann::json scene_cfg = c.scene_config.empty() ? scenes::DefaultSceneConfig(c.scene)
                                                    : scenes::LoadSceneConfigFile(c.scene_config);
  const scenes::SceneTraits traits = scenes::TraitsOf(c.scene, scene_cfg);
  if (traits.two_user && !scene_cfg.contains("user")) {
    scene_cfg["user"] = c.role == "trainer" ? 2 : 1;  // the student is user 1 (thesis Ch. 4)
  }

  device_ = MakeDevice(c, traits, log_);
  if (!c.kinematics.empty()) {
    // The loop, the peer and vr_server see the scene's frame (device/kinematics.hpp).
    device_ = std::make_unique<device::MappedDevice>(std::move(device_),
                                                     device::LoadKinematicsFile(c.kinematics));
  }
  // With the virtual coupling the scene touches the proxy, not the display: its stability is
  // checked against the proxy (b_md = 2·m_p/T), and the coupling's against the display.
  const bool coupled = c.virtual_coupling != "off";
  const scenes::CoupledProxyConfig proxy =
      coupled ? ParseVirtualCoupling(c.virtual_coupling) : scenes::CoupledProxyConfig{};
  if (coupled) {
    scenes::CheckCouplingOnDisplay(proxy, device_->limits());
    try {
      scene_ = scenes::MakeScene(c.scene, scene_cfg,
                                 scenes::ProxyAsDisplay(device_->limits(), proxy), c.scene_config);
    } catch (const core::InputError& e) {
      const std::string what = e.what();
      if (what.find("eq. 2.20") == std::string::npos) throw;
      throw core::InputError(what + " (--virtual-coupling: the scene touches the proxy, m = " +
                             core::FormatNumber(proxy.proxy_mass_kg) +
                             " kg, so its b_md is 2*m/T; a larger m=M renders it)");
    }
  } else {
    scene_ = scenes::MakeScene(c.scene, scene_cfg, device_->limits(), c.scene_config);
  }

  const haptics::HapticLoopConfig lc =
      MakeLoopConfig(c, device_->limits(), traits, coupled, proxy, params);

  if (participant) {
    participant_ = participant;
  } else {
    own_participant_ = transport::CreateParticipant(tc);
    participant_ = own_participant_.get();
  }
  loop_ = std::make_unique<haptics::HapticLoop>(lc, *participant_, *device_, *scene_);
  std::unique_ptr<haptics::CueStream> cues;
  if (c.sound != "off" && traits.plays_cues) {
    const bool device = haptics::CueStream::AudioDeviceAvailable();
    if (c.sound != "auto" || device || !c.record.empty()) {
      cues = std::make_unique<haptics::CueStream>(c.sound, c.record + ".cues.wav", 1.0 / c.rate);
    }
  }
  if (!c.record.empty() || cues) {
    if (cues && log_) {
      std::fprintf(log_, "haptic_node: acoustic cues to %s\n", cues->description().c_str());
    }
    recorder_ =
        std::make_unique<haptics::TrialRecorder>(c.record, loop_->record(), std::move(cues));
  }
  reporter_ = std::make_unique<haptics::EventReporter>(*loop_, participant_, log_);
  control_ = std::make_unique<haptics::TrainingControl>(*loop_, participant_, log_);
}

HapticNodeApp::~HapticNodeApp() {
  if (!finished_) {
    try {
      loop_->RequestStop();
      Finish();
    } catch (...) {
    }
  }
}

void HapticNodeApp::Start() {
  if (log_) {
    std::fprintf(log_, "haptic_node: %s (%s%s) ↔ peer %s over %s, %.0f Hz, strategy %s, %s\n",
                 c_.user.c_str(), c_.role.c_str(), c_.trainer_model.empty() ? "" : ", model",
                 c_.peer.empty() ? "-" : c_.peer.c_str(),
                 transport::VendorName(participant_->vendor()), c_.rate, c_.strategy.c_str(),
                 c_.duration > 0
                     ? (std::to_string(std::llround(c_.duration * 1000)) + " ms").c_str()
                     : "until SIGINT");
  }
  reporter_->Start();
  if (recorder_) recorder_->Start();
  loop_->Start();
  control_->Start();
}

nlohmann::json HapticNodeApp::Finish() {
  finished_ = true;
  loop_->Join();
  control_->Stop();
  if (recorder_) recorder_->Stop();
  reporter_->Stop();
  nlohmann::json stats = loop_->StatsJson();
  stats["training"]["commands_accepted"] = control_->accepted();
  stats["training"]["commands_refused"] = control_->rejected();
  stats["training"]["cues_heard"] = control_->cues();
  stats["training"]["cues_sent"] = reporter_->cues_sent();
  device::Device* inner = device_.get();
  if (auto* mapped = dynamic_cast<device::MappedDevice*>(inner)) inner = &mapped->inner();
  if (auto* m = dynamic_cast<training::TrainerModelDevice*>(inner)) {
    stats["trainer_model"] = {{"clamped_ticks", m->clamped_ticks()},
                              {"paused_ticks_last_trial", m->paused_ticks()},
                              {"state", m->state()}};
  }
  if (!c_.stats_json.empty()) {
    std::ofstream f(c_.stats_json);
    if (!f) throw core::InputError("--stats-json: cannot write '" + c_.stats_json + "'");
    f << stats.dump(2) << "\n";
  }
  return stats;
}

int Main(int argc, char** argv) {
  CLI::App app{
      "haptic_node: the 1 kHz haptic loop of one user. Each tick it reads the device, publishes\n"
      "this user's HapticState, takes the peer's latest HapticState directly from DDS, renders\n"
      "the scene, applies the training strategy and commands the device. Without hardware the\n"
      "device is a simulated haptic display driven by a simulated person (--operator), or, for\n"
      "the trainer, the identified trainer model (--trainer-model).",
      "haptic_node"};
  HapticNodeConfig c;
  cli::TransportOptions net;
  std::string config_file;
  AddFlags(app, c, net, config_file);
  if (const int rc = cli::Parse(app, argc, argv); rc >= 0) return rc;
  return cli::Guarded("haptic_node", [&]() -> int {
    if (!config_file.empty()) {
      // The file first, then every flag given on the command line again over it.
      const nlohmann::json j =
          cli::ParseJsonObject(core::ReadTextFile(config_file, "--config"), config_file);
      HapticNodeConfig from_file;
      ApplyConfigJson(j, config_file, from_file);
      if (j.contains("dds")) net.dds = from_file.dds;
      if (j.contains("domain")) net.domain = from_file.domain;
      CLI::App again{"", "haptic_node"};
      cli::TransportOptions net2 = net;
      std::string ignored;
      AddFlags(again, from_file, net2, ignored);
      again.parse(argc, argv);
      c = from_file;
      net = net2;
    }
    if (c.user.empty()) {
      throw core::InputError(std::string("--user is required (") + core::kUserNameRule + ")");
    }
    HapticNodeApp node(c, net);
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    node.Start();
    while (node.running()) {
      if (g_stop) node.RequestStop();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    const nlohmann::json stats = node.Finish();
    if (!c.quiet) std::fputs(haptics::FormatSummary(stats).c_str(), stdout);
    return 0;
  });
}

}  // namespace hvt::haptic_node
