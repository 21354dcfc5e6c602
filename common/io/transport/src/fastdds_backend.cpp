// Fast DDS 2.9 backend. UDPv4 only (no SHM, no data sharing: not faster here, see
// docs/architecture.md "Topics and QoS"), synchronous publishing so Write() sends on the caller's
// thread, preallocated histories.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/utils/md5.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "fastdds/hvt_typesPubSubTypes.h"
#include "hvt/core/clock.hpp"
#include "hvt/core/error.hpp"
#include "hvt/core/messages.hpp"
#include "hvt/transport/transport.hpp"
#include "transport_backends_internal.hpp"
#include "transport_fields_internal.hpp"

namespace hvt::transport {
namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;
using internal::CopyField;

Duration_t ToDuration(int64_t ns) {
  if (ns <= 0) return eprosima::fastrtps::c_TimeInfinite;
  return Duration_t(static_cast<int32_t>(ns / 1'000'000'000),
                    static_cast<uint32_t>(ns % 1'000'000'000));
}

// ---- plain <-> generated ------------------------------------------------------------------
#define HVT_TO(f) CopyField(g.f(), p.f);
#define HVT_FROM(f) CopyField(p.f, g.f());

// One converter pair per row of HVT_MESSAGE_TYPES: the listed fields, then the type's extras.
#define HVT_DECLARE_CONVERT(N, T_, Q_)                \
  void ToWire(const core::N##Msg& p, hvt::msg::N& g); \
  void FromWire(const hvt::msg::N& g, core::N##Msg& p);
HVT_MESSAGE_TYPES(HVT_DECLARE_CONVERT)
#undef HVT_DECLARE_CONVERT

// Extras: what a field list cannot say (sequences, bounded strings). None by default.
template <class P, class G>
void ToWireExtra(const P&, G&) noexcept {}
template <class G, class P>
void FromWireExtra(const G&, P&) noexcept {}

void ToWireExtra(const core::HapticStateMsg& p, hvt::msg::HapticState& g) {
  if (g.padding().size() != p.padding_bytes) g.padding().resize(p.padding_bytes);
}
void FromWireExtra(const hvt::msg::HapticState& g, core::HapticStateMsg& p) {
  p.padding_bytes = static_cast<uint16_t>(g.padding().size());
}
void ToWire(const core::ObjectPoseMsg& p, hvt::msg::ObjectPose& g) { HVT_FIELDS_ObjectPose(HVT_TO) }
void FromWire(const hvt::msg::ObjectPose& g, core::ObjectPoseMsg& p) {
  HVT_FIELDS_ObjectPose(HVT_FROM)
}
void ToWireExtra(const core::SceneStateMsg& p, hvt::msg::SceneState& g) {
  const std::size_t no = std::min<std::size_t>(p.object_count, core::kMaxSceneObjects);
  g.objects().resize(no);
  for (std::size_t i = 0; i < no; ++i) ToWire(p.objects[i], g.objects()[i]);
  const std::size_t nu = std::min<std::size_t>(p.user_count, core::kMaxSceneUsers);
  g.users().resize(nu);
  for (std::size_t i = 0; i < nu; ++i) ToWire(p.users[i], g.users()[i]);
}
void FromWireExtra(const hvt::msg::SceneState& g, core::SceneStateMsg& p) {
  p.object_count = static_cast<uint32_t>(std::min(g.objects().size(), core::kMaxSceneObjects));
  for (std::size_t i = 0; i < p.object_count; ++i) FromWire(g.objects()[i], p.objects[i]);
  p.user_count = static_cast<uint32_t>(std::min(g.users().size(), core::kMaxSceneUsers));
  for (std::size_t i = 0; i < p.user_count; ++i) FromWire(g.users()[i], p.users[i]);
}
// Bounded strings are fixed_string in Fast DDS's generated types (no heap).
void ToWireExtra(const core::TrainingCommandMsg& p, hvt::msg::TrainingCommand& g) {
  g.text() = p.text.data();
}
void FromWireExtra(const hvt::msg::TrainingCommand& g, core::TrainingCommandMsg& p) {
  core::SetText(p.text, std::string_view(g.text().c_str(), g.text().size()));
}
void ToWireExtra(const core::CueMsg& p, hvt::msg::Cue& g) { g.text() = p.text.data(); }
void FromWireExtra(const hvt::msg::Cue& g, core::CueMsg& p) {
  core::SetText(p.text, std::string_view(g.text().c_str(), g.text().size()));
}

#define HVT_DEFINE_CONVERT(N, T_, Q_)                                                              \
  void ToWire(const core::N##Msg& p, hvt::msg::N& g) { HVT_FIELDS_##N(HVT_TO) ToWireExtra(p, g); } \
  void FromWire(const hvt::msg::N& g, core::N##Msg& p) {                                           \
    HVT_FIELDS_##N(HVT_FROM) FromWireExtra(g, p);                                                  \
  }
HVT_MESSAGE_TYPES(HVT_DEFINE_CONVERT)
#undef HVT_DEFINE_CONVERT
#undef HVT_TO
#undef HVT_FROM

// ---- keys ---------------------------------------------------------------------------------
// The generated getKey serialises into a key buffer and an MD5 object that are members of the
// type object, which the participant shares between every writer and reader of the type. The
// loop's write() computes its key on the loop thread while the receive thread computes the key
// of every sample from a Cyclone writer (Cyclone sends no key hash): a data race in mixed pairs
// that can hand out a wrong instance handle. This override keeps both on the caller's stack.
template <class Generated>
class RaceFreeKeyType final : public Generated {
 public:
  static constexpr std::size_t kMaxKey = 64;
  RaceFreeKeyType() {
    using Msg = typename Generated::type;
    if (Msg::getKeyMaxCdrSerializedSize() > kMaxKey) {
      throw std::logic_error(std::string("fastdds: key of ") + this->getName() + " too large");
    }
  }
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5 = false) override {
    using Msg = typename Generated::type;
    if (!this->m_isGetKeyDefined) return false;
    std::array<char, kMaxKey> buf{};
    eprosima::fastcdr::FastBuffer fb(buf.data(), buf.size());
    eprosima::fastcdr::Cdr ser(fb, eprosima::fastcdr::Cdr::BIG_ENDIANNESS);
    static_cast<Msg*>(data)->serializeKey(ser);
    const std::size_t max = Msg::getKeyMaxCdrSerializedSize();
    if (force_md5 || max > 16) {
      MD5 md5;
      md5.init();
      md5.update(reinterpret_cast<unsigned char*>(buf.data()),
                 static_cast<unsigned int>(ser.getSerializedDataLength()));
      md5.finalize();
      std::memcpy(handle->value, md5.digest, 16);
    } else {
      std::memcpy(handle->value, buf.data(), 16);  // the key, zero-padded (RTPS key hash)
    }
    return true;
  }
};

// ---- QoS ----------------------------------------------------------------------------------
template <class Qos>
void ApplyCommon(Qos& q, const QosSettings& s) {
  q.reliability().kind =
      s.reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind =
      s.transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = s.history_depth;
  q.deadline().period = ToDuration(s.deadline_ns);
  q.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = ToDuration(s.liveliness_lease_ns);
  if (s.liveliness_lease_ns > 0) {
    q.liveliness().announcement_period = ToDuration(s.liveliness_lease_ns / 2);
  }
  q.data_sharing().off();
  q.endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
}

// ---- who may publish as whom (DDS Security) ------------------------------------------------
// Fast DDS 2.9.1's Access-Permissions plug-in checks a writer's topic against its grant but
// not the grant's partitions, so a valid certificate of another identity could publish state
// in hvt.user.<someone else>. Under --secure every received sample whose user name says who
// wrote it (WriterUser) is therefore accepted only when its writer's participant authenticated
// as an identity that may publish as that user (MayPublishAs). The identity is the CN of
// "dds.cert.sn" in the participant's IdentityToken, recorded at discovery: PKI-DH's handshake
// fails unless that subject is the subject of the certificate the participant proved to own,
// and unless the participant's GUID prefix derives from that subject's hash, so a writer GUID
// prefix stands for one authenticated subject.
using eprosima::fastrtps::rtps::GUID_t;
using eprosima::fastrtps::rtps::GuidPrefix_t;

template <class P>
const core::Name* WriterUser(const P&) noexcept {
  return nullptr;  // no field that says who wrote it (results name the evaluated user)
}
const core::Name* WriterUser(const core::HapticStateMsg& m) noexcept { return &m.user_name; }
const core::Name* WriterUser(const core::TrialEventMsg& m) noexcept { return &m.user_name; }

class WriterIdentities {
 public:
  explicit WriterIdentities(std::string own_identity) : own_identity_(std::move(own_identity)) {}
  /// Before any reader exists (the participant's constructor).
  void SetOwn(const GuidPrefix_t& own) { own_ = own; }
  /// Discovery thread. A subject that changes after the first sighting is not the one the
  /// handshake checked: that participant may publish as nobody from then on.
  void Seen(const GuidPrefix_t& p, const std::string& subject) {
    const std::string identity = IdentityOfSubject(subject);
    std::lock_guard<std::mutex> lock(mu_);
    const auto [it, inserted] = identity_.emplace(p, identity);
    if (!inserted && it->second != identity) it->second.clear();
  }
  void Gone(const GuidPrefix_t& p) {
    std::lock_guard<std::mutex> lock(mu_);
    identity_.erase(p);
  }
  /// Receive thread (or, for this process's own writers, the writing thread: no lock then).
  bool Allowed(const GUID_t& writer, std::string_view user, const char* topic) {
    if (writer.guidPrefix == own_) return MayPublishAs(own_identity_, user);
    std::lock_guard<std::mutex> lock(mu_);
    const auto it = identity_.find(writer.guidPrefix);
    const std::string_view identity = it == identity_.end() ? std::string_view() : it->second;
    if (MayPublishAs(identity, user)) return true;
    if (warned_.insert(writer).second) {
      std::ostringstream line;
      line << "fastdds --secure: refusing " << topic << " samples of writer " << writer
           << " as user '" << user << "': its participant authenticated as "
           << (identity.empty() ? std::string("no identity known here")
                                : "identity '" + std::string(identity) + "'")
           << " (identity NAME may publish only as user NAME: launch-scripts/security-setup)";
      std::fprintf(stderr, "%s\n", line.str().c_str());
    }
    return false;
  }

 private:
  std::string own_identity_;
  GuidPrefix_t own_;
  std::mutex mu_;
  std::map<GuidPrefix_t, std::string> identity_;
  std::set<GUID_t> warned_;
};

class DiscoveryListener final : public dds::DomainParticipantListener {
 public:
  explicit DiscoveryListener(WriterIdentities& ids) : ids_(ids) {}
  void on_participant_discovery(
      dds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    const GuidPrefix_t& p = info.info.m_guid.guidPrefix;
    if (info.status == Info::REMOVED_PARTICIPANT || info.status == Info::DROPPED_PARTICIPANT) {
      ids_.Gone(p);
      return;
    }
    std::string subject;
    for (const auto& prop : info.info.identity_token_.properties()) {
      if (prop.name() == "dds.cert.sn") subject = prop.value();
    }
    ids_.Seen(p, subject);
  }

 private:
  WriterIdentities& ids_;
};

// ---- writer / reader ----------------------------------------------------------------------
// Real-time safe (measured: 0 allocations per write) when SYNCHRONOUS, UDPv4 only,
// PREALLOCATED_WITH_REALLOC history (all set below for every writer) and no reader of this
// process is matched: a local reader gets every sample by intra-process delivery inside
// write(), which inserts into its history (an allocation per write). The writer therefore
// needs a partition of its own (the state topic: topics.hpp) and counts local matches.
template <class Plain, class Gen>
class FastWriter final : public RawWriter, public dds::DataWriterListener {
 public:
  FastWriter(dds::Publisher* pub, dds::Topic* topic, const QosSettings& s,
             const eprosima::fastrtps::rtps::GuidPrefix_t& own, bool own_partition,
             bool secure = false)
      : pub_(pub), own_(own), own_partition_(own_partition), secure_(secure) {
    dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
    ApplyCommon(q, s);
    q.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
    writer_ = pub_->create_datawriter(topic, q, this, dds::StatusMask::publication_matched());
    if (!writer_)
      throw std::runtime_error(std::string("fastdds: cannot create writer for ") +
                               topic->get_name());
  }
  ~FastWriter() override {
    writer_->set_listener(nullptr);
    pub_->delete_datawriter(writer_);
  }
  bool Write(const void* sample) noexcept override {
    ToWire(*static_cast<const Plain*>(sample), wire_);
    return writer_->write(&wire_);
  }
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& st) override {
    eprosima::fastrtps::rtps::GUID_t g;
    eprosima::fastrtps::rtps::iHandle2GUID(g, st.last_subscription_handle);
    if (g.guidPrefix == own_ && st.current_count_change != 0) {
      local_matches_.fetch_add(st.current_count_change > 0 ? 1 : -1);
    }
  }
  bool RealtimeSafe() const noexcept override {
    return !secure_ && own_partition_ && local_matches_.load() == 0;
  }
  std::string RealtimeNote() const override {
    if (secure_) return "fastdds: DDS Security encrypts in every write (allocates)";
    if (!own_partition_) return "fastdds: writer not in a partition of its own";
    if (local_matches_.load() == 0) return "fastdds: own partition, no reader of this process";
    return "fastdds: " + std::to_string(local_matches_.load()) +
           " reader(s) of this process matched (intra-process delivery allocates)";
  }
  int MatchedReaders() const override {
    dds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return st.current_count;
  }

 private:
  dds::Publisher* pub_;
  eprosima::fastrtps::rtps::GuidPrefix_t own_;
  bool own_partition_;
  bool secure_;
  std::atomic<int> local_matches_{0};
  dds::DataWriter* writer_ = nullptr;
  Gen wire_;
};

template <class Plain, class Gen>
class FastReader final : public RawReader, public dds::DataReaderListener {
 public:
  /// `ids`: under --secure, the check of WriterUser samples (nullptr: accept every sample).
  FastReader(dds::Subscriber* sub, dds::Topic* topic, const QosSettings& s, SampleCallback cb,
             WriterIdentities* ids = nullptr)
      : sub_(sub), cb_(std::move(cb)), ids_(ids) {
    dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
    ApplyCommon(q, s);
    dds::StatusMask mask = dds::StatusMask::data_available() << dds::StatusMask::sample_lost();
    reader_ = sub_->create_datareader(topic, q, this, mask);
    if (!reader_)
      throw std::runtime_error(std::string("fastdds: cannot create reader for ") +
                               topic->get_name());
  }
  ~FastReader() override {
    reader_->set_listener(nullptr);
    std::lock_guard<std::mutex> lock(cb_mu_);  // wait for a callback in flight
    sub_->delete_datareader(reader_);
  }
  void on_data_available(dds::DataReader* r) override {
    std::lock_guard<std::mutex> lock(cb_mu_);
    dds::SampleInfo info;
    while (r->take_next_sample(&wire_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const int64_t arrival = core::MonotonicNs();
      FromWire(wire_, plain_);
      if (const core::Name* user = WriterUser(plain_); user != nullptr && ids_ != nullptr) {
        if (!ids_->Allowed(info.sample_identity.writer_guid(), core::NameView(*user),
                           reader_->get_topicdescription()->get_name().c_str())) {
          refused_.fetch_add(1, std::memory_order_relaxed);
          continue;
        }
      }
      cb_(&plain_, arrival);
    }
  }
  void on_sample_lost(dds::DataReader*, const dds::SampleLostStatus& st) override {
    lost_.store(static_cast<uint64_t>(st.total_count), std::memory_order_relaxed);
  }
  int MatchedWriters() const override {
    dds::SubscriptionMatchedStatus st;
    reader_->get_subscription_matched_status(st);
    return st.current_count;
  }
  uint64_t LostSamples() const override { return lost_.load(std::memory_order_relaxed); }
  uint64_t RefusedSamples() const override { return refused_.load(std::memory_order_relaxed); }

 private:
  dds::Subscriber* sub_;
  SampleCallback cb_;
  WriterIdentities* ids_;
  std::atomic<uint64_t> refused_{0};
  std::mutex cb_mu_;
  dds::DataReader* reader_ = nullptr;
  Gen wire_;
  Plain plain_;
  std::atomic<uint64_t> lost_{0};
};

// ---- DDS Security ---------------------------------------------------------------------------
// The builtin plugins (PKI-DH, Access-Permissions, AES-GCM-GMAC) configured by participant
// properties. Fast DDS accepts only file:// URIs for the documents (docs/security.md).
void AddSecurityProperties(dds::DomainParticipantQos& pq, const SecurityFiles& f) {
  auto& props = pq.properties().properties();
  auto add = [&](const char* name, const std::string& value) { props.emplace_back(name, value); };
  const std::string uri = "file://";
  add("dds.sec.auth.plugin", "builtin.PKI-DH");
  add("dds.sec.auth.builtin.PKI-DH.identity_ca", uri + f.identity_ca);
  add("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri + f.identity_certificate);
  add("dds.sec.auth.builtin.PKI-DH.private_key", uri + f.private_key);
  add("dds.sec.access.plugin", "builtin.Access-Permissions");
  add("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri + f.permissions_ca);
  add("dds.sec.access.builtin.Access-Permissions.governance", uri + f.governance);
  add("dds.sec.access.builtin.Access-Permissions.permissions", uri + f.permissions);
  add("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

class FastParticipant final : public Participant {
 public:
  explicit FastParticipant(const TransportConfig& c) : secure_(!c.security_dir.empty()) {
    namespace rtps = eprosima::fastdds::rtps;
    dds::DomainParticipantQos pq = dds::PARTICIPANT_QOS_DEFAULT;
    pq.name(c.participant_name);
    pq.transport().use_builtin_transports = false;
    auto udp = std::make_shared<rtps::UDPv4TransportDescriptor>();
    udp->maxInitialPeersRange = internal::kMaxParticipantsPerHost;
    const std::string local = c.lan ? c.interface_address : "127.0.0.1";
    if (!local.empty()) udp->interfaceWhiteList.push_back(local);
    pq.transport().user_transports.push_back(udp);
    std::vector<std::string> peers = c.peers;
    if (!c.lan || peers.empty()) peers.insert(peers.begin(), "127.0.0.1");
    for (const std::string& addr : peers) {
      eprosima::fastrtps::rtps::Locator_t loc;
      eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, addr);
      pq.wire_protocol().builtin.initialPeersList.push_back(loc);
    }
    if (!c.lan) {
      // Loopback has no multicast here: discovery is unicast to the initial peers only.
      pq.wire_protocol().builtin.avoid_builtin_multicast = true;
      eprosima::fastrtps::rtps::Locator_t meta;
      eprosima::fastrtps::rtps::IPLocator::setIPv4(meta, "127.0.0.1");
      pq.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(meta);
      eprosima::fastrtps::rtps::Locator_t user;
      eprosima::fastrtps::rtps::IPLocator::setIPv4(user, "127.0.0.1");
      pq.wire_protocol().default_unicast_locator_list.push_back(user);
    }
    if (secure_) {
      AddSecurityProperties(pq, ResolveSecurityFiles(c));
      identities_ = std::make_unique<WriterIdentities>(c.security_identity);
      discovery_ = std::make_unique<DiscoveryListener>(*identities_);
    }
    auto* factory = dds::DomainParticipantFactory::get_instance();
    // The discovery listener takes no status (none reaches it through the mask): the readers'
    // and writers' own listeners keep theirs.
    participant_ =
        factory->create_participant(c.domain_id, pq, discovery_.get(), dds::StatusMask::none());
    if (!participant_ && !c.security_dir.empty()) {  // the user's documents were refused
      throw core::InputError("--secure: fastdds refused the documents of " + c.security_dir +
                             " for identity '" + c.security_identity +
                             "' (the vendor's log line above says why)");
    }
    if (!participant_) throw std::runtime_error("fastdds: cannot create participant");
    if (identities_) identities_->SetOwn(participant_->guid().guidPrefix);
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (!publisher_ || !subscriber_) throw std::runtime_error("fastdds: cannot create pub/sub");
  }
  ~FastParticipant() override {
    participant_->set_listener(nullptr);
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  Vendor vendor() const noexcept override { return Vendor::kFastDds; }

  using Participant::CreateReader;
  using Participant::CreateWriter;

  std::unique_ptr<RawWriter> CreateWriter(const TopicSpec& t, const EndpointOptions& o) override {
    std::lock_guard<std::mutex> lock(mu_);
    dds::Topic* topic = GetTopic(t);
    const QosSettings s = EffectiveSettings(t.qos);
    dds::Publisher* pub = Publisher(o.partitions);
    const auto& own = participant_->guid().guidPrefix;
    bool own_partition = !o.partitions.empty();
    for (const std::string& n : o.partitions) {
      if (n.find_first_of("*?[") != std::string::npos) own_partition = false;
    }
    switch (t.type) {
#define HVT_WRITER_CASE(N, T_, Q_)                                                     \
  case MessageType::k##N:                                                              \
    return std::make_unique<FastWriter<core::N##Msg, hvt::msg::N>>(pub, topic, s, own, \
                                                                   own_partition, secure_);
      HVT_MESSAGE_TYPES(HVT_WRITER_CASE)
#undef HVT_WRITER_CASE
    }
    throw std::logic_error("fastdds: unknown message type");
  }

  std::unique_ptr<RawReader> CreateReader(const TopicSpec& t, SampleCallback cb,
                                          const EndpointOptions& o) override {
    std::lock_guard<std::mutex> lock(mu_);
    dds::Topic* topic = GetTopic(t);
    const QosSettings s = EffectiveSettings(t.qos);
    dds::Subscriber* sub = Subscriber(o.partitions);
    switch (t.type) {
#define HVT_READER_CASE(N, T_, Q_)                                                               \
  case MessageType::k##N:                                                                        \
    return std::make_unique<FastReader<core::N##Msg, hvt::msg::N>>(sub, topic, s, std::move(cb), \
                                                                   identities_.get());
      HVT_MESSAGE_TYPES(HVT_READER_CASE)
#undef HVT_READER_CASE
    }
    throw std::logic_error("fastdds: unknown message type");
  }

 private:
  dds::TypeSupport MakeType(MessageType m) {
    switch (m) {
#define HVT_TYPE_CASE(N, T_, Q_) \
  case MessageType::k##N:        \
    return dds::TypeSupport(new RaceFreeKeyType<hvt::msg::N##PubSubType>());
      HVT_MESSAGE_TYPES(HVT_TYPE_CASE)
#undef HVT_TYPE_CASE
    }
    throw std::logic_error("fastdds: unknown message type");
  }
  // One publisher/subscriber per partition set (partitions are their QoS).
  static std::string Join(const std::vector<std::string>& parts) {
    std::string k;
    for (const std::string& p : parts) k += p + '\n';
    return k;
  }
  dds::Publisher* Publisher(const std::vector<std::string>& parts) {
    if (parts.empty()) return publisher_;
    auto& pub = publishers_[Join(parts)];
    if (pub == nullptr) {
      dds::PublisherQos q = dds::PUBLISHER_QOS_DEFAULT;
      for (const std::string& p : parts) q.partition().push_back(p.c_str());
      pub = participant_->create_publisher(q);
      if (pub == nullptr) throw std::runtime_error("fastdds: cannot create publisher");
    }
    return pub;
  }
  dds::Subscriber* Subscriber(const std::vector<std::string>& parts) {
    if (parts.empty()) return subscriber_;
    auto& sub = subscribers_[Join(parts)];
    if (sub == nullptr) {
      dds::SubscriberQos q = dds::SUBSCRIBER_QOS_DEFAULT;
      for (const std::string& p : parts) q.partition().push_back(p.c_str());
      sub = participant_->create_subscriber(q);
      if (sub == nullptr) throw std::runtime_error("fastdds: cannot create subscriber");
    }
    return sub;
  }
  dds::Topic* GetTopic(const TopicSpec& t) {
    auto it = topics_.find(t.name);
    if (it != topics_.end()) return it->second;
    dds::TypeSupport ts = MakeType(t.type);
    if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error(std::string("fastdds: cannot register type for ") + t.name);
    }
    dds::Topic* topic =
        participant_->create_topic(t.name, ts.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (!topic) throw std::runtime_error(std::string("fastdds: cannot create topic ") + t.name);
    topics_.emplace(t.name, topic);
    return topic;
  }

  std::mutex mu_;
  dds::DomainParticipant* participant_ = nullptr;
  bool secure_ = false;  ///< DDS Security on: the crypto plug-in allocates in every write
  std::unique_ptr<WriterIdentities> identities_;  ///< --secure: who may publish as whom
  std::unique_ptr<DiscoveryListener> discovery_;  ///< records the identities at discovery
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, dds::Topic*> topics_;
  std::map<std::string, dds::Publisher*> publishers_;
  std::map<std::string, dds::Subscriber*> subscribers_;
};

}  // namespace

namespace internal {
std::unique_ptr<Participant> CreateFastDdsParticipant(const TransportConfig& c) {
  return std::make_unique<FastParticipant>(c);
}
}  // namespace internal

}  // namespace hvt::transport
