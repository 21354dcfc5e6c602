#pragma once
/// The empty scene: free space, impedance causality, no force. The device follows the
/// operator through the minimum admittance. Used when haptic_node runs without --scene.

#include "hvt/scenes/scene.hpp"

namespace hvt::haptics {

class FreeSpaceScene final : public scenes::Scene {
 public:
  const char* Name() const noexcept override { return "none"; }
  void Reset() noexcept override {}
  void Update(const scenes::SceneInput&, scenes::SceneOutput& out) noexcept override {
    out.causality = scenes::Causality::kImpedance;
    out.f_d_W.setZero();
    out.v_d_W.setZero();
    out.lock_rotation = false;
    out.state = 0;
    out.stored_energy_J = 0.0;
  }
};

}  // namespace hvt::haptics
