// Multi-process integration tests of DDS Security on loopback (docs/security.md,
// docs/architecture.md "Topics and QoS"): keys from launch-scripts/security-setup in a temp folder,
// real processes (secure_probe, which takes the nodes' own --secure path, and haptic_node), counted
// per sender name so that other DDS traffic on the host cannot change the verdict. Domain ids
// 205-229 are this file's.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hvt/proc/process.hpp"

namespace {

using nlohmann::json;

// Keys, certificates and logs of this test process; removed at exit unless a test failed.
struct TempFolder {
  std::string path;
  TempFolder() {
    char tmpl[] = "/tmp/hvt_security_test.XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempFolder() {
    if (::testing::UnitTest::GetInstance()->Passed()) {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  }
};

std::string TempDir() {
  static const TempFolder dir;
  return dir.path;
}

bool HaveOpenssl() { return std::system("command -v openssl >/dev/null 2>&1") == 0; }

// Runs the launch script once per folder; returns its output on failure ("" on success).
std::string RunSetup(const std::string& dir, const std::vector<std::string>& names) {
  std::vector<std::string> argv = {HVT_SECURITY_SETUP, dir};
  argv.insert(argv.end(), names.begin(), names.end());
  const std::string log = dir + ".setup.log";
  hvt::proc::Child c = hvt::proc::Spawn(argv, log);
  const int rc = hvt::proc::WaitFor(c, 60);
  return rc == 0 ? ""
                 : "security-setup exit " + std::to_string(rc) + ": " + hvt::proc::ReadFile(log);
}

// The shared keys: one CA pair, identities alice and bob (the secure pair) and carol.
const std::string& Keys() {
  static const std::string dir = TempDir() + "/keys";
  static const std::string error = RunSetup(dir, {"alice", "bob", "carol"});
  if (!error.empty()) ADD_FAILURE() << error;
  return dir;
}

// A second, unrelated set of CAs: "rogue" is authenticated by a CA nobody else trusts.
const std::string& RogueKeys() {
  static const std::string dir = TempDir() + "/rogue";
  static const std::string error = RunSetup(dir, {"rogue"});
  if (!error.empty()) ADD_FAILURE() << error;
  return dir;
}

int Domain(int offset) { return 205 + static_cast<int>((getpid() + offset) % 25); }

struct Probe {
  std::string name;
  hvt::proc::Child child;
  std::string log;
};

Probe Start(const std::string& name, const std::string& vendor, int domain,
            const std::string& secure_dir, double duration_s = 5) {
  std::vector<std::string> argv = {HVT_SECURE_PROBE,
                                   "--name",
                                   name,
                                   "--dds",
                                   vendor,
                                   "--domain",
                                   std::to_string(domain),
                                   "--duration",
                                   std::to_string(duration_s)};
  if (!secure_dir.empty()) argv.insert(argv.end(), {"--secure", secure_dir});
  Probe p{name, {}, TempDir() + "/" + name + "_" + std::to_string(domain) + ".log"};
  p.child = hvt::proc::Spawn(argv, p.log);
  return p;
}

// Waits for the probe and returns its "received" map (sender name → samples).
std::map<std::string, uint64_t> Finish(Probe& p) {
  const int rc = hvt::proc::WaitFor(p.child, 60);
  const std::string out = hvt::proc::ReadFile(p.log);
  EXPECT_EQ(rc, 0) << p.name << ": " << out;
  std::map<std::string, uint64_t> received;
  const auto brace = out.rfind("{\"name\"");
  if (brace == std::string::npos) {
    ADD_FAILURE() << p.name << " printed no result: " << out;
    return received;
  }
  const json j = json::parse(out.substr(brace, out.find('\n', brace) - brace));
  for (const auto& [sender, n] : j.at("received").items()) received[sender] = n.get<uint64_t>();
  return received;
}

// The probe's "refused_samples" (samples its backend refused: writer may not publish as the
// user they name); call after Finish.
uint64_t Refused(const Probe& p) {
  const std::string out = hvt::proc::ReadFile(p.log);
  const auto brace = out.rfind("{\"name\"");
  if (brace == std::string::npos) return 0;
  const json j = json::parse(out.substr(brace, out.find('\n', brace) - brace));
  return j.at("refused_samples").get<uint64_t>();
}

uint64_t From(const std::map<std::string, uint64_t>& r, const std::string& sender) {
  const auto it = r.find(sender);
  return it == r.end() ? 0 : it->second;
}

class Security : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!HaveOpenssl()) GTEST_SKIP() << "openssl is not installed (launch-scripts/setup)";
  }
};

