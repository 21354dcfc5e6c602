#include "hvt/scenes/factory.hpp"

#include <fstream>
#include <functional>
#include <sstream>

#include "hvt/core/error.hpp"
#include "hvt/scenes/deformable_box.hpp"
#include "hvt/scenes/drilling.hpp"
#include "hvt/scenes/push_button.hpp"
#include "hvt/scenes/saw_blade.hpp"
#include "hvt/scenes/two_user.hpp"
#include "hvt/scenes/wall.hpp"

namespace hvt::scenes {

namespace {

struct Entry {
  const char* name;
  std::function<std::unique_ptr<Scene>(const nlohmann::json&, const DeviceLimits&,
                                       const std::string&)>
      make;
  std::function<nlohmann::json()> defaults;
};

// One registration line per scene.
const std::vector<Entry>& Registry() {
  static const std::vector<Entry> r = {
      {"drilling",
       [](const nlohmann::json& j, const DeviceLimits& d, const std::string& s) {
         return std::make_unique<DrillingScene>(ParseDrillingConfig(j, s), d);
       },
       [] { return ToJson(DrillingConfig{}); }},
      {"buttons",
       [](const nlohmann::json& j, const DeviceLimits& d, const std::string& s) {
         return std::make_unique<PushButtonScene>(ParsePushButtonConfig(j, s), d, s);
       },
       [] { return ToJson(PushButtonConfig{}); }},
      {"spring",
       [](const nlohmann::json& j, const DeviceLimits& d, const std::string& s) {
         return std::make_unique<PullSpringScene>(ParsePullSpringConfig(j, s), d, s);
       },
       [] { return ToJson(PullSpringConfig{}); }},
      {"load",
       [](const nlohmann::json& j, const DeviceLimits& d, const std::string& s) {
         return std::make_unique<LoadTransportScene>(ParseLoadTransportConfig(j, s), d, s);
       },
       [] { return ToJson(LoadTransportConfig{}); }},
      {"wall",
       [](const nlohmann::json& j, const DeviceLimits& d, const std::string& s) {
         return std::make_unique<WallScene>(ParseWallConfig(j, s), d, s);
       },
       [] { return ToJson(WallConfig{}); }},
      {"box",
       [](const nlohmann::json& j, const DeviceLimits& d, const std::string& s) {
         return std::make_unique<DeformableBoxScene>(ParseDeformableBoxConfig(j, s), d, s);
       },
       [] { return ToJson(DeformableBoxConfig{}); }},
      {"saw",
       [](const nlohmann::json& j, const DeviceLimits& d, const std::string& s) {
         return std::make_unique<SawBladeScene>(ParseSawBladeConfig(j, s), d, s);
       },
       [] { return ToJson(SawBladeConfig{}); }},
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
  std::ifstream f(path, std::ios::binary);
  if (!f) throw core::InputError(path + ": cannot open scene config file");
  std::ostringstream text;
  text << f.rdbuf();
  return ParseSceneConfigText(text.str(), path);
}

std::unique_ptr<Scene> MakeSceneFromFile(const std::string& name, const std::string& path,
                                         const DeviceLimits& device) {
  return MakeScene(name, LoadSceneConfigFile(path), device, path);
}

bool IsTwoUserScene(const std::string& name) noexcept { return name == "spring" || name == "load"; }

nlohmann::json DefaultSceneConfig(const std::string& name) { return Find(name, "").defaults(); }

}  // namespace hvt::scenes
