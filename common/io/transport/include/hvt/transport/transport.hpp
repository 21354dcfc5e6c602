#pragma once
/// The transport seam: typed publish/subscribe over a DDS vendor chosen at run time.
///
/// A process creates one Participant (CreateParticipant) and from it raw writers and readers
/// for the topics of topics.hpp. Typed wrappers (typed.hpp) sit on top. Backends:
///  * "fastdds"    — eProsima Fast DDS 2.9 (UDPv4 only, synchronous publishing)
///  * "cyclonedds" — Eclipse Cyclone DDS 0.10 (UDP, no iceoryx)
///  * "inprocess"  — a process-local bus for unit tests
/// Fast DDS and Cyclone DDS participants interoperate over RTPS (same IDL, @final types).
///
/// Threading: RawWriter::Write may be called from a real-time thread (one writer per thread);
/// reader callbacks run on the backend's receive thread and must not block for long.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "hvt/transport/topics.hpp"

namespace hvt::transport {

enum class Vendor : uint8_t { kFastDds, kCycloneDds, kInProcess };

/// Parses "fastdds" | "cyclonedds" | "inprocess"; throws core::InputError naming the
/// accepted values otherwise.
Vendor ParseVendor(std::string_view name);
const char* VendorName(Vendor v) noexcept;
/// The vendor's code in HapticState.vendor (0 is "unknown": a publisher that did not set it).
uint8_t WireVendor(Vendor v) noexcept;
/// "fastdds", "cyclonedds", "inprocess", or "unknown" for a code of HapticState.vendor.
const char* WireVendorName(uint8_t code) noexcept;
/// The vendors compiled into this build.
std::vector<Vendor> AvailableVendors();

struct TransportConfig {
  Vendor vendor = Vendor::kCycloneDds;
  int domain_id = 0;
  /// false (default): discovery and data restricted to loopback (unicast to 127.0.0.1).
  /// true: the interface `interface_address` (or all) with unicast peers `peers`.
  bool lan = false;
  std::string interface_address;   ///< LAN mode: local IPv4 address to use ("" = any)
  std::vector<std::string> peers;  ///< LAN mode: IPv4 addresses of the other hosts
  std::string participant_name = "hvt";
  /// DDS Security (docs/security.md, docs/architecture.md "Topics and QoS"): "" = off; otherwise
  /// the folder that launch-scripts/security-setup made. The participant authenticates as
  /// `security_identity` (DIR/identities/<identity>/{cert,key}.pem), uses the shared CAs and
  /// signed governance/permissions of DIR, and then meets only authenticated participants.
  std::string security_dir;
  std::string security_identity;
};

/// The absolute paths of one participant's DDS Security documents (PEM and S/MIME files).
struct SecurityFiles {
  std::string identity_ca;           ///< DIR/ca/identity_ca.pem
  std::string identity_certificate;  ///< DIR/identities/<identity>/cert.pem
  std::string private_key;           ///< DIR/identities/<identity>/key.pem
  std::string permissions_ca;        ///< DIR/ca/permissions_ca.pem
  std::string governance;            ///< DIR/governance.p7s (signed by the permissions CA)
  std::string permissions;           ///< DIR/permissions.p7s (signed by the permissions CA)
};

/// Resolves `config.security_dir` for `config.security_identity`. Throws core::InputError
/// (one line, naming the folder or the first missing/unreadable file and how to make it) when
/// the folder does not exist, the identity is empty or has no certificate/key there, or a
/// shared document is missing. Touches no network.
SecurityFiles ResolveSecurityFiles(const TransportConfig& config);

/// The identity name in a certificate subject as launch-scripts/security-setup writes it
/// (`CN=NAME`; OpenSSL's one-line form `/CN=NAME` and other RDNs beside it are accepted); ""
/// when the subject has no CN.
std::string IdentityOfSubject(std::string_view subject);
/// security-setup's grants: identity NAME publishes per-user samples (HapticState in
/// hvt.user.NAME / hvt.presence.NAME, and the TrialEvents of its own loop) only as user NAME.
/// The backends that cannot enforce a grant's partitions (Fast DDS 2.9.1) apply this to every
/// received sample whose user name says who wrote it (RawReader::RefusedSamples). An empty
/// identity (unknown writer) may publish as nobody.
bool MayPublishAs(std::string_view identity, std::string_view user) noexcept;

/// Sample hand-over: `sample` points to the plain message struct of the topic's type
/// (core::HapticStateMsg for kHapticState, …), valid only during the call. `arrival_ns` is
/// CLOCK_MONOTONIC when the backend handed the sample over.
using SampleCallback = std::function<void(const void* sample, int64_t arrival_ns)>;

/// Per-endpoint settings beyond the topic's QoS profile (topics.hpp).
struct EndpointOptions {
  /// DDS partitions; empty = the default partition. Readers may use the wildcards `*` and `?`
  /// (both vendors match them). The state topic's partitions are in topics.hpp.
  std::vector<std::string> partitions;
  /// Writers only: a sample (plain struct of the topic's type) carrying this writer's key. The
  /// backend registers that instance and prepares its real-time path for it (Cyclone: a ring
  /// of preallocated serdata). nullptr = no real-time path (RealtimeSafe() is false on Cyclone).
  const void* realtime_key_sample = nullptr;
};

class RawWriter {
 public:
  virtual ~RawWriter() = default;
  /// Publishes one sample (plain struct of the topic's type) on the caller's thread.
  /// Best-effort topics never block. Allocation-free after the first call only when
  /// RealtimeSafe() is true. Returns false if the vendor refused (or, on the real-time path,
  /// dropped) the sample.
  virtual bool Write(const void* sample) noexcept = 0;
  /// True when Write() neither allocates nor waits for another thread after its first call on
  /// the calling thread (tested per vendor: tests/integration/transport). Cyclone: the
  /// preallocated serdata path, built for the pinned Cyclone version only. Fast DDS: a writer
  /// in a partition of its own that no reader of this process matches. Not real-time safe
  /// itself (may ask the vendor); call it at start-up.
  virtual bool RealtimeSafe() const noexcept { return false; }
  /// Why RealtimeSafe() is false, in a few words (for the node's one-line notice).
  virtual std::string RealtimeNote() const { return "not real-time safe"; }
  /// Number of matched remote/local readers (not real-time safe).
  virtual int MatchedReaders() const = 0;
  /// Publication-matched events so far (a reader matched or went away), counted by the
  /// vendor's listener; real-time safe (one atomic load). Cyclone allocates in the first
  /// write after a new match (README "The 1 kHz thread"): the loop reads this to tell those
  /// writes apart. 0 on a writer that does not count them.
  virtual uint64_t MatchEvents() const noexcept { return 0; }
};

class RawReader {
 public:
  virtual ~RawReader() = default;
  /// Number of matched writers (not real-time safe).
  virtual int MatchedWriters() const = 0;
  /// Samples the vendor reported lost (best effort gaps), where the vendor reports them.
  virtual uint64_t LostSamples() const = 0;
  /// Samples the backend refused before the callback because their writer may not publish as
  /// the user the sample names (Fast DDS under --secure: see MayPublishAs). Each offending
  /// writer is named once on stderr (receive thread). 0 where the vendor's access control
  /// does this itself (Cyclone DDS) or security is off.
  virtual uint64_t RefusedSamples() const { return 0; }
};

class Participant {
 public:
  virtual ~Participant() = default;
  virtual Vendor vendor() const noexcept = 0;
  /// Creates a writer; throws std::runtime_error naming the topic if the vendor refuses.
  virtual std::unique_ptr<RawWriter> CreateWriter(const TopicSpec& topic,
                                                  const EndpointOptions& options) = 0;
  std::unique_ptr<RawWriter> CreateWriter(const TopicSpec& topic) {
    return CreateWriter(topic, EndpointOptions{});
  }
  /// Creates a reader whose callback receives every sample; throws like CreateWriter.
  virtual std::unique_ptr<RawReader> CreateReader(const TopicSpec& topic, SampleCallback on_sample,
                                                  const EndpointOptions& options) = 0;
  std::unique_ptr<RawReader> CreateReader(const TopicSpec& topic, SampleCallback on_sample) {
    return CreateReader(topic, std::move(on_sample), EndpointOptions{});
  }
};

/// The Cyclone DDS XML configuration this project uses for `config` (loopback: unicast to
/// 127.0.0.1, no multicast). Also handed to external Cyclone tools (ddsperf) as CYCLONEDDS_URI
/// so that baselines run under the same discovery settings.
std::string CycloneDdsConfigXml(const TransportConfig& config);

/// Creates the participant of this process. Throws core::InputError for a vendor not compiled
/// in or a bad `security_dir` (missing files are checked before any DDS call, see
/// ResolveSecurityFiles; documents the vendor's security plug-ins refuse — bad signature,
/// expired, unparsable — fail participant creation, before the participant sends anything),
/// std::runtime_error when the vendor fails to start (message from the vendor).
std::unique_ptr<Participant> CreateParticipant(const TransportConfig& config);

}  // namespace hvt::transport
