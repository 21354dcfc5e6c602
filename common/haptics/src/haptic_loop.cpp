#include "hvt/haptics/haptic_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hvt/core/clock.hpp"
#include "hvt/core/error.hpp"
#include "hvt/rt/alloc_counter.hpp"

namespace hvt::haptics {
namespace {

void Put(core::Vec3& dst, const Eigen::Vector3d& v) noexcept {
  dst = {v.x(), v.y(), v.z()};
}
Eigen::Vector3d Get(const core::Vec3& a) noexcept { return {a[0], a[1], a[2]}; }
void Put(double (&dst)[3], const Eigen::Vector3d& v) noexcept {
  dst[0] = v.x();
  dst[1] = v.y();
  dst[2] = v.z();
}

}  // namespace

void ToToolState(const core::HapticStateMsg& m, core::ToolState& out) noexcept {
  out.p_W = Get(m.position);
  out.q_WT = Eigen::Quaterniond(m.orientation[0], m.orientation[1], m.orientation[2],
                                m.orientation[3]);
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
      vr_control_(config.vr_control, config.scene_device),
      record_(1u << 16) {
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
  out_.user_id = user_id_;
  out_.user_name = core::MakeName(config.user);
  out_.role = config.role;
  out_.padding_bytes = config.payload_bytes;
  in_.dt_s = 1.0 / config.rate_hz;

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
          if (m.user_id != peer_id_) return false;  // own samples and third users
          OnPeerSample(m, arrival_ns);
          const Rejection r = ValidateHapticState(m, device_.limits(), last_peer_sequence_rx_);
          if (r != Rejection::kAccepted) {
            stats_->rejected[static_cast<std::size_t>(r)].fetch_add(1, std::memory_order_relaxed);
            return false;
          }
          last_peer_sequence_rx_ = m.sequence_number;
          return true;
        },
        peer);
  }
  contact_reader_ = std::make_unique<transport::LatestReader<core::ContactMsg>>(
      participant, transport::kContactTopic,
      [this](const core::ContactMsg& c, int64_t arrival_ns) {
        if (c.user_id != user_id_) return false;
        stats_->contacts.fetch_add(1, std::memory_order_relaxed);
        stats_->contact_latency.Record(arrival_ns - c.pose_send_time_ns);
        return true;
      });
}

HapticLoop::~HapticLoop() {
  RequestStop();
  if (thread_.joinable()) thread_.join();
  if (state_async_) state_async_->Stop();
}

void HapticLoop::OnPeerSample(const core::HapticStateMsg& m, int64_t arrival_ns) noexcept {
  stats_->received.fetch_add(1, std::memory_order_relaxed);
  stats_->oneway.Record(arrival_ns - m.send_time_ns);
  if (last_peer_sequence_rx_ != 0 && m.sequence_number > last_peer_sequence_rx_ + 1) {
    stats_->lost.fetch_add(m.sequence_number - last_peer_sequence_rx_ - 1,
                           std::memory_order_relaxed);
  }
}

void HapticLoop::Start() {
  running_.store(true);
  StartPublisher();
  thread_ = std::thread([this] { Run(); });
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
    const int n = rt::RaiseOtherThreads(std::max(1, config_.realtime.priority - 10),
                                        config_.user.c_str());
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
    stats_->loop_allocations = rt::AllocCounter::ArmedAllocations() - alloc_at_arm_;
  }
  running_.store(false);
}

bool HapticLoop::Tick(int64_t now) noexcept {
  LoopStats& s = *stats_;
  if (!armed_ && ticks_ == static_cast<uint64_t>(config_.warmup_ticks)) {
    alloc_at_arm_ = rt::AllocCounter::ArmedAllocations();
    rt::AllocCounter::ArmThisThread();
    armed_ = true;
  }
  if (prev_tick_ns_ != 0) {
    const int64_t period = now - prev_tick_ns_;
    s.period.Record(period);
    s.jitter.Record(period > period_ns_ ? period - period_ns_ : period_ns_ - period);
    if (period > 2 * period_ns_) ++s.missed_deadlines;
  }
  prev_tick_ns_ = now;
  if (start_ns_ == 0) start_ns_ = now;

  // 1. Read the device.
  device_.Read(in_.self);
  in_.t_s = static_cast<double>(now - start_ns_) * 1e-9;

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
  out_.send_time_ns = core::MonotonicNs();
  if (state_async_) {
    state_async_->Post(out_);
  } else {
    state_writer_->Write(out_);
  }

  // 3. Take the peer's latest state straight from DDS.
  bool fresh = false;
  if (peer_reader_) {
    int64_t arrival = 0;
    uint64_t version = 0;
    if (peer_reader_->TryTake(peer_msg_, arrival, version)) {
      if (version != last_peer_version_) {
        fresh = true;
        last_peer_version_ = version;
        ++s.fresh;
        s.age_at_use.Record(core::MonotonicNs() - peer_msg_.send_time_ns);
        ToToolState(peer_msg_, in_.peer);
        in_.peer_valid = true;
        out_.peer_sequence = peer_msg_.sequence_number;
      } else {
        ++s.stale;
      }
    }
  }

  // 4. Latest contact from vr_server.
  {
    int64_t arrival = 0;
    uint64_t version = 0;
    if (contact_reader_->TryTake(contact_msg_, arrival, version) && version != last_contact_version_) {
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
  }

  // 5. Scene, then VR-independent control (SPEC §3): the inner loop always gets x_d.
  scene_out_.events = scenes::kEventNone;
  scene_.Update(in_, scene_out_);
  vr_control_.Step(in_.self, scene_out_, in_.dt_s, x_d_, v_d_);
  passivity_.Step(in_, scene_out_);  // eq. 2.27 plus the scene's stored energy
  cmd_.x_d_W = x_d_;
  cmd_.v_d_W = v_d_;
  cmd_.f_render_W = scene_out_.f_d_W;
  cmd_.lock_rotation = scene_out_.lock_rotation;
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
  record_.TryPush(r);

  ++ticks_;
  s.ticks = ticks_;
  s.tick_work.Record(core::MonotonicNs() - now);
  return max_ticks_ == 0 || ticks_ < max_ticks_;
}

nlohmann::json HapticLoop::StatsJson() const {
  nlohmann::json j = stats_->ToJson();
  j["user"] = config_.user;
  j["peer"] = config_.peer;
  j["rate_hz"] = config_.rate_hz;
  j["payload_bytes"] = config_.payload_bytes;
  j["realtime"] = rt_summary_;
  j["record_dropped"] = record_.dropped();
  j["publish"] = state_async_ ? "thread" : "inline";
  if (state_writer_) j["publish_writer"] = state_writer_->RealtimeNote();
  if (state_async_) j["publish_coalesced"] = state_async_->coalesced();
  return j;
}

}  // namespace hvt::haptics
