// The haptic_node app wired in-process: config from JSON and flags, two nodes on the
// in-process transport, TrainingCommand through the control path, bad input.
#include "hvt/haptic_node/haptic_node_app.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "hvt/core/error.hpp"
#include "hvt/training/strategy.hpp"

namespace hvt::haptic_node {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

std::unique_ptr<transport::Participant> InProcess(const std::string& name) {
  transport::TransportConfig c;
  c.vendor = transport::Vendor::kInProcess;
  c.participant_name = name;
  return transport::CreateParticipant(c);
}

core::TrainingCommandMsg Command(core::CommandKind kind, uint64_t seq) {
  core::TrainingCommandMsg m;
  m.kind = kind;
  m.sequence_number = seq;
  return m;
}

TEST(HapticNodeConfig, JsonRefusesUnknownKeysAndRoundTrips) {
  HapticNodeConfig c;
  ApplyConfigJson({{"user", "anna"}, {"strategy", "fvl"}, {"rate", 500.0}}, "node.json", c);
  EXPECT_EQ(c.user, "anna");
  EXPECT_EQ(c.strategy, "fvl");
  EXPECT_EQ(c.rate, 500.0);
  HapticNodeConfig d;
  ApplyConfigJson(ToJson(c), "again", d);
  EXPECT_EQ(ToJson(d), ToJson(c));
  const std::string m = ErrorOf([] {
    HapticNodeConfig x;
    ApplyConfigJson({{"usr", "anna"}}, "node.json", x);
  });
  EXPECT_NE(m.find("node.json: key 'usr' is unknown"), std::string::npos) << m;
  EXPECT_NE(m.find("user"), std::string::npos) << m;
  EXPECT_NE(ErrorOf([] {
              HapticNodeConfig x;
              ApplyConfigJson({{"rate", "fast"}}, "node.json", x);
            }).find("key 'rate'"),
            std::string::npos);
}

TEST(HapticNodeConfig, JsonValuesPassTheFlagsOwnChecks) {
  for (const nlohmann::json& bad :
       {nlohmann::json{{"duration", -5}}, nlohmann::json{{"duration", 1e300}},
        nlohmann::json{{"rate", 0}}, nlohmann::json{{"peer_timeout_ms", 1e9}},
        nlohmann::json{{"user", "tr\xc3\xa4iner"}}, nlohmann::json{{"seed", -5}},
        nlohmann::json{{"tdpa", "maybe"}}, nlohmann::json{{"quiet", "yes"}}}) {
    const std::string m = ErrorOf([&] {
      HapticNodeConfig x;
      ApplyConfigJson(bad, "node.json", x);
    });
    EXPECT_NE(m.find("node.json: key '" + bad.begin().key() + "'"), std::string::npos)
        << bad.dump() << ": " << m;
  }
}

TEST(HapticNodeConfig, ParamsAreNameValuePairsWithinRange) {
  EXPECT_THROW(ParseParams({"f_tol_N"}), core::InputError);
  EXPECT_THROW(ParseParams({"f_tol_N=abc"}), core::InputError);
  EXPECT_THROW(ParseParams({"no_such=1"}), core::InputError);
  EXPECT_THROW(ParseParams({"f_tol_N=-1"}), core::InputError);
  EXPECT_EQ(ParseParams({"f_tol_N=4"}).f_tol_N, 4.0);
}

TEST(HapticNodeConfig, VirtualCouplingIsOnOrKeyValuePairsWithinRange) {
  const scenes::CoupledProxyConfig on = ParseVirtualCoupling("on");
  EXPECT_EQ(on.coupling.k_Npm, scenes::CoupledProxyConfig{}.coupling.k_Npm);
  const scenes::CoupledProxyConfig c = ParseVirtualCoupling("k=5000,m=2.5");
  EXPECT_EQ(c.coupling.k_Npm, 5000.0);
  EXPECT_EQ(c.proxy_mass_kg, 2.5);
  EXPECT_EQ(c.coupling.b_Nspm, scenes::CoupledProxyConfig{}.coupling.b_Nspm);
  EXPECT_NE(ErrorOf([] { ParseVirtualCoupling("stiff"); }).find("off, on, or k=K,b=B,m=M"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseVirtualCoupling("k=fast"); }).find("'fast' is not a number"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseVirtualCoupling("m=0"); }).find("proxy_mass_kg"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseVirtualCoupling("k=-1"); }).find("k_Npm"), std::string::npos);
}