struct Vendors {
  const char* pair;      // vendor of the secure pair alice/bob
  const char* intruder;  // vendor of the participants without valid credentials
};
void PrintTo(const Vendors& v, std::ostream* os) { *os << v.pair << "_" << v.intruder; }

class SecurePair : public Security, public ::testing::WithParamInterface<const char*> {};

// ~5 s at 200 Hz each way; the handshake takes part of the first second.
TEST_P(SecurePair, SameVendorPairExchangesHapticState) {
  const int domain = Domain(0);
  Probe a = Start("alice", GetParam(), domain, Keys());
  Probe b = Start("bob", GetParam(), domain, Keys());
  const auto ra = Finish(a), rb = Finish(b);
  EXPECT_GT(From(ra, "bob"), 100u) << hvt::proc::ReadFile(a.log);
  EXPECT_GT(From(rb, "alice"), 100u) << hvt::proc::ReadFile(b.log);
}

std::vector<const char*> SameVendors() {
  std::vector<const char*> v;
  if (HVT_HAVE_FASTDDS_TESTS) v.push_back("fastdds");
  if (HVT_HAVE_CYCLONEDDS_TESTS) v.push_back("cyclonedds");
  return v;
}
INSTANTIATE_TEST_SUITE_P(Vendor, SecurePair, ::testing::ValuesIn(SameVendors()),
                         [](const auto& info) { return std::string(info.param); });

// A valid certificate of another identity cannot publish as a user: carol's identity posing
// as bob (--as bob) is refused by the permissions (hvt_haptic_state only in hvt.user.carol and
// hvt.presence.carol), and alice accepts 0 samples as bob, while carol's own state (the same
// certificate) reaches alice. Cyclone DDS enforces the partitions of a grant (it refuses the
// writer); Fast DDS 2.9.1 does not, and its backend refuses the samples on receipt instead.
struct Impostor {
  std::map<std::string, uint64_t> alice, carol;
  uint64_t alice_refused = 0;
  std::string alice_log, impostor_log;
};

Impostor RunImpostor(const char* vendor, int domain) {
  Probe a = Start("alice", vendor, domain, Keys());
  Probe c = Start("carol", vendor, domain, Keys());
  const std::vector<std::string> argv = {
      HVT_SECURE_PROBE,       "--name",     "carol", "--as",     "bob", "--dds", vendor, "--domain",
      std::to_string(domain), "--duration", "5",     "--secure", Keys()};
  Probe impostor{
      "carol_as_bob", {}, TempDir() + "/carol_as_bob_" + std::to_string(domain) + ".log"};
  impostor.child = hvt::proc::Spawn(argv, impostor.log);
  Impostor r;
  r.alice = Finish(a);
  r.carol = Finish(c);
  Finish(impostor);
  r.alice_refused = Refused(a);
  r.alice_log = hvt::proc::ReadFile(a.log);
  r.impostor_log = hvt::proc::ReadFile(impostor.log);
  return r;
}

