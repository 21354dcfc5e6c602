#pragma once
/// Shared by the scene and DDS fuzz entries: runs a scene along a sane trajectory and demands
/// that every output stays finite and within the device limits.

#include <cstdint>

#include "hvt/core/types.hpp"
#include "hvt/scenes/device_limits.hpp"
#include "hvt/scenes/scene.hpp"

namespace hvt::fuzz {

/// Optional overrides of the sane trajectory (each fixed for the whole run when set).
struct SceneRunInputs {
  const core::ToolState* peer = nullptr;       ///< else a sane moving peer
  const core::ContactInfo* contact = nullptr;  ///< else a contact emulated from the pose
  int ticks = 300;
};

/// Reset(), then `inputs.ticks` Update()s at 1 kHz: self sweeps ±8 cm at ≤ 0.8 m/s pushing
/// with up to 40 N. HVT_DEMANDs after every tick: f_d_W, v_d_W, stored energy, progress,
/// indicators and deflection finite; |f_d_W| ≤ max_force_N; |v_d_W| ≤ max_velocity_mps.
void RunSceneAndCheck(scenes::Scene& scene, const scenes::DeviceLimits& device,
                      const SceneRunInputs& inputs = {});

}  // namespace hvt::fuzz
