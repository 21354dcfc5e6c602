// The console and a protocol in-process: a trial started by hand is stopped before the
// protocol's own trials, and `start`/`stop` are refused while the protocol runs them.
#include "console_app.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <sstream>
#include <thread>

#include "hvt/transport/transport.hpp"

namespace hvt::console {
namespace {

std::unique_ptr<transport::Participant> InProcess(const std::string& name) {
  transport::TransportConfig c;
  c.vendor = transport::Vendor::kInProcess;
  c.participant_name = name;
  return transport::CreateParticipant(c);
}

ConsoleCommand Line(const std::string& line) {
  std::string e;
  const auto c = ParseLine(line, e);
  EXPECT_TRUE(c.has_value()) << line << ": " << e;
  return c.value_or(ConsoleCommand{});
}

TEST(ConsoleApp, AProtocolStopsTheTrialStartedByHandAndOwnsStartAndStop) {
  auto console_p = InProcess("console");
  auto node_p = InProcess("student");
  transport::QueueReader<core::TrainingCommandMsg> commands(*node_p,
                                                            transport::kTrainingCommandTopic);
  std::ostringstream out;
  ConsoleConfig cfg;
  ConsoleApp app(cfg, *console_p, out);

  ASSERT_EQ(app.Execute(Line("start")), "");
  auto m = commands.Pop(std::chrono::seconds(2));
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->kind, core::CommandKind::kStartTrial);
  EXPECT_EQ(m->trial, 1u);

  // No student node here: the runner waits for one, and the protocol counts as running.
  ASSERT_EQ(app.Execute(Line("protocol multi-user fvl 1")), "");
  m = commands.Pop(std::chrono::seconds(2));
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->kind, core::CommandKind::kStopTrial) << "the open trial is stopped first";
  EXPECT_EQ(m->trial, 1u);
  EXPECT_NE(out.str().find("trial 1 stopped: the protocol runs its own trials"), std::string::npos)
      << out.str();
  ASSERT_TRUE(app.Protocol().running);

  for (const char* line : {"start", "stop"}) {
    const std::string why = app.Execute(Line(line));
    EXPECT_NE(why.find("a protocol is running"), std::string::npos) << line << ": " << why;
  }
  EXPECT_FALSE(commands.TryPop().has_value()) << "a refused command was sent";

  // end_protocol ends it while the runner still waits for the student, not after its timeout.
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(app.Execute(Line("end_protocol")), "");
  while (app.Protocol().running &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_FALSE(app.Protocol().running);
  EXPECT_EQ(app.Protocol().reason, "ended by the trainer");

  // With the protocol over, the trainer drives the trials again.
  ASSERT_EQ(app.Execute(Line("stop")), "");
  m = commands.Pop(std::chrono::seconds(2));
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->kind, core::CommandKind::kStopTrial);
}

}  // namespace
}  // namespace hvt::console