TEST_F(Security, ValidIdentityCannotPublishAsAnotherUserCyclonedds) {
  if (!HVT_HAVE_CYCLONEDDS_TESTS) GTEST_SKIP() << "needs Cyclone DDS";
  const Impostor r = RunImpostor("cyclonedds", Domain(4));
  EXPECT_GT(From(r.alice, "carol"), 100u);
  EXPECT_GT(From(r.carol, "alice"), 100u);
  EXPECT_EQ(From(r.alice, "bob"), 0u) << r.impostor_log;
  EXPECT_NE(r.impostor_log.find("\"writer\":\"refused\""), std::string::npos) << r.impostor_log;
}

// Fast DDS 2.9.1's access control checks a writer's topic against the grant but not its
// partitions (Permissions::check_create_datawriter and check_remote_datawriter), so the
// impostor's writer is created and matched; the Fast DDS backend refuses its samples on receipt
// (their writer's participant authenticated as carol, they say bob), counts them and names the
// writer once. haptic_node itself refuses --secure-identity ≠ --user (HapticNodeSecureUsage).
TEST_F(Security, ValidIdentityCannotPublishAsAnotherUserFastdds) {
  if (!HVT_HAVE_FASTDDS_TESTS) GTEST_SKIP() << "needs Fast DDS";
  const Impostor r = RunImpostor("fastdds", Domain(5));
  EXPECT_GT(From(r.alice, "carol"), 100u);
  EXPECT_GT(From(r.carol, "alice"), 100u);
  EXPECT_EQ(From(r.alice, "bob"), 0u) << r.alice_log;
  EXPECT_NE(r.impostor_log.find("\"writer\":\"ok\""), std::string::npos) << r.impostor_log;
  // Refused by the check, not merely absent: the impostor's samples did reach alice.
  EXPECT_GT(r.alice_refused, 0u) << r.alice_log;
  const std::string line = "refusing hvt_haptic_state samples of writer ";
  std::size_t lines = 0;
  for (auto at = r.alice_log.find(line); at != std::string::npos;
       at = r.alice_log.find(line, at + 1)) {
    ++lines;
  }
  EXPECT_EQ(lines, 1u) << "one line per offending writer: " << r.alice_log;
  EXPECT_NE(r.alice_log.find("as user 'bob': its participant authenticated as identity 'carol'"),
            std::string::npos)
      << r.alice_log;
}

class Intruders : public Security, public ::testing::WithParamInterface<Vendors> {};

// eve and mallory run without --secure (they see each other, so they do work on the domain);
// rogue is authenticated by a foreign CA. None of them receives a sample of the secure pair,
// and the pair accepts none of theirs, while alice and bob exchange state throughout.
TEST_P(Intruders, CanNeitherReadNorWriteTheSecurePairsState) {
  const Vendors v = GetParam();
  const int domain = Domain(1);
  const std::string rogue_keys = RogueKeys();
  Probe a = Start("alice", v.pair, domain, Keys());
  Probe b = Start("bob", v.pair, domain, Keys());
  Probe e = Start("eve", v.intruder, domain, "");
  Probe m = Start("mallory", v.intruder, domain, "");
  Probe r = Start("rogue", v.intruder, domain, rogue_keys);
  const auto ra = Finish(a), rb = Finish(b), re = Finish(e), rm = Finish(m), rr = Finish(r);
  EXPECT_GT(From(ra, "bob"), 100u);
  EXPECT_GT(From(rb, "alice"), 100u);
  EXPECT_GT(From(re, "mallory"), 100u) << "the unauthenticated probes do not even see each other";
  for (const auto* got : {&re, &rm, &rr}) {
    EXPECT_EQ(From(*got, "alice"), 0u);
    EXPECT_EQ(From(*got, "bob"), 0u);
  }
  for (const auto* got : {&ra, &rb}) {
    EXPECT_EQ(From(*got, "eve"), 0u);
    EXPECT_EQ(From(*got, "mallory"), 0u);
    EXPECT_EQ(From(*got, "rogue"), 0u);
  }
}

