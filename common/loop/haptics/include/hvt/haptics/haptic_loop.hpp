#pragma once
/// The 1 kHz haptic loop of one user (thesis Computer II/III).
///
/// Each tick, on absolute deadlines, seven named stages in order (Tick): read the device,
/// publish this user's HapticState, take the peer's latest HapticState directly from DDS (no
/// relay), take the latest Contact, render (scene → strategy → passivity → clamp →
/// VR-independent control), present (command the device), record. The configuration is fixed
/// at construction (HapticLoopConfig, LoopSetup), all run-time state is one LoopData. Nothing on
/// the loop thread allocates, locks a contended mutex, logs or does I/O after start-up: inputs come
/// through latest-value slots, outputs through a best-effort write and a wait-free ring drained by
/// a recorder thread.

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "hvt/core/messages.hpp"
#include "hvt/coupling/tdpa.hpp"
#include "hvt/device/device.hpp"
#include "hvt/haptics/loop_frame.hpp"
#include "hvt/haptics/loop_stats.hpp"
#include "hvt/haptics/peer_tracker.hpp"
#include "hvt/haptics/peer_validation.hpp"
#include "hvt/rt/realtime.hpp"
#include "hvt/rt/spsc_ring.hpp"
#include "hvt/scenes/device_limits.hpp"
#include "hvt/scenes/factory.hpp"
#include "hvt/scenes/scene.hpp"
#include "hvt/scenes/stability.hpp"
#include "hvt/scenes/vr_independent_control.hpp"
#include "hvt/training/strategy.hpp"
#include "hvt/transport/async_writer.hpp"
#include "hvt/transport/link_shaper.hpp"
#include "hvt/transport/typed.hpp"

