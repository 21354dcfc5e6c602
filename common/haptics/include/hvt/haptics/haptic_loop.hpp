#pragma once
/// The 1 kHz haptic loop of one user (thesis Computer II/III).
///
/// Each tick, on absolute deadlines: read the device, publish this user's HapticState, take
/// the peer's latest HapticState directly from DDS (no relay), take the latest Contact, run the
/// scene, turn its output into the device's desired position (VR-independent control), command
/// the device. Nothing on the loop thread allocates, locks a contended mutex, logs or does
/// I/O after start-up: inputs come through latest-value slots, outputs through a
/// best-effort write and a wait-free ring drained by a recorder thread.

#include <atomic>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "hvt/core/messages.hpp"
#include "hvt/device/device.hpp"
#include "hvt/haptics/loop_stats.hpp"
#include "hvt/haptics/peer_validation.hpp"
#include "hvt/rt/realtime.hpp"
#include "hvt/rt/spsc_ring.hpp"
#include "hvt/scenes/device_limits.hpp"
#include "hvt/scenes/scene.hpp"
#include "hvt/scenes/stability.hpp"
#include "hvt/scenes/vr_independent_control.hpp"
#include "hvt/transport/async_writer.hpp"
#include "hvt/transport/typed.hpp"

namespace hvt::haptics {

struct HapticLoopConfig {
  std::string user;                       ///< this user's name (≤ 15 characters)
  std::string peer;                       ///< the peer's name ("" = single user)
  core::WireRole role = core::WireRole::kStudent;
  double rate_hz = 1000.0;
  double duration_s = 0.0;                ///< 0 = until RequestStop()
  uint16_t payload_bytes = 0;             ///< extra octets per HapticState (benchmarks)
  rt::RealtimeOptions realtime;
  int warmup_ticks = 200;                 ///< ticks before the allocation guard is armed
  /// How the loop publishes its own state (README "The 1 kHz thread"):
  ///  * kAuto (default): write() inline on the loop thread when the writer is real-time safe
  ///    (transport::RawWriter::RealtimeSafe), otherwise one stderr line at construction and
  ///    a publisher thread (AsyncWriter);
  ///  * kThread: always the publisher thread;
  ///  * kInline: always inline, even when write() allocates (benchmarks only).
  enum class Publish : uint8_t { kAuto, kThread, kInline };
  Publish publish = Publish::kAuto;
  scenes::VrControlConfig vr_control;     ///< minimum admittance Y (SPEC §3)
  scenes::DeviceLimits scene_device;      ///< the display as the scene sees it
};

/// One sample of the trial record (drained off the loop by the recorder).
struct TickRecord {
  int64_t t_ns;
  uint64_t sequence;
  double p[3], v[3], f_meas[3], f_d[3], v_d[3];
  double peer_p[3], peer_f[3];
  uint32_t scene_state;
  uint32_t events;
  uint8_t causality;
  uint8_t peer_fresh;
  double contact_depth;
  uint8_t in_contact;
  uint8_t cue;                 ///< scenes::AcousticCue
  double passivity_J;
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
  std::string realtime_summary() const { return rt_summary_; }
  /// Samples of the trial record; pop on a non-real-time thread.
  rt::SpscRing<TickRecord>& record() noexcept { return record_; }
  /// Every figure of the run as JSON (see LoopStats::ToJson).
  nlohmann::json StatsJson() const;

 private:
  void Run();
  void OnPeerSample(const core::HapticStateMsg& m, int64_t arrival_ns) noexcept;

  HapticLoopConfig config_;
  device::Device& device_;
  scenes::Scene& scene_;
  uint32_t user_id_;
  uint32_t peer_id_;
  int64_t period_ns_;
  uint64_t max_ticks_;

  std::unique_ptr<LoopStats> stats_;
  rt::SpscRing<TickRecord> record_;

  // Receive-thread state of the peer filter.
  uint64_t last_peer_sequence_rx_ = 0;

  std::unique_ptr<transport::Writer<core::HapticStateMsg>> state_writer_;        // inline
  std::unique_ptr<transport::AsyncWriter<core::HapticStateMsg>> state_async_;   // default
  std::unique_ptr<transport::LatestReader<core::HapticStateMsg>> peer_reader_;
  std::unique_ptr<transport::LatestReader<core::ContactMsg>> contact_reader_;

  // Loop-thread state, preallocated.
  core::HapticStateMsg out_{};
  core::HapticStateMsg peer_msg_{};
  core::ContactMsg contact_msg_{};
  scenes::SceneInput in_{};
  scenes::SceneOutput scene_out_{};
  device::DeviceCommand cmd_{};
  scenes::VrIndependentControl vr_control_;
  scenes::PassivityMonitor passivity_;
  Eigen::Vector3d x_d_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_d_ = Eigen::Vector3d::Zero();
  uint64_t last_peer_version_ = 0;
  uint64_t last_contact_version_ = 0;
  uint64_t ticks_ = 0;
  int64_t prev_tick_ns_ = 0;
  int64_t start_ns_ = 0;
  uint64_t alloc_at_arm_ = 0;
  bool armed_ = false;
  bool publisher_started_ = false;

  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
  std::string rt_summary_;
  std::thread thread_;
};

/// Converts a received HapticState to the plain tool state used by scenes. Real-time safe.
void ToToolState(const core::HapticStateMsg& m, core::ToolState& out) noexcept;

}  // namespace hvt::haptics
