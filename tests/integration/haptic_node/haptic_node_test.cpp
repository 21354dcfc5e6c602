// Multi-process integration tests of haptic_node on loopback: the real binary, real DDS,
// across the vendor matrix, plus its command-line errors and its signal handling.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../record_table.hpp"
#include "hvt/proc/process.hpp"

namespace {

using nlohmann::json;

std::string Node() { return HVT_HAPTIC_NODE; }

std::string TempPath(const std::string& leaf) {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/hvt_haptic_node_test.XXXXXX";
    return std::string(mkdtemp(tmpl));
  }();
  return dir + "/" + leaf;
}

int RunAndCapture(const std::vector<std::string>& args, std::string& output, double timeout = 20) {
  const std::string log = TempPath("run.log");
  hvt::proc::Child c = hvt::proc::Spawn(args, log);
  const int rc = hvt::proc::WaitFor(c, timeout);
  output = hvt::proc::ReadFile(log);
  return rc;
}

struct VendorPair {
  const char* trainer;
  const char* student;
};

void PrintTo(const VendorPair& v, std::ostream* os) { *os << v.trainer << "_" << v.student; }

class HapticPair : public ::testing::TestWithParam<VendorPair> {};

TEST_P(HapticPair, ExchangeStateDirectlyWithoutLossRejectionOrLoopAllocation) {
  const VendorPair v = GetParam();
  const int domain = 150 + static_cast<int>(getpid() % 40);
  const std::string tj = TempPath(std::string("t_") + v.trainer + v.student + ".json");
  const std::string sj = TempPath(std::string("s_") + v.trainer + v.student + ".json");
  auto args = [&](const char* user, const char* role, const char* peer, const char* dds,
                  const std::string& out) {
    return std::vector<std::string>{Node(), "--user", user, "--role", role, "--peer", peer, "--dds",
                                    dds, "--duration", "3", "--domain", std::to_string(domain),
                                    "--stats-json", out,
                                    // armed after discovery: Cyclone allocates in the first
                                    // write after each new match (README "The 1 kHz thread")
                                    "--warmup-ticks", "1500", "--quiet"};
  };
  hvt::proc::Child t =
      hvt::proc::Spawn(args("trainer", "trainer", "student", v.trainer, tj), TempPath("t.log"));
  hvt::proc::Child s =
      hvt::proc::Spawn(args("student", "student", "trainer", v.student, sj), TempPath("s.log"));
  ASSERT_EQ(hvt::proc::WaitFor(t, 30), 0) << hvt::proc::ReadFile(TempPath("t.log"));
  ASSERT_EQ(hvt::proc::WaitFor(s, 30), 0) << hvt::proc::ReadFile(TempPath("s.log"));
  for (const std::string& f : {tj, sj}) {
    const json j = json::parse(hvt::proc::ReadFile(f));
    SCOPED_TRACE(f);
    EXPECT_EQ(j["ticks"].get<uint64_t>(), 3000u);
    // How long discovery takes depends on the machine's load, so no count of samples is
    // asserted; what the transport guarantees once matched is that the samples keep coming
    // (gaps in the peer's sequence numbers counted as lost) and are all accepted.
    const uint64_t received = j["received"].get<uint64_t>();
    EXPECT_GT(received, 0u);
    EXPECT_LE(j["lost"].get<uint64_t>() * 100, received) << "more than 1 % lost on loopback";
    EXPECT_EQ(j["rejected_total"].get<uint64_t>(), 0u);
    EXPECT_EQ(j["loop_allocations"].get<uint64_t>(), 0u) << "the 1 kHz thread allocated";
    EXPECT_GT(j["fresh"].get<uint64_t>(), 0u);
    // Both vendors' state writers are real-time safe: the loop writes inline.
    EXPECT_EQ(j["publish"].get<std::string>(), "inline") << j.value("publish_writer", "");
  }
}