std::vector<Vendors> IntruderMatrix() {
  std::vector<Vendors> v;
  for (const char* p : SameVendors()) {
    for (const char* i : SameVendors()) v.push_back({p, i});
  }
  return v;
}
INSTANTIATE_TEST_SUITE_P(VendorMatrix, Intruders, ::testing::ValuesIn(IntruderMatrix()),
                         [](const auto& info) {
                           return std::string(info.param.pair) + "_pair_" + info.param.intruder +
                                  "_intruders";
                         });

// Pins today's behaviour (README "Security"): Fast DDS 2.9.1 starts the PKI-DH handshake with
// DH+MODP-2048-256 and sends its public key as plain big-endian bytes; Cyclone DDS 0.10.2
// expects an ASN.1 INTEGER there and fails the handshake (cyclonedds #701, #1547; Fast-DDS
// #3802), in both directions. If this test fails because samples do cross, the vendors
// fixed it: update the README and turn this into a SecurePair case.
TEST_F(Security, MixedVendorSecurePairFailsHandshakeCyclonedds701) {
  if (!HVT_HAVE_FASTDDS_TESTS || !HVT_HAVE_CYCLONEDDS_TESTS) GTEST_SKIP() << "needs both vendors";
  const int domain = Domain(3);
  Probe a = Start("alice", "fastdds", domain, Keys(), 4);
  Probe b = Start("bob", "cyclonedds", domain, Keys(), 4);
  const auto ra = Finish(a), rb = Finish(b);
  EXPECT_EQ(From(ra, "bob"), 0u);
  EXPECT_EQ(From(rb, "alice"), 0u);
  EXPECT_NE(hvt::proc::ReadFile(b.log).find("Failed to convert octet sequence to ASN1 integer"),
            std::string::npos)
      << "Cyclone DDS failed the handshake for another reason: " << hvt::proc::ReadFile(b.log);
}

struct BadSecure {
  const char* name;
  std::vector<std::string> args;  // after haptic_node --role student --peer b
  const char* must_mention;
};
void PrintTo(const BadSecure& b, std::ostream* os) { *os << b.name; }

class HapticNodeSecureUsage : public Security, public ::testing::WithParamInterface<BadSecure> {};