namespace hvt::haptics {

struct HapticLoopConfig {
  std::string user;  ///< this user's name (≤ 15 characters)
  std::string peer;  ///< the peer's name ("" = single user)
  core::WireRole role = core::WireRole::kStudent;
  double rate_hz = 1000.0;
  double duration_s = 0.0;     ///< 0 = until RequestStop()
  uint16_t payload_bytes = 0;  ///< extra octets per HapticState (benchmarks)
  rt::RealtimeOptions realtime;
  /// Ticks before the allocation guard is armed (and then not before the peer and vr_server,
  /// where expected, have been heard from for 200 ticks; at the latest 10 000 ticks later).
  int warmup_ticks = 200;
  /// How the loop publishes its own state (README "The 1 kHz thread"):
  ///  * kAuto (default): write() inline on the loop thread when the writer is real-time safe
  ///    (transport::RawWriter::RealtimeSafe), otherwise one stderr line at construction and
  ///    a publisher thread (AsyncWriter);
  ///  * kThread: always the publisher thread;
  ///  * kInline: always inline, even when write() allocates (benchmarks only).
  enum class Publish : uint8_t { kAuto, kThread, kInline };
  Publish publish = Publish::kAuto;
  scenes::VrControlConfig vr_control;  ///< minimum admittance Y (thesis §2.2)
  scenes::DeviceLimits scene_device;   ///< the display as the scene sees it
  // ---- Faults (safety issue) ----
  /// No fresh valid peer sample for this long ⇒ the peer is lost [ms].
  double peer_timeout_ms = 20.0;
  /// Peer-dependent forces ramp from full to zero in this time after a loss [ms] (≤ 50).
  double peer_ramp_down_ms = 30.0;
  /// …and back in over this time when the peer returns (no step) [ms].
  double peer_ramp_up_ms = 250.0;
  /// A Contact older than this is not fresh (vr_server lost) [ms].
  double contact_timeout_ms = 50.0;
  /// Contact-dependent forces fade out / back in over these times [ms].
  double contact_ramp_down_ms = 30.0;
  double contact_ramp_up_ms = 100.0;
  /// Report a peer (and, with expects_contact, a vr_server) that never appears after [s].
  double absent_warning_s = 3.0;
  /// The scene needs Contacts from vr_server (drilling, saw on vr_server geometry).
  bool expects_contact = false;
  /// This process's incarnation id; 0 = draw a random one (the normal case).
  uint64_t incarnation = 0;
  /// Twin watch: a thread started by Start() publishes this node's name and incarnation every
  /// presence_period_ms in PresencePartition(user), and a reader there hears any other live
  /// node under the same name (each node's state reader only hears its peer's partition, so
  /// twins would otherwise never see each other). While a twin was heard within the last
  /// twin_hold_ms the node renders no coupling (the peer's gain ramps to zero, as after a
  /// loss) and reports kNameClash once per episode. Detection ≤ presence_period_ms after
  /// discovery (both vendors: well under 500 ms on loopback).
  double presence_period_ms = 50.0;
  double twin_hold_ms = 1000.0;
  /// Delay, jitter and loss put on received peer state before the scene sees it (tests and
  /// experiments; --link-delay-ms, --link-jitter-ms, --link-loss). Default: none.
  /// sample_rate_hz is set from rate_hz.
  transport::LinkShaperConfig link;
  /// Passivity control of the user–user coupling (--tdpa on|off), applied to the scene's
  /// output whenever a peer is configured: impedance f_d, admittance v_d (coupling/README.md).
  coupling::TdpaConfig tdpa;
  /// Virtual coupling between the display and impedance scenes (--virtual-coupling): the scene
  /// touches a proxy hung on the display by a spring–damper (scenes::CoupledProxy). Off: the
  /// scene touches the display's measured state, as before.
  bool virtual_coupling = false;
  scenes::CoupledProxyConfig coupled_proxy;
  // ---- Training (thesis Ch. 4, common/protocols/training) ----
  /// The strategy active at start-up (training::StrategyNames()); TrainingCommand changes it.
  std::string strategy = "control";
  training::StrategyParams strategy_params;
  /// This (trainer) node's device is the identified trainer model.
  bool model_trainer = false;
  /// A session starts the trials (--session): the person at the device waits for the first.
  bool session = false;
  /// Task axis, correct force band and time limit of the scene (scenes::TraitsOf).
  scenes::SceneTraits scene_traits;
  /// The trainer's observation axis Δy (FD v2, FVL): perpendicular to the task axis.
  Eigen::Vector3d observe_axis_W = Eigen::Vector3d::UnitY();
};

/// A command for the loop, validated by the non-real-time side (TrainingControl) before it is
/// pushed: the loop applies it at the next tick without checking anything.
struct LoopControl {
  enum class Kind : uint8_t { kStartTrial, kStopTrial, kSetStrategy, kSetParams, kCue };
  Kind kind = Kind::kStartTrial;
  uint32_t trial = 0;               ///< kStartTrial / kStopTrial
  int strategy = 0;                 ///< kSetStrategy: index into training::StrategyNames()
  training::StrategyParams params;  ///< kSetStrategy / kSetParams: the complete set
  uint32_t cue = 0;                 ///< kCue: the code heard
};

/// What the loop reports to the non-real-time side (printed, published as TrialEvent).
enum class LoopEventKind : uint8_t {
  kPeerLost,          ///< no fresh valid peer sample for peer_timeout
  kPeerBack,          ///< fresh valid samples again; coupling ramps back in
  kPeerNeverSeen,     ///< no valid peer sample absent_warning_s after start
  kPeerRestarted,     ///< a new incarnation of the peer was accepted
  kPeerDuplicate,     ///< two live incarnations under the peer's name: neither is rendered
  kNameClash,         ///< another node publishes under this node's own user name
  kContactLost,       ///< the latest Contact is older than contact_timeout (vr_server lost)
  kContactBack,       ///< fresh Contacts again (vr_server back or restarted)
  kContactNeverSeen,  ///< expects_contact and no Contact absent_warning_s after start
  kSceneEvent,        ///< a scene event (detail = the scenes::SceneEvent bit)
  kTrialStart,        ///< TrainingCommand start of trial `trial`
  kTrialStop,         ///< TrainingCommand stop (detail = ticks the trainer model was paused)
  kStrategySwitch,    ///< detail = index of the new strategy
  kModelPause,        ///< FVL-model: |f_t − f_s| ≥ f_tol, the trainer model holds
  kModelPlay,         ///< …back within tolerance (detail = ticks paused)
  kCueSent,           ///< the strategy sends a cue to the peer (detail = training::CueCode)
};
[[nodiscard]] const char* LoopEventName(LoopEventKind k) noexcept;

struct LoopEvent {
  LoopEventKind kind = LoopEventKind::kPeerLost;
  int64_t t_ns = 0;     ///< tick time
  double t_s = 0.0;     ///< since the trial started (the loop's start before the first trial)
  uint32_t trial = 0;   ///< trial number (0 before the first TrainingCommand start)
  uint64_t detail = 0;  ///< scene event bit / peer incarnation / samples received
  double position[3] = {0, 0, 0};
  double force_N = 0.0;  ///< thrust / force magnitude at the event
  /// HapticState.sequence_number of the last sample published up to this event's tick.
  uint64_t sequence = 0;
};

/// What the loop derives from its HapticLoopConfig once, at construction (const afterwards).
struct LoopSetup {
  uint32_t user_id = 0;
  uint32_t peer_id = 0;  ///< 0 = single user
  int64_t period_ns = 0;
  uint64_t max_ticks = 0;  ///< 0 = until RequestStop()
  uint64_t incarnation = 0;
  // Watchdogs. Times are tick times, so a virtual clock works as well.
  int64_t peer_timeout_ns = 0, contact_timeout_ns = 0, absent_warning_ns = 0, twin_hold_ns = 0;
  // Ramps are in loop time (per elapsed ns, not per tick), so a late tick never stretches them.
  double peer_up_per_ns = 0, peer_down_per_ns = 0, contact_up_per_ns = 0, contact_down_per_ns = 0;
  Eigen::Index task_axis = 2;  ///< index of the scene's task axis