TEST(HapticNodeApp, RefusesAMultiUserStrategyWithoutAPeerAndAModelForAStudent) {
  cli::TransportOptions net;
  auto part = InProcess("t");
  HapticNodeConfig c;
  c.user = "solo";
  c.strategy = "fvl";
  EXPECT_NE(ErrorOf([&] { HapticNodeApp a(c, net, part.get(), nullptr); }).find("needs --peer"),
            std::string::npos);
  c.strategy = "control";
  c.trainer_model = "model.json";
  EXPECT_NE(ErrorOf([&] { HapticNodeApp a(c, net, part.get(), nullptr); }).find("--role trainer"),
            std::string::npos);
}

TEST(HapticNodeApp, TwoNodesRunATrialAndSwitchStrategyThroughTrainingCommand) {
  cli::TransportOptions net;
  auto part_s = InProcess("student");
  auto part_t = InProcess("trainer");
  HapticNodeConfig s;
  s.user = "stud";
  s.peer = "trai";
  s.op = "idle";
  s.duration = 1.5;
  s.warmup_ticks = 100;
  HapticNodeConfig t = s;
  t.user = "trai";
  t.peer = "stud";
  t.role = "trainer";
  HapticNodeApp student(s, net, part_s.get(), nullptr);
  HapticNodeApp trainer(t, net, part_t.get(), nullptr);
  student.Start();
  trainer.Start();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  auto start = Command(core::CommandKind::kStartTrial, 1);
  start.trial = 1;
  EXPECT_EQ(student.control().Apply(start), "");
  auto again = start;
  again.sequence_number = 2;
  EXPECT_NE(student.control().Apply(again), "");  // a trial number that does not advance
  auto sw = Command(core::CommandKind::kSetStrategy, 3);
  core::SetText(sw.strategy, "fvl");
  EXPECT_EQ(student.control().Apply(sw), "");
  auto bad = Command(core::CommandKind::kSetStrategy, 4);
  core::SetText(bad.strategy, "teleport");
  EXPECT_NE(student.control().Apply(bad).find("accepted"), std::string::npos);
  auto par = Command(core::CommandKind::kSetParameter, 5);
  core::SetText(par.parameter, "f_tol_N");
  par.value = 1e9;
  EXPECT_NE(student.control().Apply(par), "");
  auto other = Command(core::CommandKind::kSetStrategy, 6);
  core::SetText(other.strategy, "hvo");
  core::SetText(other.target_user, "somebody");
  EXPECT_EQ(student.control().Apply(other), "");  // not for this user: ignored
  const nlohmann::json js = student.Finish();
  trainer.Finish();
  EXPECT_EQ(js["training"]["strategy"], "fvl");
  EXPECT_EQ(js["training"]["trial"], 1);
  EXPECT_EQ(js["training"]["strategy_switches"], 1);
  EXPECT_EQ(js["training"]["commands_refused"], 3);
  EXPECT_GT(js["received"].get<uint64_t>(), 500u);
  ASSERT_FALSE(js["loop_allocations"].is_null());
  EXPECT_EQ(js["loop_allocations"].get<uint64_t>(), 0u);
}

