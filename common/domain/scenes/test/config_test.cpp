#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "hvt/core/error.hpp"
#include "hvt/scenes/drilling.hpp"
#include "hvt/scenes/factory.hpp"

namespace hvt::scenes {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(SceneFactory, MakesEveryNamedSceneFromDefaults) {
  ASSERT_EQ(SceneNames().size(), 8u);
  for (const auto& name : SceneNames()) {
    auto scene = MakeScene(name, nlohmann::json(), DeviceLimits{});
    ASSERT_NE(scene, nullptr) << name;
    EXPECT_EQ(std::string(scene->Name()), name);
    EXPECT_NE(MakeScene(name, DefaultSceneConfig(name), DeviceLimits{}), nullptr) << name;
  }
}

TEST(SceneFactory, OnlyTwoUserScenesTakeAUser) {
  for (const auto& name : SceneNames()) {
    nlohmann::json j = DefaultSceneConfig(name);
    j["user"] = 2;
    if (IsTwoUserScene(name)) {
      EXPECT_NO_THROW(MakeScene(name, j, DeviceLimits{})) << name;
    } else {
      EXPECT_THROW(MakeScene(name, j, DeviceLimits{}), core::InputError) << name;
    }
  }
}

// The README's scene table has one row per registered scene, and --scene help names each.
TEST(SceneFactory, ReadmeAndHelpListEveryScene) {
  std::ifstream f(HVT_SCENES_README);
  ASSERT_TRUE(f) << HVT_SCENES_README;
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  for (const auto& name : SceneNames()) {
    if (name == "none") continue;  // free space: no row of its own
    EXPECT_NE(text.find("\n| `" + name + "` |"), std::string::npos)
        << "common/domain/scenes/README.md lacks the row of scene " << name;
    EXPECT_NE(SceneHelp().find("\n  " + name + " "), std::string::npos) << name;
  }
}

TEST(SceneFactory, UnknownNameListsTheAcceptedNames) {
  const std::string m = ErrorOf([] { MakeScene("drill", {}, DeviceLimits{}); });
  EXPECT_NE(m.find("unknown scene 'drill'"), std::string::npos) << m;
  for (const char* n : {"drilling", "buttons", "spring", "load", "wall", "box", "saw"}) {
    EXPECT_NE(m.find(n), std::string::npos) << m;
  }
}

TEST(SceneFactory, ShippedConfigFilesAreTheDefaults) {
  for (const auto& name : SceneNames()) {
    const std::string path = std::string(HVT_SCENES_CONFIG_DIR) + "/" + name + ".json";
    EXPECT_EQ(LoadSceneConfigFile(path), DefaultSceneConfig(name)) << path;
    EXPECT_NE(MakeSceneFromFile(name, path, DeviceLimits{}), nullptr);
  }
}

TEST(SceneConfig, RejectsUnknownKeysNamingFileAndKey) {
  const std::string path = WriteTemp("drill_typo.json", R"({"lamda": 5.67e-6})");
  const std::string m = ErrorOf([&] { MakeSceneFromFile("drilling", path, DeviceLimits{}); });
  EXPECT_NE(m.find(path), std::string::npos) << m;
  EXPECT_NE(m.find("unknown key 'lamda'"), std::string::npos) << m;
  EXPECT_NE(m.find("lambda"), std::string::npos) << m;  // the accepted keys are listed
}

TEST(SceneConfig, RejectsOutOfRangeValuesNamingFieldAndRange) {
  const std::string path = WriteTemp("buttons_bad.json", R"({"k_wall_Npm": -5})");
  const std::string m = ErrorOf([&] { MakeSceneFromFile("buttons", path, DeviceLimits{}); });
  EXPECT_NE(m.find(path), std::string::npos) << m;
  EXPECT_NE(m.find("'k_wall_Npm'"), std::string::npos) << m;
  EXPECT_NE(m.find("[0, 1e+07]"), std::string::npos) << m;
}

TEST(SceneConfig, EveryScenesRangesAreEnforced) {
  const std::pair<const char*, nlohmann::json> bad[] = {
      {"drilling", {{"lambda", -1.0}}}, {"drilling", {{"end_window_m", 0.5}}},
      {"buttons", {{"button", 0}}},     {"spring", {{"user", 3}}},
      {"load", {{"mu_mpsN", -0.1}}},    {"wall", {{"avatar_radius_m", 1.0}}},
      {"box", {{"nodes_per_side", 1}}}, {"saw", {{"nu", 0.5}}},
      {"saw", {{"elements_width", 0}}}, {"drilling", {{"acoustic_cue", 1}}},
      {"wall", {{"up_W", {0, 0}}}},     {"wall", {{"up_W", {0, 0, 0}}}},
  };
  for (const auto& [name, json] : bad) {
    const std::string key = json.begin().key();
    const std::string m = ErrorOf([&] { MakeScene(name, json, DeviceLimits{}, "x.json"); });
    EXPECT_NE(m.find("'" + key + "'"), std::string::npos) << name << ": " << m;
    EXPECT_NE(m.find("x.json"), std::string::npos) << m;
  }
}

TEST(SceneConfig, WrongTypesAndNonObjectsAreRejected) {
  EXPECT_NE(ErrorOf([] {
              MakeScene("drilling", {{"f_min_N", "37"}}, DeviceLimits{});
            }).find("must be a number"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              MakeScene("drilling", nlohmann::json::array(), DeviceLimits{});
            }).find("JSON object"),
            std::string::npos);
}

