#pragma once
/// The empty scene: free space, impedance causality, no force. The device follows the
/// operator through the minimum admittance. Registered as "none" (haptic_node without --scene).

#include "hvt/scenes/scene.hpp"

namespace hvt::scenes {

class FreeSpaceScene final : public Scene {
 public:
  const char* Name() const noexcept override { return "none"; }
  void Reset() noexcept override {}
  void Update(const SceneInput&, SceneOutput& out) noexcept override {
    out.causality = Causality::kImpedance;
    out.f_d_W.setZero();
    out.v_d_W.setZero();
    out.lock_rotation = false;
    out.state = 0;
    out.stored_energy_J = 0.0;
  }
};

}  // namespace hvt::scenes
