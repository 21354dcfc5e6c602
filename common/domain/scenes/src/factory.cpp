#include "hvt/scenes/factory.hpp"

#include <algorithm>
#include <fstream>
#include <functional>
#include <sstream>

#include "hvt/core/error.hpp"
#include "hvt/core/input_file.hpp"
#include "hvt/scenes/deformable_box.hpp"
#include "hvt/scenes/drilling.hpp"
#include "hvt/scenes/free_space.hpp"
#include "hvt/scenes/push_button.hpp"
#include "hvt/scenes/saw_blade.hpp"
#include "hvt/scenes/two_user.hpp"
#include "hvt/scenes/wall.hpp"

namespace hvt::scenes {

namespace {

/// One row per scene: name, one-line description, factory, defaults, traits.
struct Entry {
  const char* name;
  const char* description;  ///< one line, for --scene help
  std::function<std::unique_ptr<Scene>(const nlohmann::json&, const DeviceLimits&,
                                       const std::string&)>
      make;
  std::function<nlohmann::json()> defaults;
  /// Traits from the entry's (parsed) config.
  std::function<SceneTraits(const nlohmann::json&)> traits;
};

SceneTraits Base(bool two_user, bool plays_cues, bool needs_contact, Eigen::Vector3d axis) {
  SceneTraits t;
  t.two_user = two_user;
  t.plays_cues = plays_cues;
  t.needs_contact = needs_contact;
  t.task_axis_W = axis;
  return t;
}

// One registration line per scene.
const std::vector<Entry>& Registry() {
  static const std::vector<Entry> r = {
      {"none", "free space: no force (the device hangs free)",
       [](const nlohmann::json& j, const DeviceLimits&, const std::string& s) {
         if (!j.is_null() && !(j.is_object() && j.empty())) {
           throw core::InputError((s.empty() ? std::string() : s + ": ") +
                                  "scene 'none' (free space) takes no parameters; accepted: {}");
         }
         return std::make_unique<FreeSpaceScene>();
       },
       [] { return nlohmann::json::object(); },
       [](const nlohmann::json&) { return Base(false, false, false, Eigen::Vector3d::UnitZ()); }},
      {"drilling",
       "bone drilling: v = Λ·f² along the drill axis in contact (thesis eq. 2.23, 2.32)",
       [](const nlohmann::json& j, const DeviceLimits& d, const std::string& s) {
         return std::make_unique<DrillingScene>(ParseDrillingConfig(j, s), d);
       },
       [] { return ToJson(DrillingConfig{}); },
       [](const nlohmann::json& j) {
         const DrillingConfig c = ParseDrillingConfig(j);
         SceneTraits t = Base(false, true, true, Eigen::Vector3d::UnitZ());
         t.band_min_N = c.f_min_N;
         t.band_max_N = c.f_max_N;
         t.time_limit_s = c.time_limit_s;
         t.task_admittance_mps_per_N = 2.0 * c.lambda * 0.5 * (c.f_min_N + c.f_max_N);
         return t;
       }},
      {"buttons", "layered push-buttons with blocking (thesis Table 2.5)",
       [](const nlohmann::json& j, const DeviceLimits& d, const std::string& s) {
         return std::make_unique<PushButtonScene>(ParsePushButtonConfig(j, s), d, s);
       },
       [] { return ToJson(PushButtonConfig{}); },
       [](const nlohmann::json&) { return Base(false, false, false, Eigen::Vector3d::UnitZ()); }},
      {"spring", "two users pull a spring between them (thesis App. B.4.1)",
       [](const nlohmann::json& j, const DeviceLimits& d, const std::string& s) {
         return std::make_unique<PullSpringScene>(ParsePullSpringConfig(j, s), d, s);
       },
       [] { return ToJson(PullSpringConfig{}); },
       [](const nlohmann::json& j) {
         return Base(true, false, false, ParsePullSpringConfig(j).axis_W);
       }},
      {"load", "two users carry a load, admittance (thesis App. B.4.2)",
       [](const nlohmann::json& j, const DeviceLimits& d, const std::string& s) {
         return std::make_unique<LoadTransportScene>(ParseLoadTransportConfig(j, s), d, s);
       },
       [] { return ToJson(LoadTransportConfig{}); },
       [](const nlohmann::json&) { return Base(true, false, false, Eigen::Vector3d::UnitX()); }},
      {"wall", "a stiff wall on a stair profile (thesis eq. B.1)",
       [](const nlohmann::json& j, const DeviceLimits& d, const std::string& s) {
         return std::make_unique<WallScene>(ParseWallConfig(j, s), d, s);
       },
       [] { return ToJson(WallConfig{}); },
       [](const nlohmann::json&) { return Base(false, false, false, Eigen::Vector3d::UnitZ()); }},
      {"box", "a deformable mass-spring box surface (thesis eq. 2.5-2.6)",
       [](const nlohmann::json& j, const DeviceLimits& d, const std::string& s) {
         return std::make_unique<DeformableBoxScene>(ParseDeformableBoxConfig(j, s), d, s);
       },
       [] { return ToJson(DeformableBoxConfig{}); },
       [](const nlohmann::json&) { return Base(false, false, false, Eigen::Vector3d::UnitZ()); }},
      {"saw", "a saw blade deformed by plane-stress FEM (thesis eq. 2.7-2.19, App. B.1)",
       [](const nlohmann::json& j, const DeviceLimits& d, const std::string& s) {
         return std::make_unique<SawBladeScene>(ParseSawBladeConfig(j, s), d, s);
       },
       [] { return ToJson(SawBladeConfig{}); },
       [](const nlohmann::json&) { return Base(false, false, true, Eigen::Vector3d::UnitZ()); }},
  };
  return r;
}

const Entry& Find(const std::string& name, const std::string& source) {
  for (const auto& e : Registry()) {
    if (name == e.name) return e;
  }
  std::string list;
  for (const auto& e : Registry()) list += (list.empty() ? "" : ", ") + std::string(e.name);
  throw core::InputError((source.empty() ? std::string() : source + ": ") + "unknown scene '" +
                         name + "'; accepted: " + list);
}

}  // namespace

const std::vector<std::string>& SceneNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& e : Registry()) n.emplace_back(e.name);
    return n;
  }();
  return names;
}