TEST(SceneConfig, MissingOrBrokenFilesNameThePath) {
  EXPECT_NE(ErrorOf([] {
              LoadSceneConfigFile("/nonexistent/scene.json");
            }).find("/nonexistent/scene.json"),
            std::string::npos);
  const std::string path = WriteTemp("broken.json", "{\"lambda\": ");
  const std::string m = ErrorOf([&] { LoadSceneConfigFile(path); });
  EXPECT_NE(m.find(path), std::string::npos);
  EXPECT_NE(m.find("not valid JSON"), std::string::npos);
}

// Found by the scene-config fuzzer: a number that overflows a double escaped as
// nlohmann::json::out_of_range (exit 1 with a library message) instead of an InputError.
TEST(SceneConfig, NumberOverflowIsAnInputErrorNamingThePath) {
  const std::string path = WriteTemp("overflow.json", "{\"lambda\": 1e400}");
  const std::string m = ErrorOf([&] { LoadSceneConfigFile(path); });
  EXPECT_NE(m.find(path), std::string::npos) << m;
  EXPECT_NE(m.find("not valid JSON"), std::string::npos) << m;
  EXPECT_NE(ErrorOf([] { ParseSceneConfigText("[-1e999]", "s.json"); }).find("s.json"),
            std::string::npos);
}

TEST(SceneConfig, ParsedValuesOverrideDefaults) {
  const DrillingConfig c = ParseDrillingConfig({{"f_min_N", 40.0}, {"haptic_enhancement", true}});
  EXPECT_EQ(c.f_min_N, 40.0);
  EXPECT_TRUE(c.haptic_enhancement);
  EXPECT_EQ(c.f_max_N, 44.0);
  EXPECT_EQ(ToJson(c)["f_min_N"], 40.0);
}

TEST(DeviceLimits, InvalidLimitsAreRejected) {
  DeviceLimits d;
  d.haptic_rate_Hz = 0.0;
  const std::string m = ErrorOf([&] { MakeScene("drilling", {}, d); });
  EXPECT_NE(m.find("haptic_rate_Hz"), std::string::npos) << m;
}

TEST(SceneFactory, TraitsComeFromTheRegistryAndTheConfig) {
  for (const auto& name : SceneNames()) {
    const SceneTraits t = TraitsOf(name);
    EXPECT_EQ(t.two_user, IsTwoUserScene(name)) << name;
    EXPECT_NEAR(t.task_axis_W.norm(), 1.0, 1e-12) << name;
  }
  const SceneTraits d = TraitsOf("drilling");
  EXPECT_TRUE(d.plays_cues);
  EXPECT_TRUE(d.needs_contact);
  EXPECT_EQ(d.band_min_N, 37.0);  // thesis §2.4: correct thrust 37–44 N
  EXPECT_EQ(d.band_max_N, 44.0);
  EXPECT_EQ(d.time_limit_s, 60.0);
  EXPECT_NEAR(d.task_admittance_mps_per_N, 2 * 5.67e-6 * 40.5, 1e-12);  // ∂(Λf²)/∂f
  nlohmann::json c = DefaultSceneConfig("drilling");
  c["f_min_N"] = 30.0;
  EXPECT_EQ(TraitsOf("drilling", c).band_min_N, 30.0);
  EXPECT_TRUE(TraitsOf("spring").two_user);
  nlohmann::json s = DefaultSceneConfig("spring");
  s["user"] = 1;  // the node's role is not a scene parameter
  EXPECT_TRUE(TraitsOf("spring", s).two_user);
  EXPECT_FALSE(TraitsOf("none").needs_contact);
  EXPECT_THROW(MakeScene("none", nlohmann::json{{"k", 1}}, DeviceLimits{}), core::InputError);
}

}  // namespace
}  // namespace hvt::scenes
