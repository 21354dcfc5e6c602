#include <string>
#include <string_view>

#include "fuzz_entries.hpp"
#include "hvt/core/error.hpp"
#include "hvt/scenes/factory.hpp"
#include "scene_run.hpp"

namespace hvt::fuzz {

int FuzzSceneConfig(const uint8_t* data, std::size_t size) {
  if (size == 0) return 1;
  const auto& names = scenes::SceneNames();
  const std::string& name = names[data[0] % names.size()];
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  const scenes::DeviceLimits device;
  std::unique_ptr<scenes::Scene> scene;
  try {
    // The path of a config file: parse as LoadSceneConfigFile does, then build.
    const nlohmann::json config = scenes::ParseSceneConfigText(text, "fuzz.json");
    scene = scenes::MakeScene(name, config, device, "fuzz.json");
  } catch (const core::InputError&) {
    return 1;
  }
  HVT_DEMAND(scene != nullptr, "MakeScene returned no scene");
  HVT_DEMAND(name == scene->Name(), "MakeScene built another scene than asked for");
  RunSceneAndCheck(*scene, device);
  return 0;
}

}  // namespace hvt::fuzz
