#pragma once
// Test harness (not a library): the coupled spring scene of two users on two simulated
// displays, each side running PullSpringScene through VR-independent control at 1 kHz on a
// virtual clock, the peer's state (with its TDPA energies) passing through a LinkShaper on
// each side. Deterministic for fixed seeds; no sleeping, no threads.

#include <algorithm>
#include <cmath>
#include <vector>

#include "hvt/coupling/tdpa.hpp"
#include "hvt/device/simulated_display.hpp"
#include "hvt/scenes/two_user.hpp"
#include "hvt/scenes/vr_independent_control.hpp"
#include "hvt/transport/link_shaper.hpp"

namespace hvt::coupling::testing {

struct SpringRun {
  double delay_ms = 0.0;
  double loss = 0.0;
  bool tdpa = true;
  double k_Npm = 200.0;
  double step_m = -0.10;  // user 1 moves its hook by this along the axis, then holds
  double step_speed_mps = 0.2;
  double grip_stiffness_Npm = 800.0;  // both simulated hands
  double grip_damping_Nspm = 60.0;
  double after_s = 8.0;  // simulated time after the step is complete
  uint64_t seed = 1;
  double max_damping_Nspm = 1000.0;
  TdpaMode mode = TdpaMode::kSplit;
};

struct SpringResult {
  double energy_J_max = 0.0;       // max over t of (mean stored spring energy + Σ dissipated)
  double amplitude_first_m = 0.0;  // half peak-to-peak elongation, first 2 s after the step
  double amplitude_last_m = 0.0;   // … last 2 s
  double amplitude_ratio = 0.0;    // last / first
  double w_min_J = 0.0;            // min over t of the true two-port energy Σ(E_in − E_out)
  double dissipated_J = 0.0;       // Σ of both PCs at the end
  double elongation_end_m = 0.0;
};

struct PeerSample {
  core::ToolState tool;
  double e_in_J = 0.0, e_out_J = 0.0;
};

inline SpringResult RunSpring(const SpringRun& run) {
  constexpr double kDt = 1e-3;
  constexpr int64_t kTickNs = 1'000'000;
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  struct Side {
    std::unique_ptr<device::SimulatedDisplay> display;
    std::unique_ptr<scenes::PullSpringScene> scene;
    std::unique_ptr<scenes::VrIndependentControl> vr;
    std::unique_ptr<transport::LinkShaper<PeerSample>> link;  // samples from the peer
    CouplingTdpa tdpa;
    scenes::SceneInput in;
    scenes::SceneOutput out;
  };
  Side side[2];
  const double move_s = std::abs(run.step_m) / run.step_speed_mps;
  for (int i = 0; i < 2; ++i) {
    device::SimulatedDisplayConfig d;
    d.seed = run.seed * 10 + static_cast<uint64_t>(i);
    d.human.kind = device::OperatorKind::kTrack;
    d.human.axis = axis;
    d.human.to_m = i == 0 ? run.step_m : 0.0;  // user 2 holds its start position
    d.human.speed_mps = run.step_speed_mps;
    d.human.start_s = 0.5;
    d.human.stiffness_N_per_m = run.grip_stiffness_Npm;
    d.human.damping_Ns_per_m = run.grip_damping_Nspm;
    side[i].display = std::make_unique<device::SimulatedDisplay>(d);
    scenes::PullSpringConfig s;
    s.user = i + 1;
    s.k_Npm = run.k_Npm;
    side[i].scene = std::make_unique<scenes::PullSpringScene>(s, scenes::DeviceLimits{});
    side[i].vr = std::make_unique<scenes::VrIndependentControl>(scenes::VrControlConfig{},
                                                                scenes::DeviceLimits{});
    transport::LinkShaperConfig l;
    l.delay_ms = run.delay_ms;
    l.loss = run.loss;
    l.seed = run.seed * 100 + static_cast<uint64_t>(i);
    side[i].link = std::make_unique<transport::LinkShaper<PeerSample>>(l);
    TdpaConfig t;
    t.enable = run.tdpa;
    t.max_damping_Nspm = run.max_damping_Nspm;
    t.mode = run.mode;
    side[i].tdpa = CouplingTdpa(t);
    side[i].in.dt_s = kDt;
  }
  const double t_hold = 0.5 + move_s;
  const int n_end = static_cast<int>(std::lround((t_hold + run.after_s) / kDt));
  SpringResult r;
  double first_min = 1e9, first_max = -1e9, last_min = 1e9, last_max = -1e9;
  device::DeviceCommand cmd;
  for (int n = 0; n < n_end; ++n) {
    const int64_t now = n * kTickNs;
    const double t = n * kDt;
    for (Side& s : side) s.display->Read(s.in.self);
    for (int i = 0; i < 2; ++i) {  // publish: the peer's link receives it now
      PeerSample p{side[i].in.self, side[i].tdpa.energy_in_J(), side[i].tdpa.energy_out_J()};
      side[1 - i].link->Offer(p, now);
    }
    double stored = 0.0, w = 0.0, dissipated = 0.0;
    for (Side& s : side) {
      PeerSample p;
      if (s.link->Release(now, p)) {
        s.in.peer = p.tool;
        s.in.peer_valid = true;
        s.tdpa.OnPeerEnergy(p.e_in_J, p.e_out_J);
      }
      s.in.t_s = t;
      s.scene->Update(s.in, s.out);
      s.out.f_d_W = s.tdpa.FilterForce(s.out.f_d_W, s.in.self.v_W, kDt);
      s.vr->Step(s.in.self, s.out, kDt, cmd.x_d_W, cmd.v_d_W);
      cmd.f_render_W = s.out.f_d_W;
      s.display->Write(cmd);
      stored += 0.5 * s.out.stored_energy_J;
      w += s.tdpa.energy_in_J() - s.tdpa.energy_out_J();
      dissipated += s.tdpa.dissipated_J();
    }
    r.energy_J_max = std::max(r.energy_J_max, stored + dissipated);
    r.w_min_J = std::min(r.w_min_J, w);
    r.dissipated_J = dissipated;
    const double e = (side[1].in.self.p_W - side[0].in.self.p_W).dot(axis);
    r.elongation_end_m = e;
    if (t >= t_hold && t < t_hold + 2.0) {
      first_min = std::min(first_min, e);
      first_max = std::max(first_max, e);
    }
    if (t >= t_hold + run.after_s - 2.0) {
      last_min = std::min(last_min, e);
      last_max = std::max(last_max, e);
    }
  }
  r.amplitude_first_m = 0.5 * (first_max - first_min);
  r.amplitude_last_m = 0.5 * (last_max - last_min);
  r.amplitude_ratio = r.amplitude_last_m / std::max(r.amplitude_first_m, 1e-9);
  return r;
}

}  // namespace hvt::coupling::testing
