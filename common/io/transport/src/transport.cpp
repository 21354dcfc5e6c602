#include "hvt/transport/transport.hpp"

#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <sstream>
#include <string>

#include "hvt/core/error.hpp"
#include "transport_backends_internal.hpp"

namespace hvt::transport {

Vendor ParseVendor(std::string_view name) {
  if (name == "fastdds") return Vendor::kFastDds;
  if (name == "cyclonedds") return Vendor::kCycloneDds;
  if (name == "inprocess") return Vendor::kInProcess;
  throw core::InputError("unknown DDS vendor '" + std::string(name) +
                         "' (accepted: fastdds, cyclonedds, inprocess)");
}

const char* VendorName(Vendor v) noexcept {
  switch (v) {
    case Vendor::kFastDds:
      return "fastdds";
    case Vendor::kCycloneDds:
      return "cyclonedds";
    case Vendor::kInProcess:
      return "inprocess";
  }
  return "?";
}

uint8_t WireVendor(Vendor v) noexcept { return static_cast<uint8_t>(static_cast<uint8_t>(v) + 1); }

const char* WireVendorName(uint8_t code) noexcept {
  if (code < 1 || code > 3) return "unknown";
  return VendorName(static_cast<Vendor>(code - 1));
}

QosSettings EffectiveSettings(QosProfile p) {
  QosSettings s = SettingsOf(p);
  if (p == QosProfile::kState) {
    if (const char* ms = std::getenv("HVT_STATE_DEADLINE_MS"); ms != nullptr && *ms != 0) {
      const long n = std::strtol(ms, nullptr, 10);
      if (n > 0) {
        s.deadline_ns = n * 1'000'000;
        s.liveliness_lease_ns = 20 * s.deadline_ns;
      }
    }
  }
  return s;
}

std::vector<Vendor> AvailableVendors() {
  std::vector<Vendor> v;
#ifdef HVT_HAVE_FASTDDS
  v.push_back(Vendor::kFastDds);
#endif
#ifdef HVT_HAVE_CYCLONEDDS
  v.push_back(Vendor::kCycloneDds);
#endif
  v.push_back(Vendor::kInProcess);
  return v;
}

std::string CycloneDdsConfigXml(const TransportConfig& c) {
  std::ostringstream x;
  x << "<CycloneDDS><Domain Id=\"any\"><General>";
  if (!c.lan) {
    x << "<Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast>";
  } else if (!c.interface_address.empty()) {
    x << "<Interfaces><NetworkInterface address=\"" << c.interface_address << "\"/></Interfaces>";
  }
  x << "</General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
    << "<MaxAutoParticipantIndex>" << internal::kMaxParticipantsPerHost
    << "</MaxAutoParticipantIndex><Peers>";
  if (!c.lan) x << "<Peer address=\"127.0.0.1\"/>";
  for (const std::string& p : c.peers) x << "<Peer address=\"" << p << "\"/>";
  x << "</Peers></Discovery>"
       "<Tracing><Verbosity>severe</Verbosity><OutputFile>stderr</OutputFile></Tracing>"
       "</Domain></CycloneDDS>";
  return x.str();
}

std::string IdentityOfSubject(std::string_view subject) {
  // RDNs are separated by '/' (OpenSSL one-line) or ',' (RFC 2253); the first CN wins.
  std::size_t i = 0;
  while (i < subject.size()) {
    while (i < subject.size() && (subject[i] == '/' || subject[i] == ',' || subject[i] == ' ')) {
      ++i;
    }
    const std::size_t end = subject.find_first_of("/,", i);
    const std::string_view rdn =
        subject.substr(i, end == std::string_view::npos ? std::string_view::npos : end - i);
    if (rdn.size() > 3 && rdn.substr(0, 3) == "CN=") return std::string(rdn.substr(3));
    if (end == std::string_view::npos) break;
    i = end;
  }
  return "";
}

bool MayPublishAs(std::string_view identity, std::string_view user) noexcept {
  return !identity.empty() && identity == user;
}

SecurityFiles ResolveSecurityFiles(const TransportConfig& c) {
  const std::string hint =
      " (make it with: launch-scripts/security-setup DIR " +
      (c.security_identity.empty() ? std::string("NAME") : c.security_identity) + ")";
  char buf[PATH_MAX];
  if (c.security_dir.empty() || !realpath(c.security_dir.c_str(), buf)) {
    throw core::InputError("--secure: security folder '" + c.security_dir + "' does not exist" +
                           hint);
  }
  const std::string dir(buf);
  if (c.security_identity.empty()) {
    throw core::InputError("--secure: no identity name for this participant (--secure-identity)");
  }
  if (c.security_identity.find('/') != std::string::npos || c.security_identity[0] == '.') {
    throw core::InputError("--secure-identity: '" + c.security_identity + "' is not a name");
  }
  auto need = [&](const std::string& rel) {
    const std::string path = dir + "/" + rel;
    if (access(path.c_str(), R_OK) != 0) {
      throw core::InputError("--secure: " + path + " is missing or unreadable" + hint);
    }
    return path;
  };
  SecurityFiles f;
  f.identity_ca = need("ca/identity_ca.pem");
  f.permissions_ca = need("ca/permissions_ca.pem");
  f.governance = need("governance.p7s");
  f.permissions = need("permissions.p7s");
  f.identity_certificate = need("identities/" + c.security_identity + "/cert.pem");
  f.private_key = need("identities/" + c.security_identity + "/key.pem");
  return f;
}

std::unique_ptr<Participant> CreateParticipant(const TransportConfig& config) {
  if (!config.security_dir.empty()) {
    if (config.vendor == Vendor::kInProcess) {
      throw core::InputError("--secure: DDS Security needs --dds fastdds or cyclonedds");
    }
    ResolveSecurityFiles(config);  // a bad folder fails here, before any DDS traffic
  }
  switch (config.vendor) {
    case Vendor::kFastDds:
#ifdef HVT_HAVE_FASTDDS
      return internal::CreateFastDdsParticipant(config);
#else
      throw core::InputError(
          "this build has no Fast DDS backend (configure with -DHVT_WITH_FASTDDS=ON)");
#endif
    case Vendor::kCycloneDds:
#ifdef HVT_HAVE_CYCLONEDDS
      return internal::CreateCycloneDdsParticipant(config);
#else
      throw core::InputError(
          "this build has no Cyclone DDS backend (configure with -DHVT_WITH_CYCLONEDDS=ON)");
#endif
    case Vendor::kInProcess:
      return internal::CreateInProcessParticipant(config);
  }
  throw core::InputError("unknown DDS vendor");
}

}  // namespace hvt::transport