std::string SceneHelp() {
  std::size_t width = 0;
  for (const auto& e : Registry()) width = std::max(width, std::string(e.name).size());
  std::string out;
  for (const auto& e : Registry()) {
    out += "\n  " + std::string(e.name) + std::string(width + 2 - std::string(e.name).size(), ' ') +
           e.description;
  }
  return out;
}

std::unique_ptr<Scene> MakeScene(const std::string& name, const nlohmann::json& config,
                                 const DeviceLimits& device, const std::string& source) {
  return Find(name, source).make(config, device, source);
}

nlohmann::json ParseSceneConfigText(std::string_view text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.begin(), text.end(), nullptr, true,
                              /*ignore_comments=*/false);
  } catch (const nlohmann::json::exception& e) {
    // parse_error, and out_of_range for a number that overflows a double (1e400).
    throw core::InputError(source + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) {
    throw core::InputError(source +
                           ": a scene config must be a JSON object {\"field\": value, …}, "
                           "got " +
                           std::string(j.type_name()));
  }
  return j;
}

nlohmann::json LoadSceneConfigFile(const std::string& path) {
  return ParseSceneConfigText(core::ReadTextFile(path, "scene config file"), path);
}

std::unique_ptr<Scene> MakeSceneFromFile(const std::string& name, const std::string& path,
                                         const DeviceLimits& device) {
  return MakeScene(name, LoadSceneConfigFile(path), device, path);
}

bool IsTwoUserScene(const std::string& name) noexcept {
  for (const auto& e : Registry()) {
    if (name == e.name) return e.traits(nlohmann::json()).two_user;
  }
  return false;
}

SceneTraits TraitsOf(const std::string& name, const nlohmann::json& config) {
  nlohmann::json c = config;
  if (c.is_object()) c.erase("user");  // the node's role, not a scene parameter
  return Find(name, "").traits(c.is_object() && c.empty() ? nlohmann::json() : c);
}

nlohmann::json DefaultSceneConfig(const std::string& name) { return Find(name, "").defaults(); }

}  // namespace hvt::scenes
