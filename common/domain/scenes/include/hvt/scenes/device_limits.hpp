#pragma once
/// What a scene needs to know about the haptic display it is rendered on: the one
/// core::DeviceLimits type (shared with the device and the peer filter).

#include "hvt/core/device_limits.hpp"

namespace hvt::scenes {

/// Scenes use the limits for the Colgate stability check at construction (eq. 2.20) and to
/// clamp their outputs.
using DeviceLimits = core::DeviceLimits;

/// Throws core::InputError naming the field when a DeviceLimits value is not positive/finite.
void ValidateDeviceLimits(const DeviceLimits& device);

}  // namespace hvt::scenes
