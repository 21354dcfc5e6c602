// The field tables of the loop (loop_frame.cpp): every slot of the outgoing HapticState and of
// the trial record gets its own value of the frame, and a full recorder ring is counted.
#include "hvt/haptics/loop_frame.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "hvt/core/clock.hpp"
#include "hvt/device/simulated_display.hpp"
#include "hvt/haptics/haptic_loop.hpp"
#include "hvt/scenes/free_space.hpp"

namespace hvt::haptics {
namespace {

/// A frame in which every value the tables read is distinct (1, 2, 3, …).
TickFrame DistinctFrame() {
  TickFrame f;
  f.t_ns = 101;
  f.sequence = 102;
  f.in.self.p_W = {1, 2, 3};
  f.in.self.q_WT = Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5);
  f.in.self.v_W = {4, 5, 6};
  f.in.self.w_W = {7, 8, 9};
  f.in.self.f_meas_W = {10, 11, 12};
  f.in.self.tau_meas_W = {13, 14, 15};
  f.in.peer.p_W = {16, 17, 18};
  f.in.peer.f_meas_W = {19, 20, 21};
  f.in.contact.depth_m = 22;
  f.in.contact.in_contact = true;
  f.in.peer_gain = 0.25;
  f.in.t_s = 23;
  f.out.causality = scenes::Causality::kAdmittance;
  f.out.f_d_W = {24, 25, 26};
  f.out.state = 27;
  f.out.progress_m = 28;
  f.out.indicator_force_N = 29;
  f.out.indicator_velocity_mps = 30;
  f.out.indicator_acceleration_mps2 = 31;
  f.out.force_indicator = scenes::ForceIndicator::kTooLarge;
  f.out.cue = scenes::AcousticCue::kDrilling;
  f.out.end_position_warning = true;
  f.out.events = 32;
  f.out.deflection_W = {33, 34, 35};
  f.out.f_peer_W = {36, 37, 38};
  f.fx.pause_model = true;
  f.fx.cue_out = 39;
  f.fx.correction_W = {40, 41, 42};
  f.fx.force_error_N = 43;
  f.fx.kp_estimate = 44;
  f.fx.gain_scale = 45;
  f.cmd.f_render_W = {46, 47, 48};
  f.v_d_W = {49, 50, 51};
  f.passivity_J = 52;
  f.coupling_energy_in_J = 53;
  f.coupling_energy_out_J = 54;
  f.peer_fresh = true;
  f.peer_alive = true;
  f.contact_alive = true;
  f.trial = 55;
  f.trial_running = true;
  f.strategy = 5;
  f.cue_heard = 56;
  f.task_axis = 1;
  return f;
}

void Expect3(const double (&v)[3], double x, double y, double z) {
  EXPECT_EQ(v[0], x);
  EXPECT_EQ(v[1], y);
  EXPECT_EQ(v[2], z);
}

TEST(LoopFrame, EveryRecordFieldReachesItsSlot) {
  TickRecord r;
  std::memset(&r, 0xff, sizeof r);  // an unwritten slot keeps this pattern
  FillRecord(DistinctFrame(), r);
  EXPECT_EQ(r.t_ns, 101);
  EXPECT_EQ(r.sequence, 102u);
  Expect3(r.p, 1, 2, 3);
  Expect3(r.v, 4, 5, 6);
  Expect3(r.f_meas, 10, 11, 12);
  Expect3(r.f_d, 24, 25, 26);
  Expect3(r.v_d, 49, 50, 51);
  Expect3(r.peer_p, 16, 17, 18);
  Expect3(r.peer_f, 19, 20, 21);
  EXPECT_EQ(r.scene_state, 27u);
  EXPECT_EQ(r.events, 32u);
  EXPECT_EQ(r.causality, static_cast<uint8_t>(scenes::Causality::kAdmittance));
  EXPECT_EQ(r.peer_fresh, 1);
  EXPECT_EQ(r.contact_depth, 22);
  EXPECT_EQ(r.in_contact, 1);
  EXPECT_EQ(r.cue, static_cast<uint8_t>(scenes::AcousticCue::kDrilling));
  EXPECT_EQ(r.passivity_J, 52);
  EXPECT_EQ(r.peer_valid, 1);
  EXPECT_EQ(r.peer_gain, 0.25);
  Expect3(r.f_peer, 36, 37, 38);
  EXPECT_EQ(r.contact_fresh, 1);
  EXPECT_EQ(r.t_trial_s, 23);
  EXPECT_EQ(r.trial, 55u);
  EXPECT_EQ(r.trial_running, 1);
  EXPECT_EQ(r.strategy, 5);
  EXPECT_EQ(r.paused, 1);
  EXPECT_EQ(r.cue_heard, 56);
  EXPECT_EQ(r.cue_sent, 39);
  Expect3(r.correction, 40, 41, 42);
  EXPECT_EQ(r.force_error_N, 43);
  EXPECT_EQ(r.progress, 28);
  EXPECT_EQ(r.task_axis, 1);
  EXPECT_EQ(r.kp_estimate, 44);
  EXPECT_EQ(r.gain_scale, 45);
  Expect3(r.f_render, 46, 47, 48);
  // false flags are 0, not left over.
  TickFrame f = DistinctFrame();
  f.peer_fresh = f.peer_alive = f.contact_alive = f.trial_running = f.fx.pause_model = false;
  f.in.contact.in_contact = false;
  FillRecord(f, r);
  EXPECT_EQ(
      r.peer_fresh + r.peer_valid + r.contact_fresh + r.trial_running + r.paused + r.in_contact, 0);
}

TEST(LoopFrame, EveryStateFieldReachesItsSlotAndTheIdentityIsLeftAlone) {
  core::HapticStateMsg m{};
  m.user_id = 900;
  m.sequence_number = 901;
  m.send_time_ns = 902;
  m.incarnation = 903;
  m.peer_sequence = 904;
  FillState(DistinctFrame(), m);
  EXPECT_EQ(m.position, (core::Vec3{1, 2, 3}));
  EXPECT_EQ(m.orientation, (core::Quat{0.5, 0.5, -0.5, 0.5}));  // w, x, y, z
  EXPECT_EQ(m.linear_velocity, (core::Vec3{4, 5, 6}));
  EXPECT_EQ(m.angular_velocity, (core::Vec3{7, 8, 9}));
  EXPECT_EQ(m.measured_force, (core::Vec3{10, 11, 12}));
  EXPECT_EQ(m.measured_torque, (core::Vec3{13, 14, 15}));
  EXPECT_EQ(m.commanded_force, (core::Vec3{24, 25, 26}));
  EXPECT_EQ(m.device_mode, core::WireDeviceMode::kAdmittance);
  EXPECT_EQ(m.passivity_energy, 52);
  EXPECT_EQ(m.scene_state, 27u);
  EXPECT_EQ(m.progress, 28);
  EXPECT_EQ(m.indicator_force, 29);
  EXPECT_EQ(m.indicator_velocity, 30);
  EXPECT_EQ(m.indicator_acceleration, 31);
  EXPECT_EQ(m.force_indicator, static_cast<uint8_t>(scenes::ForceIndicator::kTooLarge));
  EXPECT_EQ(m.acoustic_cue, static_cast<uint8_t>(scenes::AcousticCue::kDrilling));
  EXPECT_TRUE(m.end_position_warning);
  EXPECT_EQ(m.scene_events, 32u);
  EXPECT_EQ(m.deflection, (core::Vec3{33, 34, 35}));
  EXPECT_EQ(m.coupling_energy_in, 53);
  EXPECT_EQ(m.coupling_energy_out, 54);
  EXPECT_EQ(m.strategy, 5);
  EXPECT_EQ(m.user_id, 900u);
  EXPECT_EQ(m.sequence_number, 901u);
  EXPECT_EQ(m.send_time_ns, 902);
  EXPECT_EQ(m.incarnation, 903u);
  EXPECT_EQ(m.peer_sequence, 904u);
  TickFrame f = DistinctFrame();
  f.out.causality = scenes::Causality::kImpedance;
  FillState(f, m);
  EXPECT_EQ(m.device_mode, core::WireDeviceMode::kImpedance);
}

TEST(LoopFrame, AFullRecorderRingIsCountedNotLostSilently) {
  transport::TransportConfig tc;
  tc.vendor = transport::Vendor::kInProcess;
  tc.domain_id = 741;
  auto part = transport::CreateParticipant(tc);
  device::SimulatedDisplayConfig dc;
  dc.human = device::ParseOperator("idle");
  device::SimulatedDisplay dev(dc);
  scenes::FreeSpaceScene scene;
  HapticLoopConfig c;
  c.user = "student";
  c.warmup_ticks = 10;
  c.publish = HapticLoopConfig::Publish::kInline;
  HapticLoop loop(c, *part, dev, scene);
  // Nobody drains the record: the ring (2^16 samples) fills, and every tick after is counted.
  constexpr uint64_t kCapacity = 1u << 16, kOver = 25;
  int64_t t = core::MonotonicNs();
  for (uint64_t i = 0; i < kCapacity + kOver; ++i) loop.Tick(t += 1'000'000);
  EXPECT_EQ(loop.stats().records_dropped, kOver);
  EXPECT_EQ(loop.record().dropped(), kOver);
  EXPECT_EQ(loop.StatsJson()["record_dropped"].get<uint64_t>(), kOver);
  EXPECT_EQ(loop.StatsJson()["state_write_failures"].get<uint64_t>(), 0u);
  // What the ring kept is the first kCapacity ticks, in order.
  TickRecord r{};
  uint64_t n = 0, last_sequence = 0;
  while (loop.record().TryPop(r)) {
    EXPECT_EQ(r.sequence, last_sequence + 1);
    last_sequence = r.sequence;
    ++n;
  }
  EXPECT_EQ(n, kCapacity);
}

}  // namespace
}  // namespace hvt::haptics