INSTANTIATE_TEST_SUITE_P(
    VendorMatrix, HapticPair,
    ::testing::Values(VendorPair{"fastdds", "fastdds"}, VendorPair{"cyclonedds", "cyclonedds"},
                      VendorPair{"fastdds", "cyclonedds"}, VendorPair{"cyclonedds", "fastdds"}),
    [](const auto& info) { return std::string(info.param.trainer) + "_" + info.param.student; });

struct BadArgs {
  const char* name;
  std::vector<std::string> args;
  const char* must_mention;
};

void PrintTo(const BadArgs& b, std::ostream* os) { *os << b.name; }

class HapticNodeUsage : public ::testing::TestWithParam<BadArgs> {};

TEST_P(HapticNodeUsage, RejectsWithOneLineAndExitCode2) {
  std::vector<std::string> a = {Node()};
  a.insert(a.end(), GetParam().args.begin(), GetParam().args.end());
  std::string out;
  EXPECT_EQ(RunAndCapture(a, out), 2) << out;
  EXPECT_NE(out.find(GetParam().must_mention), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

INSTANTIATE_TEST_SUITE_P(
    Errors, HapticNodeUsage,
    ::testing::Values(
        BadArgs{"UnknownFlag",
                {"--user", "a", "--role", "student", "--peer", "b", "--bogus"},
                "--bogus"},
        BadArgs{"BadVendor",
                {"--user", "a", "--role", "student", "--peer", "b", "--dds", "opensplice"},
                "fastdds"},
        BadArgs{"BadRole", {"--user", "a", "--role", "teacher", "--peer", "b"}, "trainer"},
        BadArgs{"MissingPeer", {"--user", "a", "--role", "student", "--strategy", "fvl"}, "--peer"},
        BadArgs{"MissingUser", {"--role", "student", "--peer", "b"}, "--user"},
        BadArgs{"UnknownStrategy",
                {"--user", "a", "--role", "student", "--peer", "b", "--strategy", "teleport"},
                "fvl_model"},
        BadArgs{"UnknownParameter",
                {"--user", "a", "--role", "student", "--peer", "b", "--param", "warp=1"},
                "f_tol_N"},
        BadArgs{"ParameterOutOfRange",
                {"--user", "a", "--role", "student", "--peer", "b", "--param", "f_tol_N=-3"},
                "f_tol_N"},
        BadArgs{"ModelForAStudent",
                {"--user", "a", "--role", "student", "--peer", "b", "--trainer-model",
                 HVT_TESTDATA "/nonexistent_model.json"},
                "--role trainer"},
        BadArgs{"ModelMissingFile",
                {"--user", "a", "--role", "trainer", "--peer", "b", "--trainer-model",
                 "/nonexistent_model.json"},
                "/nonexistent_model.json"},
        BadArgs{
            "ConfigUnknownKey", {"--config", HVT_TESTDATA "/node_unknown_key.json"}, "'colour'"},
        BadArgs{"SamePeer", {"--user", "a", "--role", "student", "--peer", "a"}, "--peer"},
        BadArgs{
            "LongName", {"--user", "abcdefghijklmnopq", "--role", "student", "--peer", "b"}, "15"},
        BadArgs{"BadOperator",
                {"--user", "a", "--role", "student", "--peer", "b", "--operator", "dance"},
                "idle, sine"},
        BadArgs{"BadRate",
                {"--user", "a", "--role", "student", "--peer", "b", "--rate", "0"},
                "--rate"},
        BadArgs{"UnknownScene",
                {"--user", "a", "--role", "student", "--peer", "b", "--scene", "ski"},
                "drilling"},
        BadArgs{"SceneUnknownKey",
                {"--user", "a", "--role", "student", "--peer", "b", "--scene", "drilling",
                 "--scene-config", HVT_TESTDATA "/drilling_unknown_key.json"},
                "'colour'"},
        BadArgs{"SceneOutOfRange",
                {"--user", "a", "--role", "student", "--peer", "b", "--scene", "drilling",
                 "--scene-config", HVT_TESTDATA "/drilling_out_of_range.json"},
                "'lambda'"},
        BadArgs{"SceneMalformed",
                {"--user", "a", "--role", "student", "--peer", "b", "--scene", "drilling",
                 "--scene-config", HVT_TESTDATA "/drilling_malformed.json"},
                "drilling_malformed.json"},
        BadArgs{"SceneMissingFile",
                {"--user", "a", "--role", "student", "--peer", "b", "--scene", "drilling",
                 "--scene-config", "/nonexistent.json"},
                "/nonexistent.json"},
        BadArgs{"SceneUnstable",
                {"--user", "a", "--role", "student", "--peer", "b", "--scene", "buttons",
                 "--scene-config", HVT_TESTDATA "/buttons_unstable.json"},
                "Colgate"},
        BadArgs{"SceneConfigArray",
                {"--user", "a", "--role", "student", "--peer", "b", "--scene", "spring",
                 "--scene-config", HVT_TESTDATA "/scene_array.json"},
                "JSON object"},
        BadArgs{"SceneConfigString",
                {"--user", "a", "--role", "student", "--peer", "b", "--scene", "drilling",
                 "--scene-config", HVT_TESTDATA "/scene_string.json"},
                "JSON object"},
        BadArgs{"DurationNaN",
                {"--user", "a", "--role", "student", "--peer", "b", "--duration", "nan"},
                "--duration"},
        BadArgs{"DurationInf",
                {"--user", "a", "--role", "student", "--peer", "b", "--duration", "inf"},
                "--duration"},
        BadArgs{"DurationOverflow",
                {"--user", "a", "--role", "student", "--peer", "b", "--duration", "1e300"},
                "--duration"},
        BadArgs{"DurationTiny",
                {"--user", "a", "--role", "student", "--peer", "b", "--duration", "0.0001"},
                "--duration"},
        BadArgs{"DurationNegative",
                {"--user", "a", "--role", "student", "--peer", "b", "--duration", "-1"},
                "--duration"},
        BadArgs{"RateNaN",
                {"--user", "a", "--role", "student", "--peer", "b", "--rate", "nan"},
                "--rate"},
        BadArgs{"PeerTimeoutNaN",
                {"--user", "a", "--role", "student", "--peer", "b", "--peer-timeout", "nan"},
                "--peer-timeout"},
        BadArgs{"ContactTimeoutZero",
                {"--user", "a", "--role", "student", "--peer", "b", "--contact-timeout", "0"},
                "--contact-timeout"},
        BadArgs{"CpuBeyondMachine",
                {"--user", "a", "--role", "student", "--peer", "b", "--rt", "--cpu", "4096"},
                "does not exist"},
        BadArgs{"StatsUnwritable",
                {"--user", "a", "--role", "student", "--peer", "b", "--duration", "5",
                 "--stats-json", "/nonexistent-dir/s.json"},
                "--stats-json"},
        BadArgs{"UserInvalidUtf8",
                {"--user", "tr\xff", "--role", "student", "--peer", "b"},
                "not a user name"},
        BadArgs{"UserWithSpace", {"--user", "a b", "--role", "student", "--peer", "b"}, "--user"},
        BadArgs{"PeerWithQuote", {"--user", "a", "--role", "student", "--peer", "b\""}, "--peer"},
        BadArgs{"SeedNegative",
                {"--user", "a", "--role", "student", "--peer", "b", "--seed", "-5"},
                "--seed"},
        BadArgs{
            "OperatorForceBeyondAHand",
            {"--user", "a", "--role", "student", "--peer", "b", "--operator", "force:force=1e9"},
            "beyond what a hand can push"},
        BadArgs{"ConfigDurationNegative",
                {"--config", HVT_TESTDATA "/node_duration_negative.json"},
                "key 'duration'"},
        BadArgs{"ConfigDurationHuge",
                {"--config", HVT_TESTDATA "/node_duration_huge.json"},
                "key 'duration'"},
        BadArgs{
            "ConfigRateAsText", {"--config", HVT_TESTDATA "/node_rate_text.json"}, "key 'rate'"},
        BadArgs{"ConfigIsADirectory", {"--config", HVT_TESTDATA}, "is a directory"},
        BadArgs{"ConfigIsBinary", {"--config", HVT_HAPTIC_NODE}, "is not a text file"},
        BadArgs{"ConfigMissing", {"--config", "/nonexistent/node.json"}, "/nonexistent/node.json"},
        BadArgs{"ReferenceIsBinary",
                {"--user", "a", "--role", "trainer", "--peer", "b", "--trainer-model",
                 HVT_MODELS_DIR "/drilling_trainer.json", "--reference", HVT_HAPTIC_NODE},
                "is not a text file"},
        BadArgs{"RecordUnwritable",
                {"--user", "a", "--role", "student", "--peer", "b", "--duration", "5", "--record",
                 "/nonexistent-dir/r.csv"},
                "--record"}),
    [](const auto& info) { return std::string(info.param.name); });

struct TwinVendors {
  const char* first;
  const char* second;
};
void PrintTo(const TwinVendors& v, std::ostream* os) { *os << v.first << "_" << v.second; }

class Twins : public ::testing::TestWithParam<TwinVendors> {};

// Two nodes started under the same --user hear each other (each only reads its peer's state
// partition, so this is the presence partition): each prints one line, and from the tick it
// knows, renders no coupling (peer_gain 0) while the twin is live; the peer refuses both.
TEST_P(Twins, BothStopCouplingAndSayItOnceWhileThePeerRefusesBoth) {
  const TwinVendors v = GetParam();
  const int domain = 100 + static_cast<int>(getpid() % 40);
  const std::string tag = std::string(v.first) + "_" + v.second;
  auto node = [&](const char* user, const char* role, const char* peer, const char* dds,
                  const std::string& leaf) {
    return std::vector<std::string>{Node(),
                                    "--user",
                                    user,
                                    "--role",
                                    role,
                                    "--peer",
                                    peer,
                                    "--dds",
                                    dds,
                                    "--domain",
                                    std::to_string(domain),
                                    "--duration",
                                    "5",
                                    "--stats-json",
                                    TempPath(leaf + ".json"),
                                    "--record",
                                    TempPath(leaf + ".csv")};
  };
  hvt::proc::Child s = hvt::proc::Spawn(node("student", "student", "trainer", v.first, "s" + tag),
                                        TempPath("s" + tag + ".log"));
  hvt::proc::Child a = hvt::proc::Spawn(node("trainer", "trainer", "student", v.first, "a" + tag),
                                        TempPath("a" + tag + ".log"));
  hvt::proc::Child b = hvt::proc::Spawn(node("trainer", "trainer", "student", v.second, "b" + tag),
                                        TempPath("b" + tag + ".log"));
  for (auto* c : {&s, &a, &b}) ASSERT_EQ(hvt::proc::WaitFor(*c, 40), 0);
  const json js = json::parse(hvt::proc::ReadFile(TempPath("s" + tag + ".json")));
  EXPECT_GT(js["peer_duplicates"].get<uint64_t>(), 0u) << "the student refuses both";
  for (const std::string& twin : {"a" + tag, "b" + tag}) {
    SCOPED_TRACE(twin);
    const std::string out = hvt::proc::ReadFile(TempPath(twin + ".log"));
    const std::string said = "another node is live as user 'trainer'";
    ASSERT_NE(out.find(said), std::string::npos) << out;
    EXPECT_EQ(out.find(said), out.rfind(said)) << "said once: " << out;
    const json j = json::parse(hvt::proc::ReadFile(TempPath(twin + ".json")));
    EXPECT_GT(j["name_clashes"].get<uint64_t>(), 0u);
    // t of the clash line, in the record's t_s (no trial runs: time since the loop started).
    const auto at = out.rfind("t=", out.find(said));
    ASSERT_NE(at, std::string::npos) << out;
    const double t_clash = std::strtod(out.c_str() + at + 2, nullptr);
    const hvt::testing::Table rec = hvt::testing::ReadCsv(TempPath(twin + ".csv"));
    ASSERT_FALSE(rec.rows.empty());
    const double t_end = rec.at(rec.rows.size() - 1, "t_s");
    // The other twin may stop up to the hold (1 s) earlier and the coupling then comes back.
    ASSERT_LT(t_clash + 0.05, t_end - 1.0) << "the twins met too late to check: " << out;
    std::size_t checked = 0;
    for (std::size_t i = 0; i < rec.rows.size(); ++i) {
      const double t = rec.at(i, "t_s");
      if (t < t_clash + 0.05 || t > t_end - 1.0) continue;  // ramped out within 30 ms
      ASSERT_EQ(rec.at(i, "peer_gain"), 0.0) << "coupling rendered at t=" << t;
      ++checked;
    }
    EXPECT_GT(checked, 100u);
  }
}

INSTANTIATE_TEST_SUITE_P(VendorMatrix, Twins,
                         ::testing::Values(TwinVendors{"fastdds", "fastdds"},
                                           TwinVendors{"cyclonedds", "cyclonedds"},
                                           TwinVendors{"fastdds", "cyclonedds"}),
                         [](const auto& info) {
                           return std::string(info.param.first) + "_" + info.param.second;
                         });

TEST(HapticNode, HelpExplainsAndExitsZero) {
  std::string out;
  EXPECT_EQ(RunAndCapture({Node(), "--help"}, out), 0);
  EXPECT_NE(out.find("--operator"), std::string::npos);
  EXPECT_NE(out.find("--rt"), std::string::npos);
}

// A writer that is not real-time safe (here: Cyclone's real-time path switched off, as a
// Cyclone version other than the pinned one builds it) is never called from the loop: the
// node says so in one line and publishes through the hand-off thread, still allocation-free.
TEST(HapticNode, FallsBackToThePublisherThreadInOneLineWhenTheWriterIsNotRealtimeSafe) {
  const std::string stats = TempPath("fallback.json"), log = TempPath("fallback.log");
  hvt::proc::Child c = hvt::proc::Spawn(
      {Node(), "--user", "solo", "--role", "student", "--peer", "nobody", "--dds", "cyclonedds",
       "--domain", "202", "--duration", "1", "--stats-json", stats, "--quiet"},
      log, {"HVT_CYCLONE_RT=off"});
  ASSERT_EQ(hvt::proc::WaitFor(c, 30), 0) << hvt::proc::ReadFile(log);
  const std::string out = hvt::proc::ReadFile(log);
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_NE(out.find("hand-off thread"), std::string::npos) << out;
  const json j = json::parse(hvt::proc::ReadFile(stats));
  EXPECT_EQ(j["publish"].get<std::string>(), "thread");
  EXPECT_EQ(j["loop_allocations"].get<uint64_t>(), 0u);
}

TEST(HapticNode, StopsCleanlyOnSigtermWithStatsAndRecord) {
  const std::string stats = TempPath("sigterm.json"), rec = TempPath("sigterm.csv");
  const std::string log = TempPath("sigterm.log");
  hvt::proc::Child c =
      hvt::proc::Spawn({Node(), "--user", "solo", "--role", "student", "--peer", "nobody",
                        "--domain", "201", "--stats-json", stats, "--record", rec},
                       log);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(c.pid, SIGTERM);
  ASSERT_EQ(hvt::proc::WaitFor(c, 10), 0) << hvt::proc::ReadFile(log);
  const json j = json::parse(hvt::proc::ReadFile(stats));
  EXPECT_GT(j["ticks"].get<uint64_t>(), 0u);  // how many depends on the start-up time
  EXPECT_NE(hvt::proc::ReadFile(log).find("one-way latency"), std::string::npos);
  std::ifstream f(rec);
  std::string header, line;
  std::getline(f, header);
  EXPECT_EQ(header.rfind("t_ns,seq,x", 0), 0u);
  uint64_t rows = 0;
  while (std::getline(f, line)) ++rows;
  EXPECT_EQ(rows, j["ticks"].get<uint64_t>());
}

}  // namespace