  /// Validates the names, the rate and the fault times of `config` (core::InputError naming
  /// the flag and its accepted range) and derives the figures above.
  [[nodiscard]] static LoopSetup From(const HapticLoopConfig& config);
};

/// All run-time state of one loop, in one place: written by the loop thread unless marked
/// (docs/realtime-loop.md lists the stages that write it).
struct LoopData {
  explicit LoopData(const HapticLoopConfig& config);

  // ---- Receive threads (peer filter, twin watch) ----
  PeerTracker tracker;
  std::atomic<uint64_t> name_clashes{0};  ///< samples of another incarnation under our name

  // ---- This tick's values, and the messages in and out ----
  TickFrame frame;                  ///< what the stages computed (loop_frame.hpp)
  core::HapticStateMsg out{};       ///< this user's state as published
  core::HapticStateMsg peer_msg{};  ///< the peer's as released by the link shaper
  core::HapticStateMsg peer_rx{};   ///< as taken from DDS, before the link shaper
  core::ContactMsg contact_msg{};
  scenes::SceneInput proxy_in{};  ///< the scene's input with the proxy as "self"
  LoopControl control_msg{};

  // ---- Loop objects ----
  std::unique_ptr<transport::LinkShaper<core::HapticStateMsg>> link;
  coupling::CouplingTdpa tdpa;
  scenes::VrIndependentControl vr_control;
  scenes::PassivityMonitor passivity;
  scenes::CoupledProxy proxy;
  training::StrategyRunner strategy;
  training::StrategyInput strategy_in{};

  // ---- Clock and allocation guard ----
  uint64_t ticks = 0;
  int64_t prev_tick_ns = 0;
  int64_t start_ns = 0;
  uint64_t alloc_at_arm = 0;
  bool armed = false;
  // Writes right after a new DDS match (Cyclone allocates in them): counted apart.
  uint64_t match_events_seen = 0;
  uint64_t match_window_end_tick = 0;
  uint64_t last_write_allocations = 0;
  bool last_write_excused = false;
  bool publisher_started = false;  ///< (the thread that starts it, before the loop)

