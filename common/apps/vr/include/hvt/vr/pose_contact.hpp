#pragma once
// vr_server's pose path, apart from DDS so that tests and fuzzers can drive it: the pose of a
// received HapticState → the user's contact query → the Contact to publish.
#include "hvt/collision/contact_query.hpp"
#include "hvt/core/messages.hpp"

namespace hvt::vr {

/// Runs `query` on the pose (position, orientation) of `m` and fills `out` with the answer:
/// user_id, contact fields, pose_sequence / pose_send_time_ns of `m` and send_time_ns (now,
/// monotonic). Returns the query's status. For collision::ContactStatus::kInvalidPose (a NaN,
/// inf or out-of-range position, or a non-unit quaternion) `out` is left untouched and must not
/// be sent; the query keeps its latch for the next valid pose. Real-time safe: no allocation in
/// steady state, never throws.
collision::ContactStatus AnswerPose(collision::ContactQuery& query, const core::HapticStateMsg& m,
                                    core::ContactMsg& out) noexcept;

}  // namespace hvt::vr
