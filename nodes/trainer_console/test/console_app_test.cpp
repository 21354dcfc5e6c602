// The console in-process: a `start` waits (bounded) for its users and for every present
// user's tool to be out of contact and at rest, or is refused in one line; a trial started by
// hand is stopped before a protocol's own trials, and `start`/`stop` are refused while the
// protocol runs them.
#include "console_app.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <sstream>
#include <thread>

#include "hvt/core/clock.hpp"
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

/// A user's node as the console sees it: HapticState every 2 ms with the scene state and
/// the tool's velocity the test sets.
class FakeNode {
 public:
  FakeNode(transport::Participant& p, const std::string& user) : user_(user) {
    transport::EndpointOptions o;
    o.partitions = {transport::StatePartition(user)};
    states_ = std::make_unique<transport::Writer<core::HapticStateMsg>>(
        p, transport::kHapticStateTopic, o);
    thread_ = std::thread([this] {
      uint64_t seq = 0;
      while (!stop_) {
        core::HapticStateMsg m{};
        core::SetText(m.user_name, user_);
        m.sequence_number = ++seq;
        m.send_time_ns = core::MonotonicNs();
        m.scene_state = scene_state.load();
        m.linear_velocity = {0.0, 0.0, speed_mps.load()};
        EXPECT_TRUE(states_->Write(m));
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    });
  }
  ~FakeNode() {
    stop_ = true;
    thread_.join();
  }
  std::atomic<unsigned> scene_state{0};
  std::atomic<double> speed_mps{0.0};

 private:
  std::string user_;
  std::unique_ptr<transport::Writer<core::HapticStateMsg>> states_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

ConsoleConfig Quick(double start_wait_s, double rest_wait_s) {
  ConsoleConfig c;
  c.start_wait_s = start_wait_s;
  c.gate.timeout_s = rest_wait_s;
  return c;
}

TEST(ConsoleApp, AStartBeforeItsUserIsPresentWaitsForHimAndThenStarts) {
  auto console_p = InProcess("console");
  auto node_p = InProcess("student");
  transport::QueueReader<core::TrainingCommandMsg> commands(*node_p,
                                                            transport::kTrainingCommandTopic);
  std::ostringstream out;
  ConsoleApp app(Quick(20.0, 20.0), *console_p, out);
  auto started =
      std::async(std::launch::async, [&] { return app.Execute(Line("start 1 student")); });
  // Nothing leaves while the student is absent.
  EXPECT_FALSE(commands.Pop(std::chrono::milliseconds(500)).has_value());
  EXPECT_EQ(started.wait_for(std::chrono::seconds(0)), std::future_status::timeout);
  FakeNode student(*node_p, "student");  // arrives late, at rest out of contact
  ASSERT_EQ(started.get(), "");
  const auto m = commands.Pop(std::chrono::seconds(2));
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->kind, core::CommandKind::kStartTrial);
  EXPECT_EQ(m->trial, 1u);
  EXPECT_NE(out.str().find("start 1: waiting for 'student'"), std::string::npos) << out.str();
}

TEST(ConsoleApp, AStartWhoseUserNeverComesIsRefusedInOneLineNamingHim) {
  auto console_p = InProcess("console");
  auto node_p = InProcess("trainer");
  transport::QueueReader<core::TrainingCommandMsg> commands(*node_p,
                                                            transport::kTrainingCommandTopic);
  std::ostringstream out;
  ConsoleApp app(Quick(0.3, 5.0), *console_p, out);
  // Without a user named, a start waits for any one user: nobody here.
  EXPECT_EQ(app.Execute(Line("start")),
            "start 1: no HapticState from any user within 0.3 s (--start-wait)");
  FakeNode trainer(*node_p, "trainer");  // present; the student never comes
  const std::string why = app.Execute(Line("start 1 trainer student"));
  EXPECT_EQ(why, "start 1: no HapticState from 'student' within 0.3 s (--start-wait)");
  EXPECT_EQ(why.find('\n'), std::string::npos);
  EXPECT_FALSE(commands.Pop(std::chrono::milliseconds(200)).has_value()) << "a trial started";
}

TEST(ConsoleApp, AStartWaitsUntilEveryPresentToolIsOutOfContactAndAtRest) {
  auto console_p = InProcess("console");
  auto node_p = InProcess("nodes");
  transport::QueueReader<core::TrainingCommandMsg> commands(*node_p,
                                                            transport::kTrainingCommandTopic);
  std::ostringstream out;
  ConsoleApp app(Quick(5.0, 0.5), *console_p, out);
  FakeNode trainer(*node_p, "trainer");
  FakeNode student(*node_p, "student");
  student.scene_state = 2;  // still drilling
  std::string why = app.Execute(Line("start 1"));
  EXPECT_EQ(why,
            "start 1: 'student' is not out of contact and at rest after 0.5 s (--rest-wait): "
            "still in contact (scene state 2)");
  student.scene_state = 0;
  student.speed_mps = 0.02;  // withdrawing
  why = app.Execute(Line("start 1"));
  EXPECT_NE(why.find("'student' is not out of contact and at rest"), std::string::npos) << why;
  EXPECT_NE(why.find("moving at 20.0 mm/s"), std::string::npos) << why;
  EXPECT_FALSE(commands.Pop(std::chrono::milliseconds(100)).has_value()) << "a trial started";

  // He comes to rest while the start waits: the trial starts.
  ConsoleApp patient(Quick(5.0, 20.0), *console_p, out);
  auto started = std::async(std::launch::async, [&] { return patient.Execute(Line("start 1")); });
  EXPECT_FALSE(commands.Pop(std::chrono::milliseconds(400)).has_value());
  student.speed_mps = 0.001;
  ASSERT_EQ(started.get(), "");
  const auto m = commands.Pop(std::chrono::seconds(2));
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->kind, core::CommandKind::kStartTrial);
}

TEST(ConsoleApp, AProtocolStopsTheTrialStartedByHandAndOwnsStartAndStop) {
  auto console_p = InProcess("console");
  auto node_p = InProcess("student");
  transport::QueueReader<core::TrainingCommandMsg> commands(*node_p,
                                                            transport::kTrainingCommandTopic);
  std::ostringstream out;
  ConsoleConfig cfg;
  ConsoleApp app(cfg, *console_p, out);
  auto student = std::make_unique<FakeNode>(*node_p, "student");

  ASSERT_EQ(app.Execute(Line("start")), "");
  auto m = commands.Pop(std::chrono::seconds(2));
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->kind, core::CommandKind::kStartTrial);
  EXPECT_EQ(m->trial, 1u);

  // No student node here: the runner waits for one, and the protocol counts as running.
  student.reset();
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
