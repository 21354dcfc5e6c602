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

void Put(core::Vec3& dst, const Eigen::Vector3d& v) noexcept { dst = {v.x(), v.y(), v.z()}; }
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

HapticLoop::HapticLoop(const HapticLoopConfig& config, transport::Participant& participant,
                       device::Device& device, scenes::Scene& scene)
    : config_(config),
      device_(device),
      scene_(scene),
      user_id_(core::UserId(config.user)),
      peer_id_(config.peer.empty() ? 0 : core::UserId(config.peer)),
      period_ns_(static_cast<int64_t>(std::llround(1e9 / config.rate_hz))),
      max_ticks_(config.duration_s > 0
                     ? static_cast<uint64_t>(std::llround(config.duration_s * config.rate_hz))
                     : 0),
      stats_(std::make_unique<LoopStats>()),
      record_(1u << 16),
      events_(256),
      control_(64),
      incarnation_(config.incarnation != 0 ? config.incarnation : RandomIncarnation()),
      vr_control_(config.vr_control, config.scene_device),
      proxy_(config.coupled_proxy),
      strategy_(config.strategy, config.strategy_params) {
  if (config.user.empty() || config.user.size() >= core::kNameLength) {
    throw core::InputError("--user must have 1 to 15 characters, got '" + config.user + "'");
  }
  if (config.peer.size() >= core::kNameLength) {
    throw core::InputError("--peer must have at most 15 characters, got '" + config.peer + "'");
  }
  if (!config.peer.empty() && config.peer == config.user) {
    throw core::InputError("--peer must name another user than --user ('" + config.user + "')");
  }
  if (!(config.rate_hz >= 10.0 && config.rate_hz <= 10000.0)) {
    throw core::InputError("--rate must be in [10, 10000] Hz");
  }
  auto in_range = [](double v, double lo, double hi, const char* flag, const char* unit) {
    if (!(v >= lo && v <= hi)) {  // also refuses NaN
      throw core::InputError(std::string(flag) + " must be in [" + core::FormatNumber(lo) + ", " +
                             core::FormatNumber(hi) + "] " + unit + ", got " +
                             core::FormatNumber(v));
    }
  };
  in_range(config.peer_timeout_ms, 1.0, 1000.0, "--peer-timeout", "ms");
  in_range(config.peer_ramp_down_ms, 1.0, 50.0, "--peer-ramp-down", "ms");
  in_range(config.peer_ramp_up_ms, 1.0, 5000.0, "--peer-ramp-up", "ms");
  in_range(config.contact_timeout_ms, 1.0, 10000.0, "--contact-timeout", "ms");
  in_range(config.contact_ramp_down_ms, 1.0, 1000.0, "contact ramp down", "ms");
  in_range(config.contact_ramp_up_ms, 1.0, 5000.0, "contact ramp up", "ms");
  in_range(config.absent_warning_s, 0.1, 3600.0, "absent warning", "s");
  if (config.presence_period_ms != 0.0) {
    in_range(config.presence_period_ms, 5.0, 1000.0, "presence period", "ms");
  }
  in_range(config.twin_hold_ms, 2.0 * config.presence_period_ms, 60000.0, "twin hold", "ms");
  const double period_ms = 1e3 / config.rate_hz;
  if (config.peer_timeout_ms < 2.0 * period_ms || config.contact_timeout_ms < 2.0 * period_ms) {
    throw core::InputError(
        "--peer-timeout and --contact-timeout must be at least two loop "
        "periods (" +
        core::FormatNumber(2.0 * period_ms) + " ms at --rate " +
        core::FormatNumber(config.rate_hz) + ")");
  }
  peer_timeout_ns_ = static_cast<int64_t>(config.peer_timeout_ms * 1e6);
  contact_timeout_ns_ = static_cast<int64_t>(config.contact_timeout_ms * 1e6);
  absent_warning_ns_ = static_cast<int64_t>(config.absent_warning_s * 1e9);
  twin_hold_ns_ = static_cast<int64_t>(config.twin_hold_ms * 1e6);
  // Ramps are in loop time (per elapsed ns, not per tick), so a late tick never stretches them.
  peer_up_per_ns_ = 1e-6 / config.peer_ramp_up_ms;
  peer_down_per_ns_ = 1e-6 / config.peer_ramp_down_ms;
  contact_up_per_ns_ = 1e-6 / config.contact_ramp_up_ms;
  contact_down_per_ns_ = 1e-6 / config.contact_ramp_down_ms;
  in_.peer_gain = 0.0;
  in_.contact_gain = 0.0;
  in_.contact_fresh = false;
  {
    transport::LinkShaperConfig link = config.link;
    link.sample_rate_hz = config.rate_hz;
    link_ = std::make_unique<transport::LinkShaper<core::HapticStateMsg>>(link);  // validates
  }
  tdpa_ = coupling::CouplingTdpa(config.tdpa);  // validates
  out_.user_id = user_id_;
  out_.user_name = core::MakeName(config.user);
  out_.role = config.role;
  out_.padding_bytes = config.payload_bytes;
  out_.incarnation = incarnation_;
  out_.vendor = transport::WireVendor(participant.vendor());
  in_.dt_s = 1.0 / config.rate_hz;
  if (config.peer.empty() && MakeStrategyNeedsPeer(config.strategy)) {
    throw core::InputError("--strategy " + config.strategy +
                           " is a multi-user strategy and needs --peer (the trainer is user 2)");
  }
  strategy_in_.role =
      config.role == core::WireRole::kStudent ? training::Role::kStudent : training::Role::kTrainer;
  strategy_in_.model_trainer = config.model_trainer;
  strategy_in_.scene = &in_;
  strategy_in_.task_axis_W = config.scene_traits.task_axis_W;
  strategy_in_.observe_axis_W = config.observe_axis_W;
  strategy_in_.band_min_N = config.scene_traits.band_min_N;
  strategy_in_.band_max_N = config.scene_traits.band_max_N;
  cmd_.shown.band_min_N = config.scene_traits.band_min_N;
  cmd_.shown.band_max_N = config.scene_traits.band_max_N;
  cmd_.shown.task_axis_W = config.scene_traits.task_axis_W;
  cmd_.shown.session = config.session;
  config.scene_traits.task_axis_W.cwiseAbs().maxCoeff(&task_axis_index_);

  // Own state in this user's partition, the peer's read from the peer's: no process matches its
  // own writer (topics.hpp). The writer registers this user's instance and, where the vendor
  // has one, prepares its real-time path (README "The 1 kHz thread").
  transport::EndpointOptions own;
  own.partitions = {transport::StatePartition(config.user)};
  own.realtime_key_sample = &out_;
  auto writer = std::make_unique<transport::Writer<core::HapticStateMsg>>(
      participant, transport::kHapticStateTopic, own);
  using Publish = HapticLoopConfig::Publish;
  if (config.publish == Publish::kInline ||
      (config.publish == Publish::kAuto && writer->RealtimeSafe())) {
    state_writer_ = std::move(writer);
  } else {
    if (config.publish == Publish::kAuto && participant.vendor() != transport::Vendor::kInProcess) {
      std::fprintf(stderr, "%s: %s; publishing through a hand-off thread\n", config.user.c_str(),
                   writer->RealtimeNote().c_str());
    }
    state_async_ =
        std::make_unique<transport::AsyncWriter<core::HapticStateMsg>>(std::move(*writer));
  }
  if (peer_id_ != 0) {
    transport::EndpointOptions peer;
    peer.partitions = {transport::StatePartition(config.peer)};
    peer_reader_ = std::make_unique<transport::LatestReader<core::HapticStateMsg>>(
        participant, transport::kHapticStateTopic,
        [this](const core::HapticStateMsg& m, int64_t arrival_ns) {
          if (m.user_id == user_id_) {
            // Our own samples come back on some vendors; another incarnation is a second node
            // started under this node's name.
            if (m.incarnation != incarnation_) {
              name_clashes_.fetch_add(1, std::memory_order_relaxed);
            }
            return false;
          }
          if (m.user_id != peer_id_) return false;  // third users
          OnPeerSample(m, arrival_ns);
          const Rejection r = tracker_.Check(m, device_.limits(), arrival_ns);
          stats_->lost.store(tracker_.lost(), std::memory_order_relaxed);
          if (r != Rejection::kAccepted) {
            stats_->rejected[static_cast<std::size_t>(r)].fetch_add(1, std::memory_order_relaxed);
            return false;
          }
          return true;
        },
        peer);
  }
  if (config.presence_period_ms > 0.0) {
    transport::EndpointOptions presence;
    presence.partitions = {transport::PresencePartition(config.user)};
    presence_writer_ = std::make_unique<transport::Writer<core::HapticStateMsg>>(
        participant, transport::kHapticStateTopic, presence);
    presence_reader_ = std::make_unique<transport::LatestReader<core::HapticStateMsg>>(
        participant, transport::kHapticStateTopic,
        [this](const core::HapticStateMsg& m, int64_t) {
          if (m.user_id == user_id_ && m.incarnation != incarnation_) {
            name_clashes_.fetch_add(1, std::memory_order_relaxed);
          }
          return false;  // only counted: the loop reads name_clashes_
        },
        presence);
  }
  contact_reader_ = std::make_unique<transport::LatestReader<core::ContactMsg>>(
      participant, transport::kContactTopic, [this](const core::ContactMsg& c, int64_t arrival_ns) {
        if (c.user_id != user_id_) return false;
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

void HapticLoop::OnPeerSample(const core::HapticStateMsg& m, int64_t arrival_ns) noexcept {
  stats_->received.fetch_add(1, std::memory_order_relaxed);
  stats_->oneway.Record(arrival_ns - m.send_time_ns);
}

double HapticLoop::Ramp(double gain, bool up, double up_rate, double down_rate,
                        int64_t elapsed_ns) noexcept {
  const double dt = static_cast<double>(std::max<int64_t>(elapsed_ns, 0));
  return up ? std::min(1.0, gain + up_rate * dt) : std::max(0.0, gain - down_rate * dt);
}

void HapticLoop::Emit(LoopEventKind kind, int64_t now, uint64_t detail) noexcept {
  LoopEvent e;
  e.kind = kind;
  e.t_ns = now;
  e.t_s = in_.t_s;
  e.trial = trial_;
  e.detail = detail;
  Put(e.position, in_.self.p_W);
  e.force_N = in_.self.f_meas_W.norm();
  e.sequence = out_.sequence_number;
  events_.TryPush(e);  // a full ring drops and counts (never blocks the loop)
}

void HapticLoop::WatchPeer(int64_t now, bool fresh) noexcept {
  if (fresh) last_peer_fresh_ns_ = now;
  if (fresh && first_peer_ns_ == 0) first_peer_ns_ = now;
  // Lost at the first tick that finds no fresh sample within the last peer_timeout (the tick
  // one period earlier still had one within reach): detection ≤ peer_timeout.
  const bool alive =
      last_peer_fresh_ns_ != 0 && now - last_peer_fresh_ns_ <= peer_timeout_ns_ - period_ns_;
  if (alive != peer_alive_) {
    if (alive) {
      Emit(LoopEventKind::kPeerBack, now, peer_losses_);  // 0: the first appearance
      // A return (after a loss, a stall or the end of a duplicate) is a new coupling: the
      // passivity budget starts a fresh window this tick (Tick, step 5).
      if (peer_losses_ > 0) recouple_ = true;
    } else {
      ++peer_losses_;
      Emit(LoopEventKind::kPeerLost, now, peer_losses_);
      link_->Flush();  // nothing held from before the loss is released after it
    }
    peer_alive_ = alive;
  }
  if (!warned_no_peer_ && last_peer_fresh_ns_ == 0 && now - start_ns_ >= absent_warning_ns_) {
    warned_no_peer_ = true;
    Emit(LoopEventKind::kPeerNeverSeen, now, stats_->received.load(std::memory_order_relaxed));
  }
  if (const uint64_t n = tracker_.restarts(); n != seen_restarts_) {
    seen_restarts_ = n;
    Emit(LoopEventKind::kPeerRestarted, now, tracker_.current());
  }
  if (const uint64_t n = tracker_.duplicates_detected(); n != seen_duplicates_) {
    seen_duplicates_ = n;
    Emit(LoopEventKind::kPeerDuplicate, now, n);
  }
  // Twin watch: while another node is heard under this name, no coupling (ramped out like a
  // lost peer); reported once per episode.
  if (const uint64_t n = name_clashes_.load(std::memory_order_relaxed); n != seen_clashes_) {
    seen_clashes_ = n;
    last_twin_ns_ = now;
    if (!twin_) Emit(LoopEventKind::kNameClash, now, n);
    twin_ = true;
  } else if (twin_ && now - last_twin_ns_ > twin_hold_ns_) {
    twin_ = false;
  }
  // The ramps run on loop time: after this node itself stood still (a 200 ms SIGSTOP) the
  // first tick finds the peer stale, and ramping by the whole gap cut the coupling force in
  // one tick (6.7 N in fault_bench spring_stall); at most two periods per tick, the fade-out
  // takes its 30 ms of ticks from where the hand is.
  const int64_t watch_dt =
      last_peer_watch_ns_ == 0 ? 0 : std::min<int64_t>(now - last_peer_watch_ns_, 2 * period_ns_);
  peer_gain_ = Ramp(peer_gain_, alive && !twin_, peer_up_per_ns_, peer_down_per_ns_, watch_dt);
  last_peer_watch_ns_ = now;
  in_.peer_gain = peer_gain_;
}

void HapticLoop::WatchContact(int64_t now, bool fresh) noexcept {
  if (fresh) last_contact_fresh_ns_ = now;
  if (fresh && first_contact_ns_ == 0) first_contact_ns_ = now;
  const bool alive = last_contact_fresh_ns_ != 0 &&
                     now - last_contact_fresh_ns_ <= contact_timeout_ns_ - period_ns_;
  if (alive != contact_alive_) {
    if (alive) {
      Emit(LoopEventKind::kContactBack, now, contact_losses_);
    } else {
      ++contact_losses_;
      Emit(LoopEventKind::kContactLost, now, contact_losses_);
    }
    contact_alive_ = alive;
  }
  if (config_.expects_contact && !warned_no_contact_ && last_contact_fresh_ns_ == 0 &&
      now - start_ns_ >= absent_warning_ns_) {
    warned_no_contact_ = true;
    Emit(LoopEventKind::kContactNeverSeen, now, 0);
  }
  contact_gain_ = Ramp(contact_gain_, alive, contact_up_per_ns_, contact_down_per_ns_,
                       last_contact_watch_ns_ == 0 ? 0 : now - last_contact_watch_ns_);
  last_contact_watch_ns_ = now;
  in_.contact_fresh = alive;
  in_.contact_gain = contact_gain_;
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
  // Not the loop thread: a plain write every presence period until the loop stops.
  core::HapticStateMsg m{};
  m.user_id = user_id_;
  m.user_name = core::MakeName(config_.user);
  m.role = config_.role;
  m.incarnation = incarnation_;
  const auto period = std::chrono::microseconds(
      static_cast<int64_t>(std::llround(config_.presence_period_ms * 1000.0)));
  std::unique_lock<std::mutex> lock(presence_mu_);
  while (!stop_.load(std::memory_order_relaxed)) {
    ++m.sequence_number;
    m.send_time_ns = core::MonotonicNs();
    presence_writer_->Write(m);
    presence_cv_.wait_for(lock, period, [this] { return stop_.load(); });
  }
}

void HapticLoop::StartPublisher() {
  if (state_async_ && !publisher_started_) {
    publisher_started_ = true;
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
  rt::PeriodicTimer timer(period_ns_);
  start_ns_ = core::MonotonicNs();
  timer.Start();
  while (!stop_.load(std::memory_order_relaxed)) {
    const int64_t now = timer.WaitNext();
    if (!Tick(now)) break;
  }
  if (armed_) {
    rt::AllocCounter::DisarmThisThread();
    const uint64_t all = rt::AllocCounter::ArmedAllocations() - alloc_at_arm_;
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
  if (events != match_events_seen_) {
    match_events_seen_ = events;
    match_window_end_tick_ = ticks_ + kMatchWindowTicks;
    if (!last_write_excused_ && last_write_allocations_ > 0) {
      s.match_allocations += last_write_allocations_;
    }
  }
  last_write_allocations_ = n;
  last_write_excused_ = ticks_ < match_window_end_tick_;
  if (last_write_excused_) s.match_allocations += n;
}

bool HapticLoop::Tick(int64_t now) noexcept {
  LoopStats& s = *stats_;
  // The allocation guard is armed after the warm-up ticks and once the remote participants
  // this loop depends on have been heard from for kArmSettleTicks (Cyclone allocates in the
  // first write after each new match, README "The 1 kHz thread"): the peer if there is one,
  // vr_server if the scene needs Contacts. One that never appears arms it 10 s later anyway.
  if (!armed_ && ticks_ >= static_cast<uint64_t>(config_.warmup_ticks)) {
    constexpr uint64_t kArmSettleTicks = 200, kArmLatestTicks = 10000;
    const int64_t settle_ns = static_cast<int64_t>(kArmSettleTicks) * period_ns_;
    auto heard = [&](bool expected, int64_t first_ns) {
      return !expected || (first_ns != 0 && now - first_ns >= settle_ns);
    };
    if ((heard(peer_reader_ != nullptr, first_peer_ns_) &&
         heard(config_.expects_contact, first_contact_ns_)) ||
        ticks_ >= static_cast<uint64_t>(config_.warmup_ticks) + kArmLatestTicks) {
      alloc_at_arm_ = rt::AllocCounter::ArmedAllocations();
      if (state_writer_) match_events_seen_ = state_writer_->MatchEvents();
      rt::AllocCounter::ArmThisThread();
      armed_ = true;
    }
  }
  if (prev_tick_ns_ != 0) {
    const int64_t period = now - prev_tick_ns_;
    s.period.Record(period);
    s.jitter.Record(period > period_ns_ ? period - period_ns_ : period_ns_ - period);
    if (period > 2 * period_ns_) ++s.missed_deadlines;
  }
  prev_tick_ns_ = now;
  if (start_ns_ == 0) start_ns_ = now;

  // 1. Read the device; apply the commands validated by TrainingControl.
  device_.Read(in_.self);
  if (trial_start_ns_ == 0) trial_start_ns_ = start_ns_;
  for (int i = 0; i < 4 && control_.TryPop(control_msg_); ++i) ApplyControl(control_msg_, now);
  in_.t_s = static_cast<double>(now - trial_start_ns_) * 1e-9;

  // 2. Publish this user's state (best effort, synchronous, never blocks).
  ++out_.sequence_number;
  Put(out_.position, in_.self.p_W);
  out_.orientation = {in_.self.q_WT.w(), in_.self.q_WT.x(), in_.self.q_WT.y(), in_.self.q_WT.z()};
  Put(out_.linear_velocity, in_.self.v_W);
  Put(out_.angular_velocity, in_.self.w_W);
  Put(out_.measured_force, in_.self.f_meas_W);
  Put(out_.measured_torque, in_.self.tau_meas_W);
  Put(out_.commanded_force, scene_out_.f_d_W);
  out_.device_mode = scene_out_.causality == scenes::Causality::kAdmittance
                         ? core::WireDeviceMode::kAdmittance
                         : core::WireDeviceMode::kImpedance;
  out_.passivity_energy = passivity_.margin_J();
  out_.scene_state = scene_out_.state;
  out_.progress = scene_out_.progress_m;
  out_.indicator_force = scene_out_.indicator_force_N;
  out_.indicator_velocity = scene_out_.indicator_velocity_mps;
  out_.indicator_acceleration = scene_out_.indicator_acceleration_mps2;
  out_.force_indicator = static_cast<uint8_t>(scene_out_.force_indicator);
  out_.acoustic_cue = static_cast<uint8_t>(scene_out_.cue);
  out_.end_position_warning = scene_out_.end_position_warning;
  out_.scene_events = scene_out_.events;  // the previous tick's (the scene runs after publishing)
  Put(out_.deflection, scene_out_.deflection_W);
  out_.coupling_energy_in = tdpa_.energy_in_J();
  out_.coupling_energy_out = tdpa_.energy_out_J();
  out_.strategy = static_cast<uint8_t>(strategy_.active());
  out_.send_time_ns = core::MonotonicNs();
  if (state_async_) {
    state_async_->Post(out_);
  } else {
    const uint64_t before = armed_ ? rt::AllocCounter::ArmedAllocations() : 0;
    state_writer_->Write(out_);
    if (armed_) CountWriteAllocations(rt::AllocCounter::ArmedAllocations() - before);
  }

  // 3. Take the peer's latest state straight from DDS.
  bool fresh = false;
  if (peer_reader_) {
    // This node itself stood still longer than the peer timeout (SIGSTOP, a swapped-out or
    // descheduled process): whatever the peer did meanwhile arrives in one sample, and the
    // coupling force jumped with it (1.3 N in fault_bench spring_stall). The peer's position
    // is eased from where it was when this node stopped to where it is over kSelfStallEaseNs.
    if (last_peer_watch_ns_ != 0 && now - last_peer_watch_ns_ > peer_timeout_ns_) {
      ++self_stalls_;
      if (in_.peer_valid) {
        ease_from_W_ = in_.peer.p_W;
        ease_start_ns_ = now;
      }
    }
    int64_t arrival = 0;
    uint64_t version = 0;
    // A new sample goes into the link shaper (identity by default); the scene gets what the
    // shaper releases, so delay, jitter and loss act on everything derived from the peer.
    if (peer_reader_->TryTake(peer_rx_, arrival, version) && version != last_peer_version_) {
      last_peer_version_ = version;
      // A new incarnation: what the link still holds of the old one is never released.
      if (peer_rx_.incarnation != offered_incarnation_) link_->Flush();
      offered_incarnation_ = peer_rx_.incarnation;
      link_->Offer(peer_rx_, now);
    }
    if (link_->Release(now, peer_msg_)) {
      fresh = true;
      tdpa_.OnPeerEnergy(peer_msg_.coupling_energy_in, peer_msg_.coupling_energy_out);
      ++s.fresh;
      s.age_at_use.Record(core::MonotonicNs() - peer_msg_.send_time_ns);
      ToToolState(peer_msg_, in_.peer);
      if (ease_start_ns_ != 0) {
        const double e = static_cast<double>(now - ease_start_ns_) / kSelfStallEaseNs;
        if (e >= 1.0) {
          ease_start_ns_ = 0;
        } else {
          in_.peer.p_W = ease_from_W_ + e * (in_.peer.p_W - ease_from_W_);
        }
      }
      in_.peer_valid = true;
      if (tdpa_started_ && peer_msg_.incarnation != coupled_incarnation_) recouple_ = true;
      in_.peer_incarnation = peer_msg_.incarnation;
      out_.peer_sequence = peer_msg_.sequence_number;
    } else if (last_peer_version_ != 0) {
      ++s.stale;
    }
    WatchPeer(now, fresh);
  }

  // 4. Latest contact from vr_server.
  {
    int64_t arrival = 0;
    uint64_t version = 0;
    bool contact_fresh = false;
    if (contact_reader_->TryTake(contact_msg_, arrival, version) &&
        version != last_contact_version_) {
      contact_fresh = true;
      last_contact_version_ = version;
      in_.contact_valid = true;
      in_.contact.in_contact = contact_msg_.in_contact;
      in_.contact.object_id = contact_msg_.object_id;
      in_.contact.entry_point_W = Get(contact_msg_.entry_point);
      in_.contact.normal_W = Get(contact_msg_.normal);
      in_.contact.axis_W = Get(contact_msg_.axis);
      in_.contact.depth_m = contact_msg_.depth;
      in_.contact.pose_sequence = contact_msg_.pose_sequence;
      in_.contact.pose_send_time_ns = contact_msg_.pose_send_time_ns;
    }
    WatchContact(now, contact_fresh);
  }

  // 5. Scene, then VR-independent control (SPEC §3): the inner loop always gets x_d.
  scene_out_.events = scenes::kEventNone;
  // With the virtual coupling, an impedance scene touches the proxy, not the display (the
  // causality of the previous tick decides; in admittance rows the proxy follows the display).
  const bool via_proxy = config_.virtual_coupling && proxy_started_ &&
                         scene_out_.causality == scenes::Causality::kImpedance;
  if (config_.virtual_coupling && !proxy_started_) {
    proxy_.Follow(in_.self);
    proxy_started_ = true;
  }
  if (via_proxy) {
    device_state_ = in_.self;
    in_.self = proxy_.SceneState(device_state_);
  }
  scene_.Update(in_, scene_out_);
  if (via_proxy) in_.self = device_state_;
  if (config_.virtual_coupling) {
    if (via_proxy && scene_out_.causality == scenes::Causality::kImpedance) {
      scene_out_.f_d_W = proxy_.Step(in_.self, scene_out_.f_d_W, in_.dt_s);
      scene_out_.stored_energy_J += proxy_.StoredEnergy(in_.self.p_W);
    } else {
      proxy_.Follow(in_.self);
    }
  }
  ApplyStrategy(now);  // after the scene, before the coupling's passivity port (DESIGN.md)
  if (peer_reader_) {
    // Time-domain passivity control of the user–user coupling on this node's port.
    if (!tdpa_started_ && in_.peer_valid) {
      tdpa_.Reset(0.5 * scene_out_.stored_energy_J);  // this node's share of E_0
      tdpa_started_ = true;
      recouple_ = false;
      coupled_incarnation_ = in_.peer_incarnation;
    } else if (recouple_ && fresh) {
      // Re-coupling (the peer back, or a new incarnation): a fresh budget window from the
      // scene's stored energy now. The published counters stay monotonic; the peer's are
      // credited from this sample on, so neither side loses or double-counts a joule, and a
      // deficit carried from the old coupling cannot make the PC damp the returning hand.
      // E_0,i is the WHOLE energy this node's scene stores at its port, not half: the ramp-in
      // (peer_gain 0 → 1) builds that energy up at this port, and a hand that relaxes the
      // spring while the peer holds still takes all of it out here (with half, the PC would
      // cut the force halfway through: seen after a duplicate, 2.6 N in one tick).
      tdpa_.Rebase(scene_out_.stored_energy_J);
      recouple_ = false;
      coupled_incarnation_ = in_.peer_incarnation;
      ++recouplings_;
    }
    if (in_.peer_gain <= 0.0) {
      // Peer lost and the coupling faded out: no coupling force, no energy to passivate, and
      // no PC damping either (a carried deficit waits until the peer is back).
    } else if (scene_out_.causality == scenes::Causality::kAdmittance) {
      scene_out_.v_d_W = tdpa_.FilterVelocity(scene_out_.v_d_W, in_.self.f_meas_W, in_.dt_s);
    } else {
      const Eigen::Vector3d f = tdpa_.FilterForce(scene_out_.f_d_W, in_.self.v_W, in_.dt_s);
      scene_out_.f_peer_W += f - scene_out_.f_d_W;  // the PC's damping is part of the coupling
      scene_out_.f_d_W = f;
    }
  }
  ClampToLimits();
  vr_control_.Step(in_.self, scene_out_, in_.dt_s, x_d_, v_d_);
  passivity_.Step(in_, scene_out_);  // eq. 2.27 plus the scene's stored energy
  // In a session a scene's events belong to the running trial: between trials (withdrawing,
  // the time limit of the last trial's clock) they are no trial's events.
  if (scene_out_.events != scenes::kEventNone && (!config_.session || trial_running_)) {
    for (uint32_t bit = 1; bit != 0 && bit <= scene_out_.events; bit <<= 1) {
      if (scene_out_.events & bit) Emit(LoopEventKind::kSceneEvent, now, bit);
    }
  }
  cmd_.x_d_W = x_d_;
  cmd_.v_d_W = v_d_;
  cmd_.f_render_W = scene_out_.f_d_W + felt_extra_W_;
  cmd_.lock_rotation = scene_out_.lock_rotation;
  // What the screen and speaker present to the person at this device (device::Presentation).
  cmd_.shown.trial = trial_;
  cmd_.shown.trial_running = trial_running_;
  cmd_.shown.force_indicator = fx_.visual ? static_cast<uint8_t>(scene_out_.force_indicator) : 0;
  cmd_.shown.acoustic_cue = fx_.acoustic ? static_cast<uint8_t>(scene_out_.cue) : 0;
  cmd_.shown.verbal_cue = cue_heard_;
  cmd_.shown.verbal_cue_seq = cue_heard_seq_;
  cmd_.shown.avatar = fx_.show_avatar && peer_alive_;
  cmd_.shown.avatar_p_W = in_.peer.p_W;
  cmd_.shown.peer_force_W = in_.peer.f_meas_W;
  cmd_.shown.peer_valid = peer_alive_;
  cmd_.shown.pause = fx_.pause_model;
  cmd_.shown.end_position_warning = scene_out_.end_position_warning;
  if ((scene_out_.events & scenes::kEventEndPoint) != 0) end_point_reached_ = true;
  cmd_.shown.end_point_reached = end_point_reached_;
  device_.Write(cmd_);

  // 6. Trial record for the recorder thread (wait-free; a full ring drops and counts).
  TickRecord r;
  r.t_ns = now;
  r.sequence = out_.sequence_number;
  Put(r.p, in_.self.p_W);
  Put(r.v, in_.self.v_W);
  Put(r.f_meas, in_.self.f_meas_W);
  Put(r.f_d, scene_out_.f_d_W);
  Put(r.v_d, v_d_);
  Put(r.peer_p, in_.peer.p_W);
  Put(r.peer_f, in_.peer.f_meas_W);
  r.scene_state = scene_out_.state;
  r.events = scene_out_.events;
  r.causality = static_cast<uint8_t>(scene_out_.causality);
  r.peer_fresh = fresh ? 1 : 0;
  r.contact_depth = in_.contact.depth_m;
  r.in_contact = in_.contact.in_contact ? 1 : 0;
  r.cue = static_cast<uint8_t>(scene_out_.cue);
  r.passivity_J = passivity_.margin_J();
  r.peer_valid = peer_alive_ ? 1 : 0;
  r.peer_gain = peer_gain_;
  Put(r.f_peer, scene_out_.f_peer_W);
  r.contact_fresh = contact_alive_ ? 1 : 0;
  r.t_trial_s = in_.t_s;
  r.trial = trial_;
  r.trial_running = trial_running_ ? 1 : 0;
  r.strategy = static_cast<uint8_t>(strategy_.active());
  r.paused = fx_.pause_model ? 1 : 0;
  r.cue_heard = static_cast<uint8_t>(cue_heard_);
  r.cue_sent = static_cast<uint8_t>(fx_.cue_out);
  Put(r.correction, fx_.correction_W);
  r.force_error_N = fx_.force_error_N;
  r.progress = scene_out_.progress_m;
  r.task_axis = static_cast<uint8_t>(task_axis_index_);
  r.kp_estimate = fx_.kp_estimate;
  r.gain_scale = fx_.gain_scale;
  Put(r.f_render, cmd_.f_render_W);
  record_.TryPush(r);

  ++ticks_;
  s.ticks = ticks_;
  s.tick_work.Record(core::MonotonicNs() - now);
  return max_ticks_ == 0 || ticks_ < max_ticks_;
}

void HapticLoop::ApplyControl(const LoopControl& c, int64_t now) noexcept {
  switch (c.kind) {
    case LoopControl::Kind::kStartTrial:
      trial_ = c.trial;
      trial_running_ = true;
      trial_start_ns_ = now;
      in_.t_s = 0.0;
      scene_.Reset();
      strategy_.Reset();
      proxy_.Follow(in_.self);
      strategy_in_.self_origin_W = in_.self.p_W;
      strategy_in_.peer_origin_W = in_.peer.p_W;
      paused_ticks_ = 0;
      paused_ = false;
      end_point_reached_ = false;
      ++trials_started_;
      Emit(LoopEventKind::kTrialStart, now, c.trial);
      break;
    case LoopControl::Kind::kStopTrial:
      trial_running_ = false;
      Emit(LoopEventKind::kTrialStop, now, paused_ticks_);
      break;
    case LoopControl::Kind::kSetStrategy:
      if (strategy_.Select(c.strategy, c.params)) {
        ++strategy_switches_;
        Emit(LoopEventKind::kStrategySwitch, now, static_cast<uint64_t>(c.strategy));
      }
      break;
    case LoopControl::Kind::kSetParams:
      strategy_.SetParams(c.params);
      break;
    case LoopControl::Kind::kCue:
      cue_heard_ = c.cue;
      ++cue_heard_seq_;
      break;
  }
}

void HapticLoop::ClampToLimits() noexcept {
  // Nothing a peer or a command sends can exceed the device's limits.
  const scenes::DeviceLimits& lim = config_.scene_device;
  bool clamped = false;
  if (const double f = scene_out_.f_d_W.norm(); !(f <= lim.max_force_N)) {
    scene_out_.f_d_W = std::isfinite(f) ? Eigen::Vector3d(scene_out_.f_d_W * (lim.max_force_N / f))
                                        : Eigen::Vector3d::Zero();
    clamped = true;
  }
  if (const double v = scene_out_.v_d_W.norm(); !(v <= lim.max_velocity_mps)) {
    scene_out_.v_d_W = std::isfinite(v)
                           ? Eigen::Vector3d(scene_out_.v_d_W * (lim.max_velocity_mps / v))
                           : Eigen::Vector3d::Zero();
    clamped = true;
  }
  if (clamped) ++clamped_ticks_;
}

void HapticLoop::ApplyStrategy(int64_t now) noexcept {
  // After the scene, before TDPA's port and the VR-independent control (DESIGN.md).
  strategy_in_.cue_heard = cue_heard_;
  strategy_in_.cue_heard_seq = cue_heard_seq_;
  fx_.cue_out = training::kCueNone;
  fx_.pause_model = false;
  fx_.show_avatar = false;
  fx_.visual = true;
  fx_.acoustic = true;
  fx_.correction_W.setZero();
  fx_.force_error_N = 0.0;
  fx_.kp_estimate = 0.0;
  fx_.gain_scale = 1.0;
  const Eigen::Vector3d v_scene = scene_out_.v_d_W;
  // In a session nothing trains between trials (the people withdraw and wait), and nothing
  // corrects a student whose task is over: after his end point (T_simstop) FVL's T_c went on
  // driving the paused model's force difference into his drill and pushed it through the bone
  // (overshoot 0.5 s after his end point, with his own force at 0.5 N), and the model stayed
  // paused.
  // The correction fades out over 100 ms (no force step on the hand), the model plays.
  const bool task_over = strategy_in_.role == training::Role::kStudent && end_point_reached_;
  if (!task_over) {
    correction_fade_ = 1.0;
  } else if (correction_fade_ > 0.0) {
    correction_fade_ = std::max(0.0, correction_fade_ - 10.0 / config_.rate_hz);
  }
  if ((!config_.session || trial_running_) && correction_fade_ > 0.0) {
    const Eigen::Vector3d f_scene = scene_out_.f_d_W;
    strategy_.Apply(strategy_in_, scene_out_, fx_);
    if (task_over) {
      fx_.correction_W *= correction_fade_;
      scene_out_.v_d_W = v_scene + correction_fade_ * (scene_out_.v_d_W - v_scene);
      scene_out_.f_d_W = f_scene + correction_fade_ * (scene_out_.f_d_W - f_scene);
      fx_.pause_model = false;
    }
  }
  // What the hand feels (DeviceCommand::f_render_W): the rendered force, and for an admittance
  // task the strategy's velocity correction as the force that would have caused it.
  felt_extra_W_.setZero();
  if (scene_out_.causality == scenes::Causality::kAdmittance &&
      config_.scene_traits.task_admittance_mps_per_N > 0.0) {
    const Eigen::Vector3d& a = config_.scene_traits.task_axis_W;
    felt_extra_W_ =
        ((scene_out_.v_d_W - v_scene).dot(a) / config_.scene_traits.task_admittance_mps_per_N) * a;
  }
  if (fx_.pause_model) ++paused_ticks_;
  // The student's node reports the trainer model's pause/play (the trial is the student's).
  if (strategy_in_.role == training::Role::kStudent && fx_.pause_model != paused_) {
    if (fx_.pause_model) {
      pause_started_tick_ = ticks_;
      Emit(LoopEventKind::kModelPause, now, 0);
    } else {
      Emit(LoopEventKind::kModelPlay, now, ticks_ - pause_started_tick_);
    }
  }
  paused_ = fx_.pause_model;
  if (fx_.cue_out != training::kCueNone) Emit(LoopEventKind::kCueSent, now, fx_.cue_out);
}

nlohmann::json HapticLoop::StatsJson() const {
  nlohmann::json j = stats_->ToJson();
  j["user"] = config_.user;
  j["peer"] = config_.peer;
  j["rate_hz"] = config_.rate_hz;
  j["payload_bytes"] = config_.payload_bytes;
  j["realtime"] = rt_summary_;
  j["record_dropped"] = record_.dropped();
  j["events_dropped"] = events_.dropped();
  j["incarnation"] = incarnation_;
  j["peer_losses"] = peer_losses_;
  j["self_stalls"] = self_stalls_;  // ticks after this node itself stood still > peer timeout
  j["peer_restarts"] = tracker_.restarts();
  j["peer_duplicates"] = tracker_.duplicates_detected();
  j["name_clashes"] = name_clashes_.load();
  j["contact_losses"] = contact_losses_;
  j["publish"] = state_async_ ? "thread" : "inline";
  if (config_.virtual_coupling) {
    j["virtual_coupling"] = {{"k_Npm", config_.coupled_proxy.coupling.k_Npm},
                             {"b_Nspm", config_.coupled_proxy.coupling.b_Nspm},
                             {"proxy_mass_kg", config_.coupled_proxy.proxy_mass_kg}};
  }
  if (state_writer_) j["publish_writer"] = state_writer_->RealtimeNote();
  if (peer_reader_) {
    j["tdpa"] = {{"enable", config_.tdpa.enable},
                 {"rebases", recouplings_},
                 {"peer_counter_restarts", tdpa_.peer_counter_restarts()},
                 {"energy_in_J", tdpa_.energy_in_J()},
                 {"energy_out_J", tdpa_.energy_out_J()},
                 {"observed_J", tdpa_.observed_J()},
                 {"dissipated_J", tdpa_.dissipated_J()}};
    j["link"] = {{"delay_ms", config_.link.delay_ms}, {"jitter_ms", config_.link.jitter_ms},
                 {"loss", config_.link.loss},         {"offered", link_->offered()},
                 {"dropped", link_->dropped()},       {"superseded", link_->superseded()},
                 {"overflowed", link_->overflowed()}};
  }
  if (state_async_) j["publish_coalesced"] = state_async_->coalesced();
  j["training"] = {
      {"strategy", strategy_.active_name()},      {"strategy_switches", strategy_switches_},
      {"trials_started", trials_started_},        {"trial", trial_},
      {"paused_ticks_last_trial", paused_ticks_}, {"limit_clamped_ticks", clamped_ticks_},
      {"control_dropped", control_.dropped()}};
  return j;
}

}  // namespace hvt::haptics
