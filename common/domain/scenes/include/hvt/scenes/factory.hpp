#pragma once
/// Scenes by name (plug-ins by name). Construction time only: allocates and throws.
///
///   auto json  = hvt::scenes::LoadSceneConfigFile("common/domain/scenes/config/drilling.json");
///   auto scene = hvt::scenes::MakeScene("drilling", json, hvt::scenes::DeviceLimits{}, path);
///
/// Every scene is one row of the registry in factory.cpp (name, description, factory,
/// defaults, traits): SceneNames(), SceneHelp(), MakeScene, TraitsOf and the shipped
/// config/<name>.json (a test) come from it.

#include <Eigen/Core>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "hvt/scenes/device_limits.hpp"
#include "hvt/scenes/scene.hpp"

namespace hvt::scenes {

/// The accepted scene names, in a fixed order.
const std::vector<std::string>& SceneNames();
/// "  name  description" lines of every scene, for --scene help.
std::string SceneHelp();

/// Builds scene `name` from its JSON config (an object of that scene's `…Config` fields;
/// missing keys keep their defaults, `null` = all defaults). `source` (a file name, may be
/// empty) prefixes every error message. Throws core::InputError for an unknown name (listing
/// the accepted names), unknown keys, out-of-range values, and configurations that fail the
/// Colgate check on `device`.
std::unique_ptr<Scene> MakeScene(const std::string& name, const nlohmann::json& config,
                                 const DeviceLimits& device, const std::string& source = "");

/// Parses the text of a scene config (what LoadSceneConfigFile does after reading the file).
/// Throws core::InputError prefixed with `source` when it is not valid JSON (with the parser's
/// position) or holds a number that overflows a double.
nlohmann::json ParseSceneConfigText(std::string_view text, const std::string& source);

/// Reads and parses a JSON file. Throws core::InputError naming the path when it cannot be
/// read or is not valid JSON (with the parser's position).
nlohmann::json LoadSceneConfigFile(const std::string& path);

/// LoadSceneConfigFile + MakeScene with the path in every error message.
std::unique_ptr<Scene> MakeSceneFromFile(const std::string& name, const std::string& path,
                                         const DeviceLimits& device);

/// What the rest of the system needs to know about a scene, so no scene name is spelled in a
/// node's main.
struct SceneTraits {
  bool two_user = false;       ///< rendered for two users; its config takes "user": 1 | 2
  bool plays_cues = false;     ///< drives acoustic cues (SceneOutput::cue)
  bool needs_contact = false;  ///< needs Contacts from vr_server
  /// Direction along which the task force counts positive (drilling: the drill axis, z).
  Eigen::Vector3d task_axis_W = Eigen::Vector3d::UnitZ();
  double band_min_N = 0.0;  ///< correct task-force band [N]; both 0 = the scene has none
  double band_max_N = 0.0;
  double time_limit_s = 0.0;  ///< trial time limit [s]; 0 = none
  /// Admittance scenes: ∂v/∂f of the task law at the band centre [m/(s·N)] (drilling:
  /// 2Λ·f, eq. 2.23). A strategy's velocity correction Δv is felt on the hand as the force
  /// Δv / this (the force the person would have had to add for the same feed); 0 = none.
  double task_admittance_mps_per_N = 0.0;
};

/// The traits of scene `name` with `config` (its JSON; null = defaults; "user" is ignored).
/// Throws core::InputError for an unknown name or an invalid config.
SceneTraits TraitsOf(const std::string& name, const nlohmann::json& config = nlohmann::json());

/// True for the scenes rendered for two users ("spring", "load"): their config takes
/// `"user": 1 | 2`, which the node sets from its role; every other scene rejects that key.
bool IsTwoUserScene(const std::string& name) noexcept;

/// The defaults of scene `name` as JSON (what config/<name>.json contains). Throws
/// core::InputError for an unknown name.
nlohmann::json DefaultSceneConfig(const std::string& name);

}  // namespace hvt::scenes
