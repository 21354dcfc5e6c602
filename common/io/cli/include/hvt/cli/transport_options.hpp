#pragma once
/// The transport flags every node shares: --dds, --domain, --lan, --interface, --dds-peer,
/// --secure, --secure-identity.

#include <string>

#include "hvt/cli/cli.hpp"
#include "hvt/transport/transport.hpp"

namespace hvt::cli {

struct TransportOptions {
  std::string dds = "cyclonedds";
  int domain = 0;
  bool lan = false;
  std::string interface_address;
  std::vector<std::string> peers;
  std::string secure_dir;
  std::string secure_identity;

  /// Registers the flags on `app`.
  void AddTo(CLI::App& app) {
    app.add_option("--dds", dds, "DDS vendor of this process: fastdds | cyclonedds")
        ->check(CLI::IsMember({"fastdds", "cyclonedds"}))
        ->capture_default_str();
    app.add_option("--domain", domain, "DDS domain id")
        ->check(CLI::Range(0, 232))
        ->capture_default_str();
    app.add_flag("--lan", lan, "open discovery to a LAN (default: loopback only)");
    app.add_option("--interface", interface_address, "with --lan: local IPv4 address to use");
    app.add_option("--dds-peer", peers, "with --lan: IPv4 address of another host (repeat)");
    app.add_option("--secure", secure_dir,
                   "DDS Security: folder made by launch-scripts/security-setup (authenticated, "
                   "access-controlled, protected hvt_* topics; meets only secure participants)");
    app.add_option("--secure-identity", secure_identity,
                   "with --secure: identity name in DIR/identities/ (default: this node's user "
                   "or program name)");
  }
  /// The transport configuration these flags describe; `identity` is the default DDS Security
  /// identity (the user name of a haptic node, the program name of a server). Throws
  /// core::InputError for a vendor not compiled in, or (with --secure) for a security folder
  /// that lacks a document of this identity.
  transport::TransportConfig ToConfig(const std::string& participant_name,
                                      const std::string& identity = "") const {
    transport::TransportConfig tc;
    tc.vendor = transport::ParseVendor(dds);
    tc.domain_id = domain;
    tc.lan = lan;
    tc.interface_address = interface_address;
    tc.peers = peers;
    tc.participant_name = participant_name;
    if (!secure_dir.empty()) {
      tc.security_dir = secure_dir;
      tc.security_identity = !secure_identity.empty() ? secure_identity
                             : !identity.empty()      ? identity
                                                      : participant_name;
      transport::ResolveSecurityFiles(tc);  // fail now, with the missing file's name
    } else if (!secure_identity.empty()) {
      throw core::InputError("--secure-identity needs --secure DIR");
    }
    return tc;
  }
};

}  // namespace hvt::cli
