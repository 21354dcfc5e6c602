// haptic_node — the 1 kHz haptic loop of one user (trainer or student).
// Thin main: parse flags, build transport + device + scene, run the loop, print its figures.
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <thread>

#include "hvt/cli/cli.hpp"
#include "hvt/cli/transport_options.hpp"
#include "hvt/device/simulated_display.hpp"
#include "hvt/haptics/event_reporter.hpp"
#include "hvt/haptics/free_space.hpp"
#include "hvt/haptics/haptic_loop.hpp"
#include "hvt/haptics/recorder.hpp"
#include "hvt/scenes/factory.hpp"
#include "hvt/transport/transport.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  using namespace hvt;
  CLI::App app{
      "haptic_node: the 1 kHz haptic loop of one user. Each tick it reads the device, publishes\n"
      "this user's HapticState, takes the peer's latest HapticState directly from DDS, renders\n"
      "the scene and commands the device. Without hardware the device is a simulated haptic\n"
      "display driven by a simulated operator (--operator).",
      "haptic_node"};
  std::string user, role = "student", peer, op = "sine:amplitude=3,frequency=0.5";
  std::string scene_name = "none", scene_config, stats_json, record_path;
  std::string sound = "auto";
  double rate = 1000.0, duration = 0.0;
  int payload = 0, priority = 80, cpu = -1;
  uint64_t seed = 1;
  bool realtime = false, quiet = false, publish_inline = false;
  cli::TransportOptions net;
  app.add_option("--user", user, "this user's name (1-15 characters)")->required();
  app.add_option("--role", role, "student | trainer")
      ->required()
      ->check(CLI::IsMember({"student", "trainer"}));
  app.add_option("--peer", peer, "the other user's name; its state is taken directly from DDS")
      ->required();
  net.AddTo(app);
  app.add_option("--rate", rate, "loop rate [Hz]")
      ->check(cli::FiniteRange(10.0, 10000.0, "Hz"))
      ->capture_default_str();
  app.add_option("--duration", duration, "run time [s]; 0 = until SIGINT/SIGTERM")
      ->check(cli::DurationSeconds(0.01))
      ->capture_default_str();
  haptics::HapticLoopConfig lc;
  app.add_option("--peer-timeout", lc.peer_timeout_ms,
                 "the peer is lost after this long without a fresh valid sample [ms]; its "
                 "forces then ramp to zero within 50 ms, and back in when it returns")
      ->check(cli::FiniteRange(1.0, 1000.0, "ms"))
      ->capture_default_str();
  app.add_option("--contact-timeout", lc.contact_timeout_ms,
                 "a Contact older than this is stale: vr_server is lost [ms]")
      ->check(cli::FiniteRange(1.0, 10000.0, "ms"))
      ->capture_default_str();
  app.add_option("--payload", payload, "extra bytes per HapticState (benchmarks)")
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
  app.add_option("--operator", op,
                 "simulated operator: idle | sine[:amplitude=N,frequency=HZ] | "
                 "force[:force=N,ramp=S] | track[:to=M,speed=MPS,stiffness=NPM]; keys axis=x|y|z, "
                 "tremor=N, start=S | student[:kp=1/S,ts=S,tau=S,bias=N,plan=N,seed=K] | "
                 "trainer[:force=N,observe=y,hold=0|1,seed=K] | population:seed=S,index=I "
                 "(common/device/README.md)")
      ->capture_default_str();
  std::vector<std::string> scene_names = {"none"};
  for (const auto& n : scenes::SceneNames()) scene_names.push_back(n);
  std::string names_joined;
  for (const auto& n : scene_names) names_joined += (names_joined.empty() ? "" : " | ") + n;
  app.add_option("--scene", scene_name,
                 "virtual environment: " + names_joined + " (none = free space)")
      ->check(CLI::IsMember(scene_names))
      ->capture_default_str();
  app.add_option("--scene-config", scene_config,
                 "JSON file with the scene's parameters (unknown keys are refused; default: the "
                 "thesis values, see common/scenes/config/)");
  app.add_option("--seed", seed, "seed of the simulated sensor noise")->capture_default_str();
  app.add_flag("--rt", realtime,
               "SCHED_FIFO + mlockall + CPU affinity (warns and continues if not permitted)");
  app.add_option("--priority", priority, "SCHED_FIFO priority with --rt")
      ->check(CLI::Range(1, 99))
      ->capture_default_str();
  app.add_option("--cpu", cpu, "CPU to pin the loop to with --rt (-1 = any)")
      ->check(cli::CpuIndex())
      ->capture_default_str();
  int warmup_ticks = 200;
  app.add_option("--warmup-ticks", warmup_ticks,
                 "ticks before the loop's allocation counter is armed (tests wait out discovery: "
                 "Cyclone allocates in the first write after each new remote match)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  std::string rt_dds = "fifo";
  app.add_option("--rt-dds", rt_dds,
                 "with --rt: fifo = the DDS threads SCHED_FIFO too (below the loop); cfs = they "
                 "stay SCHED_OTHER")
      ->check(CLI::IsMember({"fifo", "cfs"}))
      ->capture_default_str();
  std::string publish = "auto";
  app.add_option("--publish", publish,
                 "auto: write() on the loop thread when the writer is real-time safe, else a "
                 "publisher thread; thread: always the thread; inline: always the loop "
                 "(benchmarks; may allocate inside DDS)")
      ->check(CLI::IsMember({"auto", "thread", "inline"}))
      ->capture_default_str();
  app.add_flag("--publish-inline", publish_inline, "same as --publish inline");
  app.add_option("--stats-json", stats_json, "write the loop's figures to this JSON file on exit");
  app.add_option("--record", record_path, "record every tick to this CSV file");
  app.add_option("--sound", sound,
                 "acoustic cues: auto (audio device if present, else beside --record as "
                 "FILE.cues.wav), device, off, or a .wav path for the cue stream")
      ->capture_default_str();
  double link_delay_ms = 0.0, link_jitter_ms = 0.0, link_loss = 0.0;
  std::string tdpa = "on";
  app.add_option("--link-delay-ms", link_delay_ms,
                 "extra one-way delay on received peer state [ms] (tests, experiments)")
      ->check(cli::FiniteRange(0.0, 1000.0, "ms"))
      ->capture_default_str();
  app.add_option("--link-jitter-ms", link_jitter_ms,
                 "extra delay uniform in [0, jitter] on received peer state [ms]")
      ->check(cli::FiniteRange(0.0, 1000.0, "ms"))
      ->capture_default_str();
  app.add_option("--link-loss", link_loss, "probability of dropping a received peer sample [0, 1]")
      ->check(cli::FiniteRange(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--tdpa", tdpa, "time-domain passivity control of the user-user coupling")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  app.add_flag("--quiet", quiet, "print nothing but errors");
  if (const int rc = cli::Parse(app, argc, argv); rc >= 0) return rc;

  return cli::Guarded("haptic_node", [&]() -> int {
    const transport::TransportConfig tc = net.ToConfig("haptic_node_" + user, user);
    // Output paths fail now, not after the run.
    cli::CheckWritable(stats_json, "--stats-json");

    device::SimulatedDisplayConfig dc;
    dc.human = device::ParseOperator(op);
    dc.period_s = 1.0 / rate;
    dc.seed = seed;
    device::SimulatedDisplay dev(dc);

    // The display as a scene sees it: b_md is the inner loop's damping (Colgate, eq. 2.20).
    scenes::DeviceLimits sd;
    sd.b_md_Nspm = dc.kd_Ns_per_m;
    sd.haptic_rate_Hz = rate;
    sd.max_force_N = dc.limits.max_force_N;
    sd.max_velocity_mps = dc.limits.max_velocity_mps;
    sd.moving_mass_kg = dc.mass_kg;
    std::unique_ptr<scenes::Scene> scene;
    if (scene_name == "none") {
      scene = std::make_unique<haptics::FreeSpaceScene>();
    } else {
      nlohmann::json cfg = scene_config.empty() ? scenes::DefaultSceneConfig(scene_name)
                                                : scenes::LoadSceneConfigFile(scene_config);
      // Two-user scenes: the student is user 1, the trainer user 2 (SPEC §6).
      if ((scene_name == "spring" || scene_name == "load") && !cfg.contains("user")) {
        cfg["user"] = role == "trainer" ? 2 : 1;
      }
      scene = scenes::MakeScene(scene_name, cfg, sd, scene_config);
    }

    lc.user = user;
    lc.peer = peer;
    lc.role = role == "trainer" ? core::WireRole::kTrainer : core::WireRole::kStudent;
    lc.rate_hz = rate;
    lc.duration_s = duration;
    lc.payload_bytes = static_cast<uint16_t>(payload);
    lc.realtime.enable = realtime;
    lc.realtime.priority = priority;
    lc.realtime.cpu = cpu;
    lc.realtime.fifo_other_threads = rt_dds == "fifo";
    lc.warmup_ticks = warmup_ticks;
    using Publish = haptics::HapticLoopConfig::Publish;
    lc.publish = publish_inline || publish == "inline" ? Publish::kInline
                 : publish == "thread"                 ? Publish::kThread
                                                       : Publish::kAuto;
    lc.scene_device = sd;
    lc.expects_contact = scene_name == "drilling" || scene_name == "saw";
    lc.link.delay_ms = link_delay_ms;
    lc.link.jitter_ms = link_jitter_ms;
    lc.link.loss = link_loss;
    lc.link.seed = seed;
    lc.link.sample_rate_hz = rate;
    transport::ValidateLinkShaperConfig(lc.link);  // before any DDS set-up: one line, exit 2
    // TDPA guards the user-user coupling only: a single-user scene (drilling with a trainer
    // watching) renders its own law untouched.
    lc.tdpa.enable = tdpa == "on" && scenes::IsTwoUserScene(scene_name);

    auto participant = transport::CreateParticipant(tc);
    auto loop = std::make_unique<haptics::HapticLoop>(lc, *participant, dev, *scene);
    std::unique_ptr<haptics::CueStream> cues;
    if (sound != "off" && scene_name == "drilling") {
      const bool device = haptics::CueStream::AudioDeviceAvailable();
      if (sound != "auto" || device || !record_path.empty()) {
        cues = std::make_unique<haptics::CueStream>(sound, record_path + ".cues.wav", 1.0 / rate);
      }
    }
    std::unique_ptr<haptics::TrialRecorder> recorder;
    if (!record_path.empty() || cues) {
      if (cues && !quiet)
        std::fprintf(stderr, "haptic_node: acoustic cues to %s\n", cues->description().c_str());
      recorder =
          std::make_unique<haptics::TrialRecorder>(record_path, loop->record(), std::move(cues));
    }

    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    if (!quiet) {
      std::fprintf(stderr, "haptic_node: %s (%s) ↔ peer %s over %s, %.0f Hz, %s\n", user.c_str(),
                   role.c_str(), peer.c_str(), net.dds.c_str(), rate,
                   duration > 0 ? (std::to_string(std::llround(duration * 1000)) + " ms").c_str()
                                : "until SIGINT");
    }
    haptics::EventReporter reporter(*loop, participant.get(), quiet ? nullptr : stderr);
    reporter.Start();
    if (recorder) recorder->Start();
    loop->Start();
    while (loop->running()) {
      if (g_stop) loop->RequestStop();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    loop->Join();
    if (recorder) recorder->Stop();
    reporter.Stop();

    const nlohmann::json stats = loop->StatsJson();
    if (!quiet) std::fputs(haptics::FormatSummary(stats).c_str(), stdout);
    if (!stats_json.empty()) {
      std::ofstream f(stats_json);
      if (!f) throw core::InputError("--stats-json: cannot write '" + stats_json + "'");
      f << stats.dump(2) << "\n";
    }
    recorder.reset();  // before the loop: it drains the loop's ring
    loop.reset();      // readers and writers go before the participant
    return 0;
  });
}
