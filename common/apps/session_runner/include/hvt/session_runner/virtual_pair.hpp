#pragma once
/// The pieces of an in-process trainer–student pair that the in-silico study (study.hpp) and
/// the strategy-switch harness (test/switch_harness.hpp) share: the two haptic nodes'
/// configurations, the drilling world of the collision server, the in-process bus and the
/// TrainingCommand both nodes apply. The two nodes are the product's HapticNodeApp objects
/// (hvt/haptic_node/haptic_node_app.hpp), ticked by hand on a virtual clock.

#include <cstdint>
#include <memory>
#include <string>
#include <utility>

#include "hvt/collision/collision_world.hpp"
#include "hvt/core/messages.hpp"
#include "hvt/haptic_node/haptic_node_app.hpp"
#include "hvt/transport/transport.hpp"

namespace hvt::session_runner {

/// Who the pair is: simulated student `index` of the population drawn with `seed`, and a
/// simulated trainer or the identified trainer model.
struct PairSpec {
  uint64_t seed = 1;
  int index = 0;
  std::string learner;         ///< the students' learning model ("" = the population's default)
  std::string scene_config;    ///< the drilling scene's config file ("" = its defaults)
  bool model_trainer = false;  ///< the trainer model drives the trainer's display
  std::string trainer_model, trainer_reference;  ///< its JSON and reference CSV
  bool accept_non_passive = true;
};

/// The student's and the trainer's haptic node configuration (student first): drilling, no
/// sound, publishing inline (the in-process bus delivers on the writing thread:
/// deterministic), session mode, both on the control strategy.
[[nodiscard]] std::pair<haptic_node::HapticNodeConfig, haptic_node::HapticNodeConfig> PairConfigs(
    const PairSpec& p);

/// The drilling world of the collision server (skull and drill), built once per process.
[[nodiscard]] std::shared_ptr<const collision::CollisionWorld> DrillingWorld();

/// A participant on the in-process bus `domain` (separate domains keep pairs apart).
[[nodiscard]] std::unique_ptr<transport::Participant> InProcessParticipant(int domain);

/// The TrainingCommand of `kind` for trial `trial` with `strategy`.
[[nodiscard]] core::TrainingCommandMsg MakeCommand(core::CommandKind kind, uint32_t trial,
                                                   const std::string& strategy);

}  // namespace hvt::session_runner
