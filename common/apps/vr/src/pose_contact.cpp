#include "hvt/vr/pose_contact.hpp"

#include "hvt/core/clock.hpp"

namespace hvt::vr {

collision::ContactStatus AnswerPose(collision::ContactQuery& query, const core::HapticStateMsg& m,
                                    core::ContactMsg& out) noexcept {
  core::ToolState tool;
  tool.p_W = Eigen::Vector3d(m.position[0], m.position[1], m.position[2]);
  tool.q_WT =
      Eigen::Quaterniond(m.orientation[0], m.orientation[1], m.orientation[2], m.orientation[3]);
  core::ContactInfo c;
  const collision::ContactStatus st = query.Update(tool, c);
  if (st == collision::ContactStatus::kInvalidPose) return st;
  out.user_id = m.user_id;
  out.in_contact = c.in_contact;
  out.object_id = c.object_id;
  out.entry_point = {c.entry_point_W.x(), c.entry_point_W.y(), c.entry_point_W.z()};
  out.normal = {c.normal_W.x(), c.normal_W.y(), c.normal_W.z()};
  out.axis = {c.axis_W.x(), c.axis_W.y(), c.axis_W.z()};
  out.depth = c.depth_m;
  out.pose_sequence = m.sequence_number;
  out.pose_send_time_ns = m.send_time_ns;
  out.send_time_ns = core::MonotonicNs();
  return st;
}

}  // namespace hvt::vr
