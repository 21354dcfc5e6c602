#include "hvt/cli/cli.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "hvt/cli/json_config.hpp"

namespace hvt::cli {
namespace {

struct Settings {
  std::string user = "anna";
  double duration = 0.0;
  int payload = 0;
  bool quiet = false;
  std::vector<std::string> params;
};

void AddFlags(CLI::App& app, Settings& s) {
  app.add_option("--user", s.user)->check(UserName());
  app.add_option("--duration", s.duration)->check(DurationSeconds(0.01));
  app.add_option("--payload", s.payload)->check(IntRange(0, 4096));
  app.add_flag("--quiet", s.quiet);
  app.add_option("--param", s.params);
}

const std::vector<ConfigKey> kKeys = {{"user", "user"},
                                      {"duration", "duration"},
                                      {"payload", "payload"},
                                      {"quiet", "quiet"},
                                      {"params", "param"}};

std::string Refusal(const nlohmann::json& j) {
  Settings s;
  CLI::App app;
  AddFlags(app, s);
  try {
    ApplyJsonConfig(app, j, "node.json", kKeys);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(JsonConfig, SetsEveryKindOfOptionThroughTheFlags) {
  Settings s;
  CLI::App app;
  AddFlags(app, s);
  ApplyJsonConfig(app,
                  {{"user", "bob"},
                   {"duration", 2.5},
                   {"payload", 16},
                   {"quiet", true},
                   {"params", {"a=1", "b=2"}}},
                  "node.json", kKeys);
  EXPECT_EQ(s.user, "bob");
  EXPECT_EQ(s.duration, 2.5);
  EXPECT_EQ(s.payload, 16);
  EXPECT_TRUE(s.quiet);
  EXPECT_EQ(s.params, (std::vector<std::string>{"a=1", "b=2"}));
}

TEST(JsonConfig, FalseLeavesAFlagOff) {
  Settings s;
  CLI::App app;
  AddFlags(app, s);
  ApplyJsonConfig(app, {{"quiet", false}}, "node.json", kKeys);
  EXPECT_FALSE(s.quiet);
}

TEST(JsonConfig, ValuesGoThroughTheFlagsValidatorsNamingFileAndKey) {
  for (const nlohmann::json& bad :
       {nlohmann::json{{"duration", -5}}, nlohmann::json{{"duration", 1e300}}}) {
    const std::string m = Refusal(bad);
    EXPECT_NE(m.find("node.json: key 'duration'"), std::string::npos) << m;
  }
  EXPECT_NE(Refusal({{"payload", 5000}}).find("key 'payload'"), std::string::npos);
  EXPECT_NE(Refusal({{"payload", 2.5}}).find("key 'payload'"), std::string::npos);
  EXPECT_NE(Refusal({{"user", "tr\xc3\xa4"}}).find("key 'user'"), std::string::npos);
}

TEST(JsonConfig, RefusesUnknownKeysAndWrongJsonTypes) {
  EXPECT_NE(Refusal({{"colour", "red"}}).find("key 'colour' is unknown; accepted: user"),
            std::string::npos);
  EXPECT_NE(Refusal({{"quiet", 1}}).find("expected true or false"), std::string::npos);
  EXPECT_NE(Refusal({{"user", {{"a", 1}}}}).find("expected a string or a number"),
            std::string::npos);
  EXPECT_NE(Refusal(nlohmann::json::array()).find("expected a JSON object"), std::string::npos);
}

TEST(JsonConfig, ParseJsonObjectNamesTheSourceAndShowsNoRawBytes) {
  try {
    ParseJsonObject("{\"a\": \xff}", "node.json");
    FAIL();
  } catch (const core::InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("node.json: not valid JSON", 0), 0u) << m;
    for (char c : m) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << m;
  }
}

std::string Check(const CLI::Validator& v, std::string in) { return v(in); }

TEST(Validators, UserName) {
  EXPECT_EQ(Check(UserName(), "student_2"), "");
  EXPECT_NE(Check(UserName(), ""), "");
  EXPECT_EQ(Check(UserName(true), ""), "");
  EXPECT_NE(Check(UserName(), "a\xff"), "");
}

TEST(Validators, Ipv4AddressRefusesWhatInetPtonRefuses) {
  EXPECT_EQ(Check(Ipv4Address(), "127.0.0.1"), "");
  EXPECT_EQ(Check(Ipv4Address(), "0.0.0.0"), "");
  EXPECT_NE(Check(Ipv4Address(), "999.1.1.1"), "");
  EXPECT_NE(Check(Ipv4Address(), "localhost"), "");
}

TEST(Validators, NonNegativeIntegerRefusesASign) {
  EXPECT_EQ(Check(NonNegativeInteger(), "18"), "");
  EXPECT_NE(Check(NonNegativeInteger(), "-5"), "");
  EXPECT_NE(Check(NonNegativeInteger(), "5x"), "");
}

TEST(Validators, IntRange) {
  EXPECT_EQ(Check(IntRange(1, 1000), "1"), "");
  EXPECT_NE(Check(IntRange(1, 1000), "0"), "");
  EXPECT_NE(Check(IntRange(1, 1000), "2.5"), "");
  EXPECT_NE(Check(IntRange(1, 1000), "99999999999999999999"), "");
}

}  // namespace
}  // namespace hvt::cli