  // ---- Peer and contact watchdogs ----
  uint64_t last_peer_version = 0, last_contact_version = 0;
  int64_t last_peer_watch_ns = 0, last_contact_watch_ns = 0;
  int64_t last_peer_fresh_ns = 0;     ///< tick of the last fresh valid peer sample (0 = never)
  int64_t last_contact_fresh_ns = 0;  ///< tick of the last fresh Contact (0 = never)
  int64_t first_peer_ns = 0, first_contact_ns = 0;  ///< first fresh sample (arming, 0 = never)
  bool warned_no_peer = false, warned_no_contact = false;
  double peer_gain = 0.0, contact_gain = 0.0;
  uint64_t seen_restarts = 0, seen_duplicates = 0, seen_clashes = 0;
  int64_t last_twin_ns = 0;  ///< tick at which the clash count last grew (0 = never)
  bool twin = false;         ///< a twin was heard within twin_hold_ms
  uint64_t peer_losses = 0, contact_losses = 0;
  uint64_t self_stalls = 0;   ///< times this node itself stood still > peer timeout
  int64_t ease_start_ns = 0;  ///< 0: no easing of the peer's position after a self stall
  Eigen::Vector3d ease_from_W = Eigen::Vector3d::Zero();

  // ---- Coupling (passivity budget, virtual coupling) ----
  bool tdpa_started = false;
  bool recouple = false;             ///< re-base the budget at the next fresh sample
  uint64_t coupled_incarnation = 0;  ///< the peer incarnation of the budget's window
  uint64_t offered_incarnation = 0;  ///< of the last sample offered to the link shaper
  uint64_t recouplings = 0;          ///< budget re-bases (returns and new incarnations)
  bool proxy_started = false;

  // ---- Training ----
  Eigen::Vector3d felt_extra_W = Eigen::Vector3d::Zero();  ///< admittance correction, felt
  int64_t trial_start_ns = 0;
  bool end_point_reached = false;  ///< this trial's scene reported its end point (T_simstop)
  double correction_fade = 1.0;    ///< 1 → 0 over 100 ms after a student's end point
  bool paused = false;
  uint64_t paused_ticks = 0, pause_started_tick = 0;
  uint64_t strategy_switches = 0, trials_started = 0, clamped_ticks = 0;
};

class HapticLoop {
 public:
  /// Builds writers and readers (may allocate, may throw). `scene` and `device` must outlive
  /// the loop. Throws core::InputError for invalid names.
  HapticLoop(const HapticLoopConfig& config, transport::Participant& participant,
             device::Device& device, scenes::Scene& scene);
  ~HapticLoop();

  /// Starts the publisher thread (if any) and the loop thread (RT set-up happens on it).
  void Start();
  /// Starts only the publisher thread, for driving Tick() by hand (tests). Idempotent.
  void StartPublisher();
  void RequestStop() noexcept { stop_.store(true, std::memory_order_relaxed); }
  /// Waits for the loop to end (duration reached or stop requested).
  void Join();
  bool running() const noexcept { return running_.load(); }

  /// One period. Real-time safe. Returns false when the configured duration is over.
  bool Tick(int64_t now_ns) noexcept;

  const LoopStats& stats() const noexcept { return *stats_; }
  /// The coupling's passivity controller; read it on the loop's thread or after Join().
  const coupling::CouplingTdpa& tdpa() const noexcept { return d_.tdpa; }
  std::string realtime_summary() const { return rt_summary_; }
  /// Samples of the trial record; pop on a non-real-time thread.
  rt::SpscRing<TickRecord>& record() noexcept { return record_; }
  /// Fault and scene events for the non-real-time side; pop on one non-real-time thread.
  rt::SpscRing<LoopEvent>& events() noexcept { return events_; }
  /// Validated commands for the loop; push from one non-real-time thread (TrainingControl).
  rt::SpscRing<LoopControl>& control() noexcept { return control_; }
  /// The strategies (read after Join() or on the loop thread).
  const training::StrategyRunner& strategy() const noexcept { return d_.strategy; }
  /// Ticks the trainer model was held in the current (or last) trial.
  uint64_t paused_ticks() const noexcept { return d_.paused_ticks; }
  /// True while another live node publishes under this node's name (the coupling is off).
  bool twin_detected() const noexcept { return d_.twin; }
  /// Every figure of the run as JSON (see LoopStats::ToJson).
  [[nodiscard]] nlohmann::json StatsJson() const;
  uint64_t incarnation() const noexcept { return setup_.incarnation; }
  const HapticLoopConfig& config() const noexcept { return config_; }