TEST_P(HapticNodeSecureUsage, RejectsWithOneLineAndExitCode2BeforeDds) {
  std::vector<std::string> argv = {
      HVT_HAPTIC_NODE,           "--role",     "student", "--peer", "b", "--domain",
      std::to_string(Domain(2)), "--duration", "5"};
  for (std::string a : GetParam().args) {
    if (a == "KEYS") a = Keys();
    argv.push_back(a);
  }
  const std::string log = TempDir() + "/usage.log";
  hvt::proc::Child c = hvt::proc::Spawn(argv, log);
  const int rc = hvt::proc::WaitFor(c, 20);
  const std::string out = hvt::proc::ReadFile(log);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find(GetParam().must_mention), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

INSTANTIATE_TEST_SUITE_P(
    Errors, HapticNodeSecureUsage,
    ::testing::Values(
        BadSecure{"MissingFolder",
                  {"--user", "alice", "--secure", "/nonexistent/keys"},
                  "/nonexistent/keys"},
        BadSecure{
            "UnknownIdentity", {"--user", "zed", "--secure", "KEYS"}, "identities/zed/cert.pem"},
        BadSecure{"ExplicitUnknownIdentity",
                  {"--user", "alice", "--secure", "KEYS", "--secure-identity", "zed"},
                  "identities/zed/cert.pem"},
        BadSecure{
            "IdentityWithoutSecure", {"--user", "alice", "--secure-identity", "alice"}, "--secure"},
        BadSecure{"IdentityOfAnotherUser",
                  {"--user", "alice", "--secure", "KEYS", "--secure-identity", "bob"},
                  "may not publish as --user 'alice'"},
        BadSecure{"CycloneMissingFolder",
                  {"--user", "alice", "--dds", "cyclonedds", "--secure", "/nonexistent/keys"},
                  "security-setup"},
        BadSecure{"FastMissingFolder",
                  {"--user", "alice", "--dds", "fastdds", "--secure", "/nonexistent/keys"},
                  "security-setup"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST_F(Security, SetupIsIdempotentAndAddsNames) {
  const std::string dir = TempDir() + "/idem";
  ASSERT_EQ(RunSetup(dir, {"alice"}), "");
  const std::string ca = hvt::proc::ReadFile(dir + "/ca/identity_ca.pem");
  const std::string cert = hvt::proc::ReadFile(dir + "/identities/alice/cert.pem");
  const std::string perms = hvt::proc::ReadFile(dir + "/permissions.p7s");
  ASSERT_EQ(RunSetup(dir, {"alice"}), "");
  EXPECT_EQ(hvt::proc::ReadFile(dir + "/ca/identity_ca.pem"), ca);
  EXPECT_EQ(hvt::proc::ReadFile(dir + "/identities/alice/cert.pem"), cert);
  EXPECT_EQ(hvt::proc::ReadFile(dir + "/permissions.p7s"), perms) << "re-signed without a change";
  ASSERT_EQ(RunSetup(dir, {"bob"}), "");
  EXPECT_EQ(hvt::proc::ReadFile(dir + "/ca/identity_ca.pem"), ca);
  const std::string xml = hvt::proc::ReadFile(dir + "/permissions.xml");
  EXPECT_NE(xml.find("<subject_name>CN=alice</subject_name>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<subject_name>CN=bob</subject_name>"), std::string::npos) << xml;
  EXPECT_NE(hvt::proc::ReadFile(dir + "/permissions.p7s"), perms);
  EXPECT_NE(RunSetup(dir, {"no/slash"}), "");
}

// A governance document changed after signing (ENCRYPT → NONE) is refused by the vendor's
// access control at participant creation: exit 2 and a line naming the folder.
class TamperedDocuments : public Security, public ::testing::WithParamInterface<const char*> {};

TEST_P(TamperedDocuments, AreRefusedWithExitCode2) {
  const std::string dir = TempDir() + "/tampered_" + GetParam();
  std::filesystem::copy(Keys(), dir, std::filesystem::copy_options::recursive);
  std::string gov = hvt::proc::ReadFile(dir + "/governance.p7s");
  const auto at = gov.find("<data_protection_kind>ENCRYPT");
  ASSERT_NE(at, std::string::npos);
  gov.replace(at, std::string("<data_protection_kind>ENCRYPT").size(),
              "<data_protection_kind>NONE");
  std::ofstream(dir + "/governance.p7s", std::ios::trunc) << gov;
  const std::string log = dir + ".log";
  hvt::proc::Child c = hvt::proc::Spawn(
      {HVT_HAPTIC_NODE, "--user", "alice", "--role", "student", "--peer", "bob", "--dds",
       GetParam(), "--domain", std::to_string(Domain(4)), "--duration", "3", "--secure", dir},
      log);
  const int rc = hvt::proc::WaitFor(c, 20);
  const std::string out = hvt::proc::ReadFile(log);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("refused the documents of " + dir), std::string::npos) << out;
}
INSTANTIATE_TEST_SUITE_P(Vendor, TamperedDocuments, ::testing::ValuesIn(SameVendors()),
                         [](const auto& info) { return std::string(info.param); });

// Runs without openssl on PATH, whatever this machine has: one line naming the fix, exit 2.
TEST(SecuritySetup, WithoutOpensslSaysSoAndExits2) {
  const std::string log = TempDir() + "/no_openssl.log";
  hvt::proc::Child c = hvt::proc::Spawn({"/usr/bin/env", "-i", "PATH=/nonexistent", "/bin/bash",
                                         HVT_SECURITY_SETUP, TempDir() + "/never"},
                                        log);
  const int rc = hvt::proc::WaitFor(c, 20);
  const std::string out = hvt::proc::ReadFile(log);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("openssl not found"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

}  // namespace