// --kinematics: a display mounted turned 90° about z. The person pushes along the display's x;
// the loop, its record and its published state see the motion along the scene's y.
TEST(HapticNodeApp, TheVirtualCouplingChecksTheSceneOnTheProxyAndItselfOnTheDisplay) {
  // A 1e7 N/m wall at 500 Hz needs b_md > 1e7 * 0.002 / 2 = 10 000 Ns/m (eq. 2.20): too stiff
  // for the simulated display (6 000 Ns/m) and for the default 1 kg proxy (2*m/T = 1 000);
  // a 30 kg proxy (30 000) renders it, the display then feeling only the coupling.
  const std::string cfg = ::testing::TempDir() + "/stiff_wall.json";
  std::ofstream(cfg) << R"({"k_s_Npm": 1e7, "b_s_Nspm": 0})";
  cli::TransportOptions net;
  auto part = InProcess("coupled");
  HapticNodeConfig c;
  c.user = "coupled";
  c.scene = "wall";
  c.scene_config = cfg;
  c.rate = 500.0;
  c.duration = 0.1;
  c.sound = "off";
  auto error = [&](const std::string& coupling) {
    c.virtual_coupling = coupling;
    return ErrorOf([&] { HapticNodeApp a(c, net, part.get(), nullptr); });
  };
  const std::string off = error("off");
  EXPECT_NE(off.find("eq. 2.20"), std::string::npos) << off;
  EXPECT_NE(off.find("k_s_Npm"), std::string::npos) << off;
  EXPECT_EQ(off.find("--virtual-coupling"), std::string::npos) << off;
  const std::string on = error("on");
  EXPECT_NE(on.find("b_md = 1000 Ns/m"), std::string::npos) << on;
  EXPECT_NE(on.find("the scene touches the proxy, m = 1 kg"), std::string::npos) << on;
  EXPECT_EQ(error("m=30"), "");
  // The coupling itself on the display: 1e7 N/m at 500 Hz is as unstable there as the wall.
  const std::string stiff = error("k=1e7,m=30");
  EXPECT_NE(stiff.find("virtual coupling: unstable"), std::string::npos) << stiff;
  EXPECT_NE(stiff.find("field 'k'"), std::string::npos) << stiff;
}

TEST(HapticNodeApp, AMountedDisplayMovesTheToolInTheScenesFrame) {
  const std::string dir = ::testing::TempDir();
  const std::string kin = dir + "/kinematics_test.json", rec = dir + "/kinematics_test.csv";
  std::ofstream(kin) << R"({"mount_rpy_deg": [0, 0, 90]})";
  cli::TransportOptions net;
  auto part = InProcess("mounted");
  HapticNodeConfig c;
  c.user = "mounted";
  c.op = "force:force=10,axis=x,ramp=0.1";
  c.duration = 1.0;
  c.warmup_ticks = 100;
  c.kinematics = kin;
  c.record = rec;
  c.sound = "off";
  {
    HapticNodeApp app(c, net, part.get(), nullptr);
    app.Start();
    const nlohmann::json js = app.Finish();
    EXPECT_EQ(js["loop_allocations"].get<uint64_t>(), 0u);
  }
  std::ifstream f(rec);
  std::string header, line, last;
  std::getline(f, header);
  ASSERT_EQ(header.rfind("t_ns,seq,x,y,z,", 0), 0u) << header;
  while (std::getline(f, line)) last = line;
  ASSERT_FALSE(last.empty()) << "no rows in " << rec;
  std::vector<double> v;
  std::stringstream ss(last);
  for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::stod(cell));
  const double x = v[2], y = v[3], fx = v[8], fy = v[9];
  EXPECT_GT(y, 0.01) << "the tool did not move along the scene's y";
  EXPECT_LT(std::abs(x), 1e-3 * std::abs(y)) << x;
  EXPECT_NEAR(fy, 10.0, 0.5);  // the person's 10 N along the display's x, seen as the scene's y
  EXPECT_LT(std::abs(fx), 0.05 * std::abs(fy));  // the sensor's noise only

  c.kinematics = dir + "/missing_kinematics.json";
  EXPECT_NE(ErrorOf([&] {
              HapticNodeApp bad(c, net, part.get(), nullptr);
            }).find("--kinematics: cannot read"),
            std::string::npos);
}

}  // namespace
}  // namespace hvt::haptic_node
