#include "hvt/haptics/haptic_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "hvt/core/clock.hpp"
#include "hvt/core/error.hpp"
#include "hvt/rt/alloc_counter.hpp"

namespace hvt::haptics {
namespace {

Eigen::Vector3d Get(const core::Vec3& a) noexcept { return {a[0], a[1], a[2]}; }
void Put(double (&dst)[3], const Eigen::Vector3d& v) noexcept {
  dst[0] = v.x();
  dst[1] = v.y();
  dst[2] = v.z();
}

bool MakeStrategyNeedsPeer(const std::string& name) {
  return training::MakeStrategy(name)->NeedsPeer();  // throws for an unknown name
}

uint64_t RandomIncarnation() {
  std::random_device rd;
  uint64_t v = 0;
  while (v == 0) v = (static_cast<uint64_t>(rd()) << 32) ^ rd() ^ core::MonotonicNs();
  return v;
}

void CheckRange(double v, double lo, double hi, const char* flag, const char* unit) {
  if (!(v >= lo && v <= hi)) {  // also refuses NaN
    throw core::InputError(std::string(flag) + " must be in [" + core::FormatNumber(lo) + ", " +
                           core::FormatNumber(hi) + "] " + unit + ", got " + core::FormatNumber(v));
  }
}

void CheckNames(const HapticLoopConfig& config) {
  if (config.user.empty() || config.user.size() >= core::kNameLength) {
    throw core::InputError("--user must have 1 to 15 characters, got '" + config.user + "'");
  }
  if (config.peer.size() >= core::kNameLength) {
    throw core::InputError("--peer must have at most 15 characters, got '" + config.peer + "'");
  }
  if (!config.peer.empty() && config.peer == config.user) {
    throw core::InputError("--peer must name another user than --user ('" + config.user + "')");
  }
}

void CheckFaultTimes(const HapticLoopConfig& config) {
  CheckRange(config.peer_timeout_ms, 1.0, 1000.0, "--peer-timeout", "ms");
  CheckRange(config.peer_ramp_down_ms, 1.0, 50.0, "--peer-ramp-down", "ms");
  CheckRange(config.peer_ramp_up_ms, 1.0, 5000.0, "--peer-ramp-up", "ms");
  CheckRange(config.contact_timeout_ms, 1.0, 10000.0, "--contact-timeout", "ms");
  CheckRange(config.contact_ramp_down_ms, 1.0, 1000.0, "contact ramp down", "ms");
  CheckRange(config.contact_ramp_up_ms, 1.0, 5000.0, "contact ramp up", "ms");
  CheckRange(config.absent_warning_s, 0.1, 3600.0, "absent warning", "s");
  if (config.presence_period_ms != 0.0) {
    CheckRange(config.presence_period_ms, 5.0, 1000.0, "presence period", "ms");
  }
  CheckRange(config.twin_hold_ms, 2.0 * config.presence_period_ms, 60000.0, "twin hold", "ms");
  const double period_ms = 1e3 / config.rate_hz;
  if (config.peer_timeout_ms < 2.0 * period_ms || config.contact_timeout_ms < 2.0 * period_ms) {
    throw core::InputError(
        "--peer-timeout and --contact-timeout must be at least two loop "
        "periods (" +
        core::FormatNumber(2.0 * period_ms) + " ms at --rate " +
        core::FormatNumber(config.rate_hz) + ")");
  }
}

}  // namespace

void ToToolState(const core::HapticStateMsg& m, core::ToolState& out) noexcept {
  out.p_W = Get(m.position);
  out.q_WT =
      Eigen::Quaterniond(m.orientation[0], m.orientation[1], m.orientation[2], m.orientation[3]);
  out.v_W = Get(m.linear_velocity);
  out.w_W = Get(m.angular_velocity);
  out.f_meas_W = Get(m.measured_force);
  out.tau_meas_W = Get(m.measured_torque);
}

LoopSetup LoopSetup::From(const HapticLoopConfig& config) {
  CheckNames(config);
  if (!(config.rate_hz >= 10.0 && config.rate_hz <= 10000.0)) {
    throw core::InputError("--rate must be in [10, 10000] Hz");
  }
  CheckFaultTimes(config);
  LoopSetup s;
  s.user_id = core::UserId(config.user);
  s.peer_id = config.peer.empty() ? 0 : core::UserId(config.peer);
  s.period_ns = static_cast<int64_t>(std::llround(1e9 / config.rate_hz));
  s.max_ticks = config.duration_s > 0
                    ? static_cast<uint64_t>(std::llround(config.duration_s * config.rate_hz))
                    : 0;
  s.incarnation = config.incarnation != 0 ? config.incarnation : RandomIncarnation();
  s.peer_timeout_ns = static_cast<int64_t>(config.peer_timeout_ms * 1e6);
  s.contact_timeout_ns = static_cast<int64_t>(config.contact_timeout_ms * 1e6);
  s.absent_warning_ns = static_cast<int64_t>(config.absent_warning_s * 1e9);
  s.twin_hold_ns = static_cast<int64_t>(config.twin_hold_ms * 1e6);
  s.peer_up_per_ns = 1e-6 / config.peer_ramp_up_ms;
  s.peer_down_per_ns = 1e-6 / config.peer_ramp_down_ms;
  s.contact_up_per_ns = 1e-6 / config.contact_ramp_up_ms;
  s.contact_down_per_ns = 1e-6 / config.contact_ramp_down_ms;
  config.scene_traits.task_axis_W.cwiseAbs().maxCoeff(&s.task_axis);
  return s;
}

LoopData::LoopData(const HapticLoopConfig& config)
    : vr_control(config.vr_control, config.scene_device),
      proxy(config.coupled_proxy),
      strategy(config.strategy, config.strategy_params) {}

HapticLoop::HapticLoop(const HapticLoopConfig& config, transport::Participant& participant,
                       device::Device& device, scenes::Scene& scene)
    : config_(config),
      device_(device),
      scene_(scene),
      stats_(std::make_unique<LoopStats>()),
      record_(1u << 16),
      events_(256),
      control_(64),
      d_(config),
      setup_(LoopSetup::From(config)) {
  InitData(participant);
  if (config.peer.empty() && MakeStrategyNeedsPeer(config.strategy)) {
    throw core::InputError("--strategy " + config.strategy +
                           " is a multi-user strategy and needs --peer (the trainer is user 2)");
  }
  CreateStateWriter(participant);
  if (setup_.peer_id != 0) CreatePeerReader(participant);
  if (config.presence_period_ms > 0.0) CreatePresence(participant);
  CreateContactReader(participant);
}

void HapticLoop::InitData(transport::Participant& participant) {
  TickFrame& f = d_.frame;
  f.in.peer_gain = 0.0;
  f.in.contact_gain = 0.0;
  f.in.contact_fresh = false;
  f.in.dt_s = 1.0 / config_.rate_hz;
  f.task_axis = setup_.task_axis;
  {
    transport::LinkShaperConfig link = config_.link;
    link.sample_rate_hz = config_.rate_hz;
    d_.link = std::make_unique<transport::LinkShaper<core::HapticStateMsg>>(link);  // validates
  }
  d_.tdpa = coupling::CouplingTdpa(config_.tdpa);  // validates
  d_.out.user_id = setup_.user_id;
  d_.out.user_name = core::MakeName(config_.user);
  d_.out.role = config_.role;
  d_.out.padding_bytes = config_.payload_bytes;
  d_.out.incarnation = setup_.incarnation;
  d_.out.vendor = transport::WireVendor(participant.vendor());
  training::StrategyInput& si = d_.strategy_in;
  si.role = config_.role == core::WireRole::kStudent ? training::Role::kStudent
                                                     : training::Role::kTrainer;
  si.model_trainer = config_.model_trainer;
  si.scene = &f.in;
  si.task_axis_W = config_.scene_traits.task_axis_W;
  si.observe_axis_W = config_.observe_axis_W;
  si.band_min_N = config_.scene_traits.band_min_N;
  si.band_max_N = config_.scene_traits.band_max_N;
  f.cmd.shown.band_min_N = config_.scene_traits.band_min_N;
  f.cmd.shown.band_max_N = config_.scene_traits.band_max_N;
  f.cmd.shown.task_axis_W = config_.scene_traits.task_axis_W;
  f.cmd.shown.session = config_.session;
}

void HapticLoop::CreateStateWriter(transport::Participant& participant) {
  // Own state in this user's partition, the peer's read from the peer's: no process matches its
  // own writer (topics.hpp). The writer registers this user's instance and, where the vendor
  // has one, prepares its real-time path (README "The 1 kHz thread").
  transport::EndpointOptions own;
  own.partitions = {transport::StatePartition(config_.user)};
  own.realtime_key_sample = &d_.out;
  auto writer = std::make_unique<transport::Writer<core::HapticStateMsg>>(
      participant, transport::kHapticStateTopic, own);
  using Publish = HapticLoopConfig::Publish;
  if (config_.publish == Publish::kInline ||
      (config_.publish == Publish::kAuto && writer->RealtimeSafe())) {
    state_writer_ = std::move(writer);
    return;
  }
  if (config_.publish == Publish::kAuto && participant.vendor() != transport::Vendor::kInProcess) {
    std::fprintf(stderr, "%s: %s; publishing through a hand-off thread\n", config_.user.c_str(),
                 writer->RealtimeNote().c_str());
  }
  state_async_ = std::make_unique<transport::AsyncWriter<core::HapticStateMsg>>(std::move(*writer));
}

bool HapticLoop::AcceptPeerSample(const core::HapticStateMsg& m, int64_t arrival_ns) noexcept {
  // Runs on the receive thread.
  if (m.user_id == setup_.user_id) {
    // Our own samples come back on some vendors; another incarnation is a second node
    // started under this node's name.
    if (m.incarnation != setup_.incarnation) {
      d_.name_clashes.fetch_add(1, std::memory_order_relaxed);
    }
    return false;
  }
  if (m.user_id != setup_.peer_id) return false;  // third users
  stats_->received.fetch_add(1, std::memory_order_relaxed);
  stats_->oneway.Record(arrival_ns - m.send_time_ns);
  const Rejection r = d_.tracker.Check(m, device_.limits(), arrival_ns);
  stats_->lost.store(d_.tracker.lost(), std::memory_order_relaxed);
  if (r != Rejection::kAccepted) {
    stats_->rejected[static_cast<std::size_t>(r)].fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  return true;
}

void HapticLoop::CreatePeerReader(transport::Participant& participant) {
  transport::EndpointOptions peer;
  peer.partitions = {transport::StatePartition(config_.peer)};
  peer_reader_ = std::make_unique<transport::LatestReader<core::HapticStateMsg>>(
      participant, transport::kHapticStateTopic,
      [this](const core::HapticStateMsg& m, int64_t arrival_ns) {
        return AcceptPeerSample(m, arrival_ns);
      },
      peer);
}

void HapticLoop::CreatePresence(transport::Participant& participant) {
  transport::EndpointOptions presence;
  presence.partitions = {transport::PresencePartition(config_.user)};
  presence_writer_ = std::make_unique<transport::Writer<core::HapticStateMsg>>(
      participant, transport::kHapticStateTopic, presence);
  presence_reader_ = std::make_unique<transport::LatestReader<core::HapticStateMsg>>(
      participant, transport::kHapticStateTopic,
      [this](const core::HapticStateMsg& m, int64_t) {
        if (m.user_id == setup_.user_id && m.incarnation != setup_.incarnation) {
          d_.name_clashes.fetch_add(1, std::memory_order_relaxed);
        }
        return false;  // only counted: the loop reads name_clashes
      },
      presence);
}

void HapticLoop::CreateContactReader(transport::Participant& participant) {
  contact_reader_ = std::make_unique<transport::LatestReader<core::ContactMsg>>(
      participant, transport::kContactTopic, [this](const core::ContactMsg& c, int64_t arrival_ns) {
        if (c.user_id != setup_.user_id) return false;
        stats_->contacts.fetch_add(1, std::memory_order_relaxed);
        stats_->contact_latency.Record(arrival_ns - c.pose_send_time_ns);
        if (!IsValidContact(c)) {  // NaN or garbage never reaches the scene
          stats_->contacts_rejected.fetch_add(1, std::memory_order_relaxed);
          return false;
        }
        return true;
      });
}

HapticLoop::~HapticLoop() {
  RequestStop();
  if (thread_.joinable()) thread_.join();
  { std::lock_guard<std::mutex> lock(presence_mu_); }
  presence_cv_.notify_all();
  if (presence_thread_.joinable()) presence_thread_.join();
  if (state_async_) state_async_->Stop();
}

double HapticLoop::Ramp(double gain, bool up, double up_rate, double down_rate,
                        int64_t elapsed_ns) noexcept {
  const double dt = static_cast<double>(std::max<int64_t>(elapsed_ns, 0));
  return up ? std::min(1.0, gain + up_rate * dt) : std::max(0.0, gain - down_rate * dt);
}

void HapticLoop::Emit(LoopEventKind kind, int64_t now, uint64_t detail) noexcept {
  const TickFrame& f = d_.frame;
  LoopEvent e;
  e.kind = kind;
  e.t_ns = now;
  e.t_s = f.in.t_s;
  e.trial = f.trial;
  e.detail = detail;
  Put(e.position, f.in.self.p_W);
  e.force_N = f.in.self.f_meas_W.norm();
  e.sequence = d_.out.sequence_number;
  // A full ring drops the event and counts it (never blocks the loop).
  if (!events_.TryPush(e)) ++stats_->events_dropped;
}

void HapticLoop::WatchPeer(int64_t now, bool fresh) noexcept {
  if (fresh) d_.last_peer_fresh_ns = now;
  if (fresh && d_.first_peer_ns == 0) d_.first_peer_ns = now;
  // Lost at the first tick that finds no fresh sample within the last peer_timeout (the tick
  // one period earlier still had one within reach): detection ≤ peer_timeout.
  const bool alive = d_.last_peer_fresh_ns != 0 &&
                     now - d_.last_peer_fresh_ns <= setup_.peer_timeout_ns - setup_.period_ns;
  if (alive != d_.frame.peer_alive) {
    if (alive) {
      Emit(LoopEventKind::kPeerBack, now, d_.peer_losses);  // 0: the first appearance
      // A return (after a loss, a stall or the end of a duplicate) is a new coupling: the
      // passivity budget starts a fresh window this tick (ApplyPassivity).
      if (d_.peer_losses > 0) d_.recouple = true;
    } else {
      ++d_.peer_losses;
      Emit(LoopEventKind::kPeerLost, now, d_.peer_losses);
      d_.link->Flush();  // nothing held from before the loss is released after it
    }
    d_.frame.peer_alive = alive;
  }
  if (!d_.warned_no_peer && d_.last_peer_fresh_ns == 0 &&
      now - d_.start_ns >= setup_.absent_warning_ns) {
    d_.warned_no_peer = true;
    Emit(LoopEventKind::kPeerNeverSeen, now, stats_->received.load(std::memory_order_relaxed));
  }
  if (const uint64_t n = d_.tracker.restarts(); n != d_.seen_restarts) {
    d_.seen_restarts = n;
    Emit(LoopEventKind::kPeerRestarted, now, d_.tracker.current());
  }
  if (const uint64_t n = d_.tracker.duplicates_detected(); n != d_.seen_duplicates) {
    d_.seen_duplicates = n;
    Emit(LoopEventKind::kPeerDuplicate, now, n);
  }
  WatchTwin(now);
  // The ramps run on loop time: after this node itself stood still (a 200 ms SIGSTOP) the
  // first tick finds the peer stale, and ramping by the whole gap cut the coupling force in
  // one tick (6.7 N in fault_bench spring_stall); at most two periods per tick, the fade-out
  // takes its 30 ms of ticks from where the hand is.
  const int64_t watch_dt =
      d_.last_peer_watch_ns == 0
          ? 0
          : std::min<int64_t>(now - d_.last_peer_watch_ns, 2 * setup_.period_ns);
  d_.peer_gain = Ramp(d_.peer_gain, alive && !d_.twin, setup_.peer_up_per_ns,
                      setup_.peer_down_per_ns, watch_dt);
  d_.last_peer_watch_ns = now;
  d_.frame.in.peer_gain = d_.peer_gain;
}

void HapticLoop::WatchTwin(int64_t now) noexcept {
  // Twin watch: while another node is heard under this name, no coupling (ramped out like a
  // lost peer); reported once per episode.
  if (const uint64_t n = d_.name_clashes.load(std::memory_order_relaxed); n != d_.seen_clashes) {
    d_.seen_clashes = n;
    d_.last_twin_ns = now;
    if (!d_.twin) Emit(LoopEventKind::kNameClash, now, n);
    d_.twin = true;
  } else if (d_.twin && now - d_.last_twin_ns > setup_.twin_hold_ns) {
    d_.twin = false;
  }
}

void HapticLoop::WatchContact(int64_t now, bool fresh) noexcept {
  if (fresh) d_.last_contact_fresh_ns = now;
  if (fresh && d_.first_contact_ns == 0) d_.first_contact_ns = now;
  const bool alive = d_.last_contact_fresh_ns != 0 &&
                     now - d_.last_contact_fresh_ns <= setup_.contact_timeout_ns - setup_.period_ns;
  if (alive != d_.frame.contact_alive) {
    if (alive) {
      Emit(LoopEventKind::kContactBack, now, d_.contact_losses);
    } else {
      ++d_.contact_losses;
      Emit(LoopEventKind::kContactLost, now, d_.contact_losses);
    }
    d_.frame.contact_alive = alive;
  }
  if (config_.expects_contact && !d_.warned_no_contact && d_.last_contact_fresh_ns == 0 &&
      now - d_.start_ns >= setup_.absent_warning_ns) {
    d_.warned_no_contact = true;
    Emit(LoopEventKind::kContactNeverSeen, now, 0);
  }
  d_.contact_gain =
      Ramp(d_.contact_gain, alive, setup_.contact_up_per_ns, setup_.contact_down_per_ns,
           d_.last_contact_watch_ns == 0 ? 0 : now - d_.last_contact_watch_ns);
  d_.last_contact_watch_ns = now;
  d_.frame.in.contact_fresh = alive;
  d_.frame.in.contact_gain = d_.contact_gain;
}

const char* LoopEventName(LoopEventKind k) noexcept {
  switch (k) {
    case LoopEventKind::kPeerLost:
      return "peer_lost";
    case LoopEventKind::kPeerBack:
      return "peer_back";
    case LoopEventKind::kPeerNeverSeen:
      return "peer_never_seen";
    case LoopEventKind::kPeerRestarted:
      return "peer_restarted";
    case LoopEventKind::kPeerDuplicate:
      return "peer_duplicate";
    case LoopEventKind::kNameClash:
      return "name_clash";
    case LoopEventKind::kContactLost:
      return "contact_lost";
    case LoopEventKind::kContactBack:
      return "contact_back";
    case LoopEventKind::kContactNeverSeen:
      return "contact_never_seen";
    case LoopEventKind::kSceneEvent:
      return "scene_event";
    case LoopEventKind::kTrialStart:
      return "trial_start";
    case LoopEventKind::kTrialStop:
      return "trial_stop";
    case LoopEventKind::kStrategySwitch:
      return "strategy_switch";
    case LoopEventKind::kModelPause:
      return "model_pause";
    case LoopEventKind::kModelPlay:
      return "model_play";
    case LoopEventKind::kCueSent:
      return "cue_sent";
  }
  return "?";
}

void HapticLoop::Start() {
  running_.store(true);
  StartPublisher();
  if (presence_writer_) presence_thread_ = std::thread([this] { RunPresence(); });
  thread_ = std::thread([this] { Run(); });
}

void HapticLoop::RunPresence() {
  // Not the loop thread: a plain write every presence period until the loop stops. A write
  // the vendor refuses is retried at the next period (the twin watch needs one to arrive).
  core::HapticStateMsg m{};
  m.user_id = setup_.user_id;
  m.user_name = core::MakeName(config_.user);
  m.role = config_.role;
  m.incarnation = setup_.incarnation;
  const auto period = std::chrono::microseconds(
      static_cast<int64_t>(std::llround(config_.presence_period_ms * 1000.0)));
  std::unique_lock<std::mutex> lock(presence_mu_);
  while (!stop_.load(std::memory_order_relaxed)) {
    ++m.sequence_number;
    m.send_time_ns = core::MonotonicNs();
    if (!presence_writer_->Write(m)) ++stats_->presence_write_failures;
    presence_cv_.wait_for(lock, period, [this] { return stop_.load(); });
  }
}

void HapticLoop::StartPublisher() {
  if (state_async_ && !d_.publisher_started) {
    d_.publisher_started = true;
    // The publisher runs on the loop's CPU one priority above it: a post preempts the loop
    // right away on the same CPU (like an interrupt handler), instead of waking a thread on
    // the other CPU, which costs a VM inter-processor wake-up (measured: README, "The 1 kHz
    // thread"). The loop itself still never enters DDS.
    rt::RealtimeOptions pub = config_.realtime;
    pub.priority = std::min(99, pub.priority + 1);
    const std::string who = config_.user + " publisher";
    state_async_->Start([pub, who] { rt::ApplyRealtime(pub, who.c_str()); });
  }
}

void HapticLoop::Join() {
  if (thread_.joinable()) thread_.join();
}

void HapticLoop::Run() {
  rt_summary_ = rt::ApplyRealtime(config_.realtime, config_.user.c_str());
  if (config_.realtime.enable && config_.realtime.fifo_other_threads) {
    // DDS receive threads hand samples over; below the publisher (prio − 1), above load.
    const int n =
        rt::RaiseOtherThreads(std::max(1, config_.realtime.priority - 10), config_.user.c_str());
    rt_summary_ += ", " + std::to_string(n) + " DDS threads SCHED_FIFO " +
                   std::to_string(std::max(1, config_.realtime.priority - 10));
  }
  stats_->allocations_counted = rt::AllocCounter::Available();
  rt::PeriodicTimer timer(setup_.period_ns);
  d_.start_ns = core::MonotonicNs();
  timer.Start();
  while (!stop_.load(std::memory_order_relaxed)) {
    const int64_t now = timer.WaitNext();
    if (!Tick(now)) break;
  }
  if (d_.armed) {
    rt::AllocCounter::DisarmThisThread();
    const uint64_t all = rt::AllocCounter::ArmedAllocations() - d_.alloc_at_arm;
    stats_->loop_allocations = all - std::min(all, stats_->write_allocations);
    if (all > 0) stats_->loop_allocation_sites = rt::AllocCounter::Sites();
  }
  running_.store(false);
}

void HapticLoop::CountWriteAllocations(uint64_t n) noexcept {
  // Allocations inside the vendor's state write are counted apart (write_allocations): Cyclone
  // takes a new message from the heap when its pool is empty — in the first write after a
  // reader matched (a console or a logger joining, the peer's reader matching after its
  // writer was heard) and when other threads' traffic has the pool's free messages in flight.
  // Of them, those from the write before a match event to kMatchWindowTicks after are also
  // match_allocations. Every allocation elsewhere in the tick is the loop's own.
  constexpr uint64_t kMatchWindowTicks = 20;
  LoopStats& s = *stats_;
  s.write_allocations += n;
  const uint64_t events = state_writer_->MatchEvents();
  if (events != d_.match_events_seen) {
    d_.match_events_seen = events;
    d_.match_window_end_tick = d_.ticks + kMatchWindowTicks;
    if (!d_.last_write_excused && d_.last_write_allocations > 0) {
      s.match_allocations += d_.last_write_allocations;
    }
  }
  d_.last_write_allocations = n;
  d_.last_write_excused = d_.ticks < d_.match_window_end_tick;
  if (d_.last_write_excused) s.match_allocations += n;
}

// One period: the stages in order (docs/realtime-loop.md). Each writes its part of d_.frame.
bool HapticLoop::Tick(int64_t now) noexcept {
  ArmAllocationGuard(now);
  MeasurePeriod(now);
  ReadDevice(now);   // 1. the device's state; the commands validated by TrainingControl
  PublishState();    // 2. this user's HapticState (best effort, never blocks)
  TakePeer(now);     // 3. the peer's latest state, through the link shaper
  TakeContact(now);  // 4. the latest Contact from vr_server
  Render(now);       // 5. scene → strategy → passivity → clamp → VR-independent control
  Present();         // 6. the device command and what the screen and speaker show
  RecordTick();      // 7. the trial record for the recorder thread
  return EndTick(now);
}

void HapticLoop::ArmAllocationGuard(int64_t now) noexcept {
  // The allocation guard is armed after the warm-up ticks and once the remote participants
  // this loop depends on have been heard from for kArmSettleTicks (Cyclone allocates in the
  // first write after each new match, README "The 1 kHz thread"): the peer if there is one,
  // vr_server if the scene needs Contacts. One that never appears arms it 10 s later anyway.
  if (d_.armed || d_.ticks < static_cast<uint64_t>(config_.warmup_ticks)) return;
  constexpr uint64_t kArmSettleTicks = 200, kArmLatestTicks = 10000;
  const int64_t settle_ns = static_cast<int64_t>(kArmSettleTicks) * setup_.period_ns;
  auto heard = [&](bool expected, int64_t first_ns) {
    return !expected || (first_ns != 0 && now - first_ns >= settle_ns);
  };
  if ((heard(peer_reader_ != nullptr, d_.first_peer_ns) &&
       heard(config_.expects_contact, d_.first_contact_ns)) ||
      d_.ticks >= static_cast<uint64_t>(config_.warmup_ticks) + kArmLatestTicks) {
    d_.alloc_at_arm = rt::AllocCounter::ArmedAllocations();
    if (state_writer_) d_.match_events_seen = state_writer_->MatchEvents();
    rt::AllocCounter::ArmThisThread();
    d_.armed = true;
  }
}

void HapticLoop::MeasurePeriod(int64_t now) noexcept {
  LoopStats& s = *stats_;
  if (d_.prev_tick_ns != 0) {
    const int64_t period = now - d_.prev_tick_ns;
    s.period.Record(period);
    s.jitter.Record(period > setup_.period_ns ? period - setup_.period_ns
                                              : setup_.period_ns - period);
    if (period > 2 * setup_.period_ns) ++s.missed_deadlines;
  }
  d_.prev_tick_ns = now;
  if (d_.start_ns == 0) d_.start_ns = now;
}

void HapticLoop::ReadDevice(int64_t now) noexcept {
  TickFrame& f = d_.frame;
  f.t_ns = now;
  device_.Read(f.in.self);
  if (d_.trial_start_ns == 0) d_.trial_start_ns = d_.start_ns;
  for (int i = 0; i < 4 && control_.TryPop(d_.control_msg); ++i) ApplyControl(d_.control_msg, now);
  f.in.t_s = static_cast<double>(now - d_.trial_start_ns) * 1e-9;
}

void HapticLoop::PublishState() noexcept {
  // The scene's values are the previous tick's (the scene runs after publishing).
  TickFrame& f = d_.frame;
  f.passivity_J = d_.passivity.margin_J();
  f.coupling_energy_in_J = d_.tdpa.energy_in_J();
  f.coupling_energy_out_J = d_.tdpa.energy_out_J();
  f.strategy = d_.strategy.active();
  ++d_.out.sequence_number;
  FillState(f, d_.out);  // the field table (loop_frame.cpp)
  d_.out.send_time_ns = core::MonotonicNs();
  if (state_async_) {
    state_async_->Post(d_.out);
    return;
  }
  const uint64_t before = d_.armed ? rt::AllocCounter::ArmedAllocations() : 0;
  const bool written = state_writer_->Write(d_.out);
  if (d_.armed) CountWriteAllocations(rt::AllocCounter::ArmedAllocations() - before);
  if (!written) ++stats_->state_write_failures;  // best effort: the next tick's replaces it
}

void HapticLoop::TakePeer(int64_t now) noexcept {
  TickFrame& f = d_.frame;
  f.peer_fresh = false;
  if (!peer_reader_) return;
  DetectSelfStall(now);
  int64_t arrival = 0;
  uint64_t version = 0;
  // A new sample goes into the link shaper (identity by default); the scene gets what the
  // shaper releases, so delay, jitter and loss act on everything derived from the peer.
  if (peer_reader_->TryTake(d_.peer_rx, arrival, version) && version != d_.last_peer_version) {
    d_.last_peer_version = version;
    // A new incarnation: what the link still holds of the old one is never released.
    if (d_.peer_rx.incarnation != d_.offered_incarnation) d_.link->Flush();
    d_.offered_incarnation = d_.peer_rx.incarnation;
    d_.link->Offer(d_.peer_rx, now);
  }
  if (d_.link->Release(now, d_.peer_msg)) {
    f.peer_fresh = true;
    d_.tdpa.OnPeerEnergy(d_.peer_msg.coupling_energy_in, d_.peer_msg.coupling_energy_out);
    ++stats_->fresh;
    stats_->age_at_use.Record(core::MonotonicNs() - d_.peer_msg.send_time_ns);
    ToToolState(d_.peer_msg, f.in.peer);
    EasePeer(now);
    f.in.peer_valid = true;
    if (d_.tdpa_started && d_.peer_msg.incarnation != d_.coupled_incarnation) d_.recouple = true;
    f.in.peer_incarnation = d_.peer_msg.incarnation;
    d_.out.peer_sequence = d_.peer_msg.sequence_number;
  } else if (d_.last_peer_version != 0) {
    ++stats_->stale;
  }
  WatchPeer(now, f.peer_fresh);
}

/// After this node's own stall the peer's position is eased in from where it was (EasePeer).
constexpr double kSelfStallEaseNs = 100e6;

void HapticLoop::DetectSelfStall(int64_t now) noexcept {
  // This node itself stood still longer than the peer timeout (SIGSTOP, a swapped-out or
  // descheduled process): whatever the peer did meanwhile arrives in one sample, and the
  // coupling force jumped with it (1.3 N in fault_bench spring_stall). The peer's position
  // is eased from where it was when this node stopped to where it is over kSelfStallEaseNs.
  if (d_.last_peer_watch_ns != 0 && now - d_.last_peer_watch_ns > setup_.peer_timeout_ns) {
    ++d_.self_stalls;
    if (d_.frame.in.peer_valid) {
      d_.ease_from_W = d_.frame.in.peer.p_W;
      d_.ease_start_ns = now;
    }
  }
}

void HapticLoop::EasePeer(int64_t now) noexcept {
  if (d_.ease_start_ns == 0) return;
  const double e = static_cast<double>(now - d_.ease_start_ns) / kSelfStallEaseNs;
  if (e >= 1.0) {
    d_.ease_start_ns = 0;
  } else {
    d_.frame.in.peer.p_W = d_.ease_from_W + e * (d_.frame.in.peer.p_W - d_.ease_from_W);
  }
}

void HapticLoop::TakeContact(int64_t now) noexcept {
  scenes::SceneInput& in = d_.frame.in;
  const core::ContactMsg& c = d_.contact_msg;
  int64_t arrival = 0;
  uint64_t version = 0;
  bool fresh = false;
  if (contact_reader_->TryTake(d_.contact_msg, arrival, version) &&
      version != d_.last_contact_version) {
    fresh = true;
    d_.last_contact_version = version;
    in.contact_valid = true;
    in.contact.in_contact = c.in_contact;
    in.contact.object_id = c.object_id;
    in.contact.entry_point_W = Get(c.entry_point);
    in.contact.normal_W = Get(c.normal);
    in.contact.axis_W = Get(c.axis);
    in.contact.depth_m = c.depth;
    in.contact.pose_sequence = c.pose_sequence;
    in.contact.pose_send_time_ns = c.pose_send_time_ns;
  }
  WatchContact(now, fresh);
}

void HapticLoop::Render(int64_t now) noexcept {
  TickFrame& f = d_.frame;
  f.out.events = scenes::kEventNone;
  RunScene();
  ApplyStrategy(now);  // after the scene, before the coupling's passivity port
  ApplyPassivity();
  ClampToLimits();
  d_.vr_control.Step(f.in.self, f.out, f.in.dt_s, f.x_d_W, f.v_d_W);  // thesis §2.2
  d_.passivity.Step(f.in, f.out);  // eq. 2.27 plus the scene's stored energy
  EmitSceneEvents(now);
}

void HapticLoop::RunScene() noexcept {
  TickFrame& f = d_.frame;
  // With the virtual coupling, an impedance scene touches the proxy, not the display (the
  // causality of the previous tick decides; in admittance rows the proxy follows the display):
  // the scene gets a copy of the input whose "self" is the proxy's state.
  const bool via_proxy = config_.virtual_coupling && d_.proxy_started &&
                         f.out.causality == scenes::Causality::kImpedance;
  if (config_.virtual_coupling && !d_.proxy_started) {
    d_.proxy.Follow(f.in.self);
    d_.proxy_started = true;
  }
  if (via_proxy) {
    d_.proxy_in = f.in;
    d_.proxy_in.self = d_.proxy.SceneState(f.in.self);
    scene_.Update(d_.proxy_in, f.out);
  } else {
    scene_.Update(f.in, f.out);
  }
  if (!config_.virtual_coupling) return;
  if (via_proxy && f.out.causality == scenes::Causality::kImpedance) {
    f.out.f_d_W = d_.proxy.Step(f.in.self, f.out.f_d_W, f.in.dt_s);
    f.out.stored_energy_J += d_.proxy.StoredEnergy(f.in.self.p_W);
  } else {
    d_.proxy.Follow(f.in.self);
  }
}

void HapticLoop::ApplyPassivity() noexcept {
  // Time-domain passivity control of the user–user coupling on this node's port.
  if (!peer_reader_) return;
  TickFrame& f = d_.frame;
  if (!d_.tdpa_started && f.in.peer_valid) {
    d_.tdpa.Reset(0.5 * f.out.stored_energy_J);  // this node's share of E_0
    d_.tdpa_started = true;
    d_.recouple = false;
    d_.coupled_incarnation = f.in.peer_incarnation;
  } else if (d_.recouple && f.peer_fresh) {
    // Re-coupling (the peer back, or a new incarnation): a fresh budget window from the
    // scene's stored energy now. The published counters stay monotonic; the peer's are
    // credited from this sample on, so neither side loses or double-counts a joule, and a
    // deficit carried from the old coupling cannot make the PC damp the returning hand.
    // E_0,i is the WHOLE energy this node's scene stores at its port, not half: the ramp-in
    // (peer_gain 0 → 1) builds that energy up at this port, and a hand that relaxes the
    // spring while the peer holds still takes all of it out here (with half, the PC would
    // cut the force halfway through: seen after a duplicate, 2.6 N in one tick).
    d_.tdpa.Rebase(f.out.stored_energy_J);
    d_.recouple = false;
    d_.coupled_incarnation = f.in.peer_incarnation;
    ++d_.recouplings;
  }
  if (f.in.peer_gain <= 0.0) {
    // Peer lost and the coupling faded out: no coupling force, no energy to passivate, and
    // no PC damping either (a carried deficit waits until the peer is back).
  } else if (f.out.causality == scenes::Causality::kAdmittance) {
    f.out.v_d_W = d_.tdpa.FilterVelocity(f.out.v_d_W, f.in.self.f_meas_W, f.in.dt_s);
  } else {
    const Eigen::Vector3d force = d_.tdpa.FilterForce(f.out.f_d_W, f.in.self.v_W, f.in.dt_s);
    f.out.f_peer_W += force - f.out.f_d_W;  // the PC's damping is part of the coupling
    f.out.f_d_W = force;
  }
}

void HapticLoop::EmitSceneEvents(int64_t now) noexcept {
  // In a session a scene's events belong to the running trial: between trials (withdrawing,
  // the time limit of the last trial's clock) they are no trial's events.
  const uint32_t events = d_.frame.out.events;
  if (events == scenes::kEventNone || (config_.session && !d_.frame.trial_running)) return;
  for (uint32_t bit = 1; bit != 0 && bit <= events; bit <<= 1) {
    if (events & bit) Emit(LoopEventKind::kSceneEvent, now, bit);
  }
}

void HapticLoop::Present() noexcept {
  // What the device does and what the screen and speaker present to the person at this
  // device (device::Presentation).
  TickFrame& f = d_.frame;
  device::DeviceCommand& cmd = f.cmd;
  const training::StrategyEffects& fx = f.fx;
  cmd.x_d_W = f.x_d_W;
  cmd.v_d_W = f.v_d_W;
  cmd.f_render_W = f.out.f_d_W + d_.felt_extra_W;
  cmd.lock_rotation = f.out.lock_rotation;
  cmd.shown.trial = f.trial;
  cmd.shown.trial_running = f.trial_running;
  cmd.shown.force_indicator = fx.visual ? static_cast<uint8_t>(f.out.force_indicator) : 0;
  cmd.shown.acoustic_cue = fx.acoustic ? static_cast<uint8_t>(f.out.cue) : 0;
  cmd.shown.verbal_cue = f.cue_heard;
  cmd.shown.verbal_cue_seq = f.cue_heard_seq;
  cmd.shown.avatar = fx.show_avatar && f.peer_alive;
  cmd.shown.avatar_p_W = f.in.peer.p_W;
  cmd.shown.peer_force_W = f.in.peer.f_meas_W;
  cmd.shown.peer_valid = f.peer_alive;
  cmd.shown.pause = fx.pause_model;
  cmd.shown.end_position_warning = f.out.end_position_warning;
  if ((f.out.events & scenes::kEventEndPoint) != 0) d_.end_point_reached = true;
  cmd.shown.end_point_reached = d_.end_point_reached;
  device_.Write(cmd);
}

void HapticLoop::RecordTick() noexcept {
  // Wait-free; a full ring drops the record and counts it (record_dropped).
  TickFrame& f = d_.frame;
  f.sequence = d_.out.sequence_number;
  f.passivity_J = d_.passivity.margin_J();
  f.strategy = d_.strategy.active();
  TickRecord r;
  FillRecord(f, r);  // the field table (loop_frame.cpp)
  if (!record_.TryPush(r)) ++stats_->records_dropped;
}

bool HapticLoop::EndTick(int64_t now) noexcept {
  ++d_.ticks;
  stats_->ticks = d_.ticks;
  stats_->tick_work.Record(core::MonotonicNs() - now);
  return setup_.max_ticks == 0 || d_.ticks < setup_.max_ticks;
}

void HapticLoop::ApplyControl(const LoopControl& c, int64_t now) noexcept {
  TickFrame& f = d_.frame;
  switch (c.kind) {
    case LoopControl::Kind::kStartTrial:
      f.trial = c.trial;
      f.trial_running = true;
      d_.trial_start_ns = now;
      f.in.t_s = 0.0;
      scene_.Reset();
      d_.strategy.Reset();
      d_.proxy.Follow(f.in.self);
      d_.strategy_in.self_origin_W = f.in.self.p_W;
      d_.strategy_in.peer_origin_W = f.in.peer.p_W;
      d_.paused_ticks = 0;
      d_.paused = false;
      d_.end_point_reached = false;
      ++d_.trials_started;
      Emit(LoopEventKind::kTrialStart, now, c.trial);
      break;
    case LoopControl::Kind::kStopTrial:
      f.trial_running = false;
      Emit(LoopEventKind::kTrialStop, now, d_.paused_ticks);
      break;
    case LoopControl::Kind::kSetStrategy:
      if (d_.strategy.Select(c.strategy, c.params)) {
        ++d_.strategy_switches;
        Emit(LoopEventKind::kStrategySwitch, now, static_cast<uint64_t>(c.strategy));
      }
      break;
    case LoopControl::Kind::kSetParams:
      d_.strategy.SetParams(c.params);
      break;
    case LoopControl::Kind::kCue:
      f.cue_heard = c.cue;
      ++f.cue_heard_seq;
      break;
  }
}

void HapticLoop::ClampToLimits() noexcept {
  // Nothing a peer or a command sends can exceed the device's limits.
  const scenes::DeviceLimits& lim = config_.scene_device;
  scenes::SceneOutput& out = d_.frame.out;
  bool clamped = false;
  if (const double f = out.f_d_W.norm(); !(f <= lim.max_force_N)) {
    out.f_d_W = std::isfinite(f) ? Eigen::Vector3d(out.f_d_W * (lim.max_force_N / f))
                                 : Eigen::Vector3d::Zero();
    clamped = true;
  }
  if (const double v = out.v_d_W.norm(); !(v <= lim.max_velocity_mps)) {
    out.v_d_W = std::isfinite(v) ? Eigen::Vector3d(out.v_d_W * (lim.max_velocity_mps / v))
                                 : Eigen::Vector3d::Zero();
    clamped = true;
  }
  if (clamped) ++d_.clamped_ticks;
}

void HapticLoop::ApplyStrategy(int64_t now) noexcept {
  // After the scene, before TDPA's port and the VR-independent control (docs/realtime-loop.md).
  TickFrame& f = d_.frame;
  training::StrategyEffects& fx = f.fx;
  scenes::SceneOutput& out = f.out;
  d_.strategy_in.cue_heard = f.cue_heard;
  d_.strategy_in.cue_heard_seq = f.cue_heard_seq;
  fx.cue_out = training::kCueNone;
  fx.pause_model = false;
  fx.show_avatar = false;
  fx.visual = true;
  fx.acoustic = true;
  fx.correction_W.setZero();
  fx.force_error_N = 0.0;
  fx.kp_estimate = 0.0;
  fx.gain_scale = 1.0;
  const Eigen::Vector3d v_scene = out.v_d_W;
  // In a session nothing trains between trials (the people withdraw and wait), and nothing
  // corrects a student whose task is over: after his end point (T_simstop) FVL's T_c went on
  // driving the paused model's force difference into his drill and pushed it through the bone
  // (overshoot 0.5 s after his end point, with his own force at 0.5 N), and the model stayed
  // paused.
  // The correction fades out over 100 ms (no force step on the hand), the model plays.
  const bool task_over = d_.strategy_in.role == training::Role::kStudent && d_.end_point_reached;
  if (!task_over) {
    d_.correction_fade = 1.0;
  } else if (d_.correction_fade > 0.0) {
    d_.correction_fade = std::max(0.0, d_.correction_fade - 10.0 / config_.rate_hz);
  }
  if ((!config_.session || f.trial_running) && d_.correction_fade > 0.0) {
    const Eigen::Vector3d f_scene = out.f_d_W;
    d_.strategy.Apply(d_.strategy_in, out, fx);
    if (task_over) {
      fx.correction_W *= d_.correction_fade;
      out.v_d_W = v_scene + d_.correction_fade * (out.v_d_W - v_scene);
      out.f_d_W = f_scene + d_.correction_fade * (out.f_d_W - f_scene);
      fx.pause_model = false;
    }
  }
  // What the hand feels (DeviceCommand::f_render_W): the rendered force, and for an admittance
  // task the strategy's velocity correction as the force that would have caused it.
  d_.felt_extra_W.setZero();
  if (out.causality == scenes::Causality::kAdmittance &&
      config_.scene_traits.task_admittance_mps_per_N > 0.0) {
    const Eigen::Vector3d& a = config_.scene_traits.task_axis_W;
    d_.felt_extra_W =
        ((out.v_d_W - v_scene).dot(a) / config_.scene_traits.task_admittance_mps_per_N) * a;
  }
  ReportPause(now);
}

void HapticLoop::ReportPause(int64_t now) noexcept {
  const training::StrategyEffects& fx = d_.frame.fx;
  if (fx.pause_model) ++d_.paused_ticks;
  // The student's node reports the trainer model's pause/play (the trial is the student's).
  if (d_.strategy_in.role == training::Role::kStudent && fx.pause_model != d_.paused) {
    if (fx.pause_model) {
      d_.pause_started_tick = d_.ticks;
      Emit(LoopEventKind::kModelPause, now, 0);
    } else {
      Emit(LoopEventKind::kModelPlay, now, d_.ticks - d_.pause_started_tick);
    }
  }
  d_.paused = fx.pause_model;
  if (fx.cue_out != training::kCueNone) Emit(LoopEventKind::kCueSent, now, fx.cue_out);
}

nlohmann::json HapticLoop::StatsJson() const {
  nlohmann::json j = stats_->ToJson();
  j["user"] = config_.user;
  j["peer"] = config_.peer;
  j["rate_hz"] = config_.rate_hz;
  j["payload_bytes"] = config_.payload_bytes;
  j["realtime"] = rt_summary_;
  j["record_dropped"] = stats_->records_dropped;
  j["events_dropped"] = stats_->events_dropped;
  j["incarnation"] = setup_.incarnation;
  j["peer_losses"] = d_.peer_losses;
  j["self_stalls"] = d_.self_stalls;  // ticks after this node itself stood still > peer timeout
  j["peer_restarts"] = d_.tracker.restarts();
  j["peer_duplicates"] = d_.tracker.duplicates_detected();
  j["name_clashes"] = d_.name_clashes.load();
  j["contact_losses"] = d_.contact_losses;
  j["publish"] = state_async_ ? "thread" : "inline";
  if (config_.virtual_coupling) {
    j["virtual_coupling"] = {{"k_Npm", config_.coupled_proxy.coupling.k_Npm},
                             {"b_Nspm", config_.coupled_proxy.coupling.b_Nspm},
                             {"proxy_mass_kg", config_.coupled_proxy.proxy_mass_kg}};
  }
  if (state_writer_) j["publish_writer"] = state_writer_->RealtimeNote();
  if (peer_reader_) {
    j["tdpa"] = {{"enable", config_.tdpa.enable},
                 {"rebases", d_.recouplings},
                 {"peer_counter_restarts", d_.tdpa.peer_counter_restarts()},
                 {"energy_in_J", d_.tdpa.energy_in_J()},
                 {"energy_out_J", d_.tdpa.energy_out_J()},
                 {"observed_J", d_.tdpa.observed_J()},
                 {"dissipated_J", d_.tdpa.dissipated_J()}};
    j["link"] = {{"delay_ms", config_.link.delay_ms},  {"jitter_ms", config_.link.jitter_ms},
                 {"loss", config_.link.loss},          {"offered", d_.link->offered()},
                 {"dropped", d_.link->dropped()},      {"superseded", d_.link->superseded()},
                 {"overflowed", d_.link->overflowed()}};
  }
  if (state_async_) j["publish_coalesced"] = state_async_->coalesced();
  // State writes the vendor refused (best effort: the next tick's sample replaces one).
  j["state_write_failures"] =
      stats_->state_write_failures + (state_async_ ? state_async_->failed() : uint64_t{0});
  j["presence_write_failures"] = stats_->presence_write_failures.load();
  j["training"] = {
      {"strategy", d_.strategy.active_name()},        {"strategy_switches", d_.strategy_switches},
      {"trials_started", d_.trials_started},          {"trial", d_.frame.trial},
      {"d_.paused_tickslast_trial", d_.paused_ticks}, {"limit_clamped_ticks", d_.clamped_ticks},
      {"control_dropped", control_.dropped()}};
  return j;
}

}  // namespace hvt::haptics
