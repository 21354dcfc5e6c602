#include "console_commands.hpp"

#include <gtest/gtest.h>

namespace hvt::console {
namespace {

using K = ConsoleCommand::Kind;

ConsoleCommand Ok(const std::string& line) {
  std::string e;
  const auto c = ParseLine(line, e);
  EXPECT_TRUE(c.has_value()) << line << ": " << e;
  return c.value_or(ConsoleCommand{});
}

std::string Refused(const std::string& line) {
  std::string e;
  EXPECT_FALSE(ParseLine(line, e).has_value()) << line;
  return e;
}

TEST(ConsoleCommands, ParsesEveryCommand) {
  EXPECT_EQ(Ok("").kind, K::kNone);
  EXPECT_EQ(Ok("# a comment").kind, K::kNone);
  EXPECT_EQ(Ok("start").trial, 0u);
  EXPECT_EQ(Ok("start 7").trial, 7u);
  EXPECT_EQ(Ok("start 7 trainer student").users, (std::vector<std::string>{"trainer", "student"}));
  EXPECT_EQ(Ok("start student").trial, 0u);
  EXPECT_EQ(Ok("start student").users, std::vector<std::string>{"student"});
  EXPECT_EQ(Ok("stop").kind, K::kStop);
  const auto s = Ok("strategy fvl_model student");
  EXPECT_EQ(s.kind, K::kStrategy);
  EXPECT_EQ(s.name, "fvl_model");
  EXPECT_EQ(s.user, "student");
  const auto p = Ok("param f_tol_N 4.5");
  EXPECT_EQ(p.kind, K::kParam);
  EXPECT_EQ(p.value, 4.5);
  EXPECT_EQ(p.user, "");
  EXPECT_EQ(Ok("cue larger").cue, 1u);
  EXPECT_EQ(Ok("cue much_less anna").cue, 4u);
  EXPECT_EQ(Ok("cue 2").cue, 2u);
  EXPECT_EQ(Ok("wait 0.5").value, 0.5);
  const auto w = Ok("wait_event sim_stop 30");
  EXPECT_EQ(w.event, core::TrialEventKind::kSimStop);
  EXPECT_EQ(w.value, 30.0);
  EXPECT_EQ(w.user, "");
  const auto wu = Ok("wait_event sim_stop 40 student");
  EXPECT_EQ(wu.user, "student");
  EXPECT_EQ(Ok("shutdown").kind, K::kShutdown);
  EXPECT_EQ(Ok("shutdown trainer").user, "trainer");
  const auto pr = Ok("protocol multi-user fvl 3");
  EXPECT_EQ(pr.kind, K::kProtocol);
  EXPECT_EQ(pr.name, "multi-user");
  EXPECT_EQ(pr.strategy, "fvl");
  EXPECT_EQ(pr.trial, 3u);
  EXPECT_EQ(Ok("protocol trainer-model").strategy, "");
  EXPECT_EQ(Ok("protocol control").trial, 0u);
  EXPECT_EQ(Ok("end_protocol").kind, K::kEndProtocol);
  EXPECT_EQ(Ok("status").kind, K::kStatus);
  EXPECT_EQ(Ok("quit").kind, K::kQuit);
}

TEST(ConsoleCommands, RefusesWithTheAcceptedValues) {
  EXPECT_NE(Refused("teleport").find("accepted: start"), std::string::npos);
  EXPECT_NE(Refused("strategy warp").find("fvl_model"), std::string::npos);
  EXPECT_NE(Refused("param f_tol_N -3").find("f_tol_N"), std::string::npos);
  EXPECT_NE(Refused("param f_tol_N abc").find("not a number"), std::string::npos);
  EXPECT_NE(Refused("param f_tol_N nan").find("not a number"), std::string::npos);
  EXPECT_NE(Refused("param nosuch 1").find("nosuch"), std::string::npos);
  EXPECT_NE(Refused("cue louder").find("much_larger"), std::string::npos);
  EXPECT_NE(Refused("start 0").find("≥ 1"), std::string::npos);
  EXPECT_NE(Refused("start 1.5").find("whole"), std::string::npos);
  EXPECT_NE(Refused("start 2x").find("whole"), std::string::npos);
  EXPECT_NE(Refused("start 1 b@d").find("'b@d' is not a user name"), std::string::npos);
  EXPECT_NE(Refused("wait -1").find("wait SECONDS"), std::string::npos);
  EXPECT_NE(Refused("wait_event explode").find("sim_stop"), std::string::npos);
  EXPECT_NE(Refused("wait_event sim_stop 4 student extra").find("usage"), std::string::npos);
  EXPECT_NE(Refused("shutdown abcdefghijklmnopqrstu").find("usage"), std::string::npos);
  EXPECT_NE(Refused("strategy fvl abcdefghijklmnopqrstu").find("usage"), std::string::npos);
  EXPECT_NE(Refused("stop now").find("no argument"), std::string::npos);
  EXPECT_NE(Refused("protocol marathon").find("multi-user"), std::string::npos);
  EXPECT_NE(Refused("protocol control warp").find("fvl_model"), std::string::npos);
  EXPECT_NE(Refused("protocol control fvl 55").find("1 to 54"), std::string::npos);
  EXPECT_NE(Refused("protocol").find("usage"), std::string::npos);
  EXPECT_NE(Refused("end_protocol now").find("no argument"), std::string::npos);
}

TEST(ConsoleCommands, EventNamesRoundTrip) {
  for (uint32_t k = 0; k <= static_cast<uint32_t>(core::TrialEventKind::kModelPlay); ++k) {
    const auto kind = static_cast<core::TrialEventKind>(k);
    EXPECT_EQ(EventByName(EventName(kind)), kind) << k;
  }
}

}  // namespace
}  // namespace hvt::console