 private:
  // ---- Set-up (constructor helpers) ----
  void InitData(transport::Participant& participant);
  void CreateStateWriter(transport::Participant& participant);
  void CreatePeerReader(transport::Participant& participant);
  void CreatePresence(transport::Participant& participant);
  void CreateContactReader(transport::Participant& participant);
  bool AcceptPeerSample(const core::HapticStateMsg& m, int64_t arrival_ns) noexcept;
  void Run();
  void RunPresence();

  // ---- The stages of one tick, in order (Tick) ----
  void ArmAllocationGuard(int64_t now) noexcept;
  void MeasurePeriod(int64_t now) noexcept;
  void ReadDevice(int64_t now) noexcept;
  void PublishState() noexcept;
  void TakePeer(int64_t now) noexcept;
  void TakeContact(int64_t now) noexcept;
  void Render(int64_t now) noexcept;
  void Present() noexcept;
  void RecordTick() noexcept;
  bool EndTick(int64_t now) noexcept;

  // ---- Parts of the stages ----
  /// Splits the allocations counted in one state write into write/match allocations.
  void CountWriteAllocations(uint64_t n) noexcept;
  void DetectSelfStall(int64_t now) noexcept;
  void EasePeer(int64_t now) noexcept;
  void WatchPeer(int64_t now, bool fresh) noexcept;
  void WatchTwin(int64_t now) noexcept;
  void WatchContact(int64_t now, bool fresh) noexcept;
  void ApplyControl(const LoopControl& c, int64_t now) noexcept;
  void RunScene() noexcept;
  void ApplyStrategy(int64_t now) noexcept;
  void ReportPause(int64_t now) noexcept;
  void ApplyPassivity() noexcept;
  void ClampToLimits() noexcept;
  void EmitSceneEvents(int64_t now) noexcept;
  void Emit(LoopEventKind kind, int64_t now, uint64_t detail) noexcept;
  [[nodiscard]] static double Ramp(double gain, bool up, double up_rate, double down_rate,
                                   int64_t elapsed_ns) noexcept;

  // ---- Configuration: fixed at construction ----
  const HapticLoopConfig config_;
  device::Device& device_;
  scenes::Scene& scene_;
  const std::unique_ptr<LoopStats> stats_;
  rt::SpscRing<TickRecord> record_;
  rt::SpscRing<LoopEvent> events_;
  rt::SpscRing<LoopControl> control_;
  LoopData d_;  ///< all run-time state
  const LoopSetup setup_;

  // ---- Endpoints and threads ----
  std::unique_ptr<transport::Writer<core::HapticStateMsg>> state_writer_;      // inline
  std::unique_ptr<transport::AsyncWriter<core::HapticStateMsg>> state_async_;  // default
  std::unique_ptr<transport::LatestReader<core::HapticStateMsg>> peer_reader_;
  std::unique_ptr<transport::LatestReader<core::ContactMsg>> contact_reader_;
  // Twin watch (see HapticLoopConfig::presence_period_ms): its own writer and reader, in a
  // partition that neither the state writer nor any state reader is in.
  std::unique_ptr<transport::Writer<core::HapticStateMsg>> presence_writer_;
  std::unique_ptr<transport::LatestReader<core::HapticStateMsg>> presence_reader_;
  std::thread presence_thread_;
  std::mutex presence_mu_;
  std::condition_variable presence_cv_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
  std::string rt_summary_;
  std::thread thread_;
};

/// Converts a received HapticState to the plain tool state used by scenes. Real-time safe.
void ToToolState(const core::HapticStateMsg& m, core::ToolState& out) noexcept;

}  // namespace hvt::haptics
