#pragma once
// A mid-trial strategy switch on the product's real loop objects: a student and a trainer
// haptic_node (HapticNodeApp, simulated people on simulated displays) and a VrServer on the
// in-process transport, ticked by hand at 1 kHz on a virtual clock (as the study's pair is).
// One trial runs with strategy `from`; at trial time `switch_s` the console's SetStrategy
// `to` reaches both nodes; the trial runs to its end point, overshoot or time limit. Shared by
// switches_test (asserts) and switch_bench (prints JSON for docs/measurements/switches.md).
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "hvt/collision/generated_meshes.hpp"
#include "hvt/core/clock.hpp"
#include "hvt/device/simulated_display.hpp"
#include "hvt/haptic_node/haptic_node_app.hpp"
#include "hvt/scenes/scene.hpp"
#include "hvt/session_runner/virtual_pair.hpp"
#include "hvt/transport/transport.hpp"
#include "hvt/vr/vr_server_app.hpp"

namespace hvt::session_runner::test {

struct SwitchResult {
  std::string from, to;
  bool switched = false;            ///< the student's record shows the new strategy mid-trial
  double max_df_before_N = 0;       ///< largest per-tick |Δ hand force| before the switch [N]
  double max_df_after_N = 0;        ///< … at and after the switch, to the trial's end [N]
  double max_df_after_t_s = 0;      ///< trial time of that largest change [s]
  bool overshoot = false;           ///< the scene reported an overshoot (failed trial)
  double max_depth_m = 0;           ///< deepest drilling progress of the student [m]
  double max_feed_after_mps = 0;    ///< largest student tool speed along the axis after [m/s]
  double max_feed_after_t_s = 0;    ///< …at this trial time [s]
  double min_thrust_after_N = 1e9;  ///< smallest student hand force along the axis after [N]
  /// Trainer's tool off the task axis, relative to the trial start and to the switch [m].
  double trainer_cross_from_start_m = 0, trainer_cross_from_switch_m = 0;
  double trainer_cross_speed_mps = 0;  ///< largest off-axis trainer speed after the switch
  double trainer_retract_m = 0;        ///< largest trainer motion against the axis after [m]
  double student_retract_m = 0;        ///< largest student motion against the axis after [m]
  /// Smallest force the student's display pressed along the task axis after the switch
  /// (−f_d·a of an impedance output; FD v2: f_s,ref) [N].
  double min_pressed_after_N = 1e9;
  double trial_s = 0;  ///< how long the trial ran [s]
};

/// Runs one trial `from` → `to` at trial time `switch_s` (to = "" : no switch). `domain`
/// separates in-process buses of runs in one process.
inline SwitchResult RunSwitch(const std::string& from, const std::string& to, double switch_s,
                              int domain, uint32_t student_index = 0, double limit_s = 20.0) {
  auto part = InProcessParticipant(domain);
  auto server = std::make_unique<vr::VrServer>(vr::VrServerConfig{}, *part, DrillingWorld());
  PairSpec spec;  // the study's pair (virtual_pair.hpp): population seed 1, the default scene
  spec.index = static_cast<int>(student_index);
  const auto [s, t] = PairConfigs(spec);
  cli::TransportOptions net;
  auto student = std::make_unique<haptic_node::HapticNodeApp>(s, net, part.get(), nullptr);
  auto trainer = std::make_unique<haptic_node::HapticNodeApp>(t, net, part.get(), nullptr);
  auto* hand = dynamic_cast<device::SimulatedDisplay*>(&student->device());
  if (!hand) return {};
  int64_t now = core::MonotonicNs();
  auto tick = [&](int n) {
    for (int i = 0; i < n; ++i) {
      now += 1'000'000;
      trainer->loop().Tick(now);
      student->loop().Tick(now);
    }
  };
  auto both = [&](const core::TrainingCommandMsg& m) {
    trainer->control().Apply(m);
    student->control().Apply(m);
  };
  auto discard = [&] {
    haptics::TickRecord r;
    haptics::LoopEvent e;
    for (auto* a : {student.get(), trainer.get()}) {
      while (a->loop().record().TryPop(r)) {
      }
      while (a->loop().events().TryPop(e)) {
      }
    }
  };
  tick(300);
  discard();
  SwitchResult out;
  out.from = from;
  out.to = to;
  both(MakeCommand(core::CommandKind::kSetStrategy, 1, from));
  both(MakeCommand(core::CommandKind::kStartTrial, 1, from));
  const int to_index = to.empty() ? -1 : student->loop().strategy().IndexOf(to);
  bool sent = to.empty(), ended = false, have_prev = false, have_t0 = false, have_tsw = false;
  bool after = false;
  Eigen::Vector3d f_prev, t0, tsw, s_sw, a(0, 0, 1);
  double t_trial = 0.0;
  haptics::TickRecord r;
  haptics::LoopEvent e;
  for (int k = 0; k < static_cast<int>(limit_s * 1000) && !ended; ++k) {
    if (!sent && t_trial >= switch_s) {
      both(MakeCommand(core::CommandKind::kSetStrategy, 1, to));
      sent = true;
    }
    tick(1);
    while (trainer->loop().record().TryPop(r)) {
      if (!r.trial_running || r.trial != 1) continue;
      const Eigen::Vector3d p(r.p[0], r.p[1], r.p[2]), v(r.v[0], r.v[1], r.v[2]);
      if (!have_t0) t0 = p, have_t0 = true;
      if (sent && !have_tsw) tsw = p, have_tsw = true;
      if (!have_tsw) continue;
      const Eigen::Vector3d d0 = p - t0, ds = p - tsw;
      out.trainer_cross_from_start_m =
          std::max(out.trainer_cross_from_start_m, (d0 - a * a.dot(d0)).norm());
      out.trainer_cross_from_switch_m =
          std::max(out.trainer_cross_from_switch_m, (ds - a * a.dot(ds)).norm());
      out.trainer_cross_speed_mps =
          std::max(out.trainer_cross_speed_mps, (v - a * a.dot(v)).norm());
      out.trainer_retract_m = std::max(out.trainer_retract_m, -a.dot(ds));
    }
    while (student->loop().record().TryPop(r)) {
      if (!r.trial_running || r.trial != 1) continue;
      t_trial = r.t_trial_s;
      out.trial_s = t_trial;
      const Eigen::Vector3d f = hand->human_force_W();
      const Eigen::Vector3d p(r.p[0], r.p[1], r.p[2]);
      if (!after && to_index >= 0 && r.strategy == to_index) {
        after = true;
        out.switched = true;
        s_sw = p;
      }
      if (have_prev) {
        const double df = (f - f_prev).norm();
        if (after) {
          if (df > out.max_df_after_N) {
            out.max_df_after_N = df;
            out.max_df_after_t_s = t_trial;
          }
        } else {
          out.max_df_before_N = std::max(out.max_df_before_N, df);
        }
      }
      f_prev = f;
      have_prev = true;
      out.max_depth_m = std::max(out.max_depth_m, r.progress);
      if (after) {
        if (std::abs(r.v[2]) > out.max_feed_after_mps) {
          out.max_feed_after_mps = std::abs(r.v[2]);
          out.max_feed_after_t_s = t_trial;
        }
        out.min_thrust_after_N = std::min(out.min_thrust_after_N, r.f_meas[2]);
        out.student_retract_m = std::max(out.student_retract_m, -a.dot(p - s_sw));
        if (r.causality == static_cast<uint8_t>(scenes::Causality::kImpedance)) {
          out.min_pressed_after_N = std::min(out.min_pressed_after_N, -r.f_d[2]);
        }
      }
    }
    while (student->loop().events().TryPop(e)) {
      if (e.kind != haptics::LoopEventKind::kSceneEvent || e.trial != 1) continue;
      if (e.detail == scenes::kEventOvershoot) out.overshoot = true;
      if (e.detail == scenes::kEventEndPoint || e.detail == scenes::kEventOvershoot ||
          e.detail == scenes::kEventTimeLimit) {
        ended = true;
      }
    }
    while (trainer->loop().events().TryPop(e)) {
    }
  }
  both(MakeCommand(core::CommandKind::kStopTrial, 1, to.empty() ? from : to));
  tick(2);
  student.reset();
  trainer.reset();
  server.reset();
  return out;
}

}  // namespace hvt::session_runner::test
