#pragma once
/// The transport flags every node shares: --dds, --domain, --lan, --interface, --dds-peer.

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

  /// Registers the flags on `app`.
  void AddTo(CLI::App& app) {
    app.add_option("--dds", dds, "DDS vendor of this process: fastdds | cyclonedds")
        ->check(CLI::IsMember({"fastdds", "cyclonedds"}))
        ->capture_default_str();
    app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232))->capture_default_str();
    app.add_flag("--lan", lan, "open discovery to a LAN (default: loopback only)");
    app.add_option("--interface", interface_address, "with --lan: local IPv4 address to use");
    app.add_option("--dds-peer", peers, "with --lan: IPv4 address of another host (repeat)");
  }
  /// The transport configuration these flags describe. Throws core::InputError for a vendor
  /// not compiled in.
  transport::TransportConfig ToConfig(const std::string& participant_name) const {
    transport::TransportConfig tc;
    tc.vendor = transport::ParseVendor(dds);
    tc.domain_id = domain;
    tc.lan = lan;
    tc.interface_address = interface_address;
    tc.peers = peers;
    tc.participant_name = participant_name;
    return tc;
  }
};

}  // namespace hvt::cli
