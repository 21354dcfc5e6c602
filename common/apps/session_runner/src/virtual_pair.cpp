#include "hvt/session_runner/virtual_pair.hpp"

#include <mutex>

#include "hvt/collision/generated_meshes.hpp"
#include "hvt/vr/vr_server_app.hpp"

namespace hvt::session_runner {

std::pair<haptic_node::HapticNodeConfig, haptic_node::HapticNodeConfig> PairConfigs(
    const PairSpec& p) {
  haptic_node::HapticNodeConfig s;
  s.user = "student";
  s.peer = "trainer";
  s.scene = "drilling";
  s.sound = "off";
  s.quiet = true;
  s.publish = "inline";  // the in-process bus delivers on the writing thread: deterministic
  s.warmup_ticks = 1000000;
  s.seed = p.seed * 1000 + static_cast<uint64_t>(p.index);
  s.strategy = "control";
  s.session = true;
  s.scene_config = p.scene_config;
  s.op = "population:seed=" + std::to_string(p.seed) + ",index=" + std::to_string(p.index) +
         (p.learner.empty() ? "" : ",learner=" + p.learner);
  haptic_node::HapticNodeConfig t = s;
  t.user = "trainer";
  t.peer = "student";
  t.role = "trainer";
  t.seed = s.seed + 500000;
  if (p.model_trainer) {
    t.trainer_model = p.trainer_model;
    t.reference = p.trainer_reference;
    t.accept_non_passive = p.accept_non_passive;
    t.op.clear();
  } else {
    t.op = "trainer:seed=" + std::to_string(p.seed * 7919 + static_cast<uint64_t>(p.index));
  }
  return {s, t};
}

std::shared_ptr<const collision::CollisionWorld> DrillingWorld() {
  static std::mutex mu;
  static std::shared_ptr<const collision::CollisionWorld> world;
  std::lock_guard<std::mutex> lock(mu);
  if (!world) world = vr::MakeDrillingWorld(collision::MakeSkullMesh(), collision::MakeDrillMesh());
  return world;
}

std::unique_ptr<transport::Participant> InProcessParticipant(int domain) {
  transport::TransportConfig tc;
  tc.vendor = transport::Vendor::kInProcess;
  tc.domain_id = domain;
  return transport::CreateParticipant(tc);
}

core::TrainingCommandMsg MakeCommand(core::CommandKind kind, uint32_t trial,
                                     const std::string& strategy) {
  core::TrainingCommandMsg m;
  m.kind = kind;
  m.trial = trial;
  core::SetText(m.strategy, strategy);
  return m;
}

}  // namespace hvt::session_runner
