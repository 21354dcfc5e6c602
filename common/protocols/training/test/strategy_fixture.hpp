#pragma once
// Inputs for strategy tests: a drilling-like pair (task axis z, observation axis y).
#include <Eigen/Core>

#include "hvt/scenes/scene.hpp"
#include "hvt/training/strategy.hpp"

namespace hvt::training::testing {

struct Tick {
  scenes::SceneInput scene;
  StrategyInput in;
  scenes::SceneOutput out;
  StrategyEffects fx;

  explicit Tick(Role role = Role::kStudent) {
    scene.peer_valid = true;
    scene.peer_gain = 1.0;
    in.role = role;
    in.scene = &scene;
  }
  /// Own and peer force along the task axis (z) [N].
  Tick& Forces(double own_N, double peer_N) {
    scene.self.f_meas_W = Eigen::Vector3d(0.0, 0.0, own_N);
    scene.peer.f_meas_W = Eigen::Vector3d(0.0, 0.0, peer_N);
    return *this;
  }
  Tick& Admittance(double v_z) {
    out.causality = scenes::Causality::kAdmittance;
    out.v_d_W = Eigen::Vector3d(0.0, 0.0, v_z);
    out.f_d_W.setZero();
    return *this;
  }
  Tick& Impedance(double f_z) {
    out.causality = scenes::Causality::kImpedance;
    out.f_d_W = Eigen::Vector3d(0.0, 0.0, f_z);
    out.v_d_W.setZero();
    return *this;
  }
  /// Runs `s` once with fresh effects.
  Tick& Run(Strategy& s, const StrategyParams& p = {}) {
    fx = StrategyEffects{};
    s.Apply(p, in, out, fx);
    return *this;
  }
};

}  // namespace hvt::training::testing
