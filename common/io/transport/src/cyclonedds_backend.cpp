// Cyclone DDS 0.10 backend (C API). UDP only, never iceoryx (it loses samples: cyclonedds
// #1563). Loopback discovery: AllowMulticast=false, Peers 127.0.0.1, ParticipantIndex auto.
#include <dds/dds.h>
#include <dds/security/dds_security_api_defs.h>
#include <dds/version.h>
#include <dlfcn.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "cyclonedds/hvt_types.h"
#include "hvt/core/clock.hpp"
#include "hvt/core/error.hpp"
#include "hvt/core/messages.hpp"
#include "hvt/transport/transport.hpp"
#include "transport_backends_internal.hpp"
#include "transport_fields_internal.hpp"

// The real-time state writer refills serdata of Cyclone's default sertype in place. That uses
// 0.10 internals (ddsi_cdrstream.h, ddsi_serdata_default.h): CMake enables it only for the
// pinned version (HVT_CYCLONE_RT_PATH), and the version macros are checked again here.
#if defined(HVT_CYCLONE_RT_PATH) && DDS_VERSION_MAJOR == 0 && DDS_VERSION_MINOR == 10 && \
    DDS_VERSION_PATCH == 2
#define HVT_CYCLONE_RT 1
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_serdata_default.h>
#include <dds/ddsi/ddsi_sertype.h>
#pragma GCC diagnostic pop
#else
#define HVT_CYCLONE_RT 0
#endif

namespace hvt::transport {
namespace {

using internal::CopyField;

std::string DdsError(const char* what, dds_return_t rc) {
  return std::string("cyclonedds: ") + what + ": " + dds_strretcode(rc);
}

// ---- plain <-> generated ------------------------------------------------------------------
// Writing points sequences and strings at memory the converter owns (no per-sample heap);
// reading copies out of what Cyclone deserialised into the reader's reusable sample.
struct WireScratch {
  std::vector<uint8_t> zeros = std::vector<uint8_t>(4096, 0);
  hvt_msg_ObjectPose objects[core::kMaxSceneObjects];
  hvt_msg_HapticState users[core::kMaxSceneUsers];
};

#define HVT_TO(f) CopyField(g.f, p.f);
#define HVT_FROM(f) CopyField(p.f, g.f);

// One converter pair per row of HVT_MESSAGE_TYPES: the listed fields, then the type's extras.
#define HVT_DECLARE_CONVERT(N, T_, Q_)                                \
  void ToWire(const core::N##Msg& p, hvt_msg_##N& g, WireScratch& s); \
  void FromWire(const hvt_msg_##N& g, core::N##Msg& p);
HVT_MESSAGE_TYPES(HVT_DECLARE_CONVERT)
#undef HVT_DECLARE_CONVERT

// Extras: what a field list cannot say (sequences, bounded strings). None by default.
template <class P, class G>
void ToWireExtra(const P&, G&, WireScratch&) noexcept {}
template <class G, class P>
void FromWireExtra(const G&, P&) noexcept {}

void ToWireExtra(const core::HapticStateMsg& p, hvt_msg_HapticState& g, WireScratch& s) {
  const uint32_t n = std::min<uint32_t>(p.padding_bytes, 4096);
  g.padding._maximum = n;
  g.padding._length = n;
  g.padding._buffer = n ? s.zeros.data() : nullptr;
  g.padding._release = false;
}
void FromWireExtra(const hvt_msg_HapticState& g, core::HapticStateMsg& p) {
  p.padding_bytes = static_cast<uint16_t>(g.padding._length);
}
void ToWire(const core::ObjectPoseMsg& p, hvt_msg_ObjectPose& g) { HVT_FIELDS_ObjectPose(HVT_TO) }
void FromWire(const hvt_msg_ObjectPose& g, core::ObjectPoseMsg& p) {
  HVT_FIELDS_ObjectPose(HVT_FROM)
}
void ToWireExtra(const core::SceneStateMsg& p, hvt_msg_SceneState& g, WireScratch& s) {
  const uint32_t no = std::min<uint32_t>(p.object_count, core::kMaxSceneObjects);
  for (uint32_t i = 0; i < no; ++i) ToWire(p.objects[i], s.objects[i]);
  g.objects = {no, no, s.objects, false};
  const uint32_t nu = std::min<uint32_t>(p.user_count, core::kMaxSceneUsers);
  for (uint32_t i = 0; i < nu; ++i) {
    ToWire(p.users[i], s.users[i], s);
    s.users[i].padding = {0, 0, nullptr, false};
  }
  g.users = {nu, nu, s.users, false};
}
void FromWireExtra(const hvt_msg_SceneState& g, core::SceneStateMsg& p) {
  p.object_count = std::min<uint32_t>(g.objects._length, core::kMaxSceneObjects);
  for (uint32_t i = 0; i < p.object_count; ++i) FromWire(g.objects._buffer[i], p.objects[i]);
  p.user_count = std::min<uint32_t>(g.users._length, core::kMaxSceneUsers);
  for (uint32_t i = 0; i < p.user_count; ++i) FromWire(g.users._buffer[i], p.users[i]);
}
// Bounded strings are inline char arrays in Cyclone's generated structs.
void ToWireExtra(const core::TrainingCommandMsg& p, hvt_msg_TrainingCommand& g, WireScratch&) {
  CopyField(g.text, p.text);
}
void FromWireExtra(const hvt_msg_TrainingCommand& g, core::TrainingCommandMsg& p) {
  CopyField(p.text, g.text);
  p.text.back() = 0;
}
void ToWireExtra(const core::CueMsg& p, hvt_msg_Cue& g, WireScratch&) { CopyField(g.text, p.text); }
void FromWireExtra(const hvt_msg_Cue& g, core::CueMsg& p) {
  CopyField(p.text, g.text);
  p.text.back() = 0;
}

#define HVT_DEFINE_CONVERT(N, T_, Q_)                                  \
  void ToWire(const core::N##Msg& p, hvt_msg_##N& g, WireScratch& s) { \
    HVT_FIELDS_##N(HVT_TO) ToWireExtra(p, g, s);                       \
  }                                                                    \
  void FromWire(const hvt_msg_##N& g, core::N##Msg& p) {               \
    HVT_FIELDS_##N(HVT_FROM) FromWireExtra(g, p);                      \
  }
HVT_MESSAGE_TYPES(HVT_DEFINE_CONVERT)
#undef HVT_DEFINE_CONVERT
#undef HVT_TO
#undef HVT_FROM

// ---- QoS ----------------------------------------------------------------------------------
dds_qos_t* MakeQos(const QosSettings& s) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, s.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_durability(q,
                      s.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, s.history_depth);
  dds_qset_deadline(q, s.deadline_ns > 0 ? s.deadline_ns : DDS_INFINITY);
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC,
                      s.liveliness_lease_ns > 0 ? s.liveliness_lease_ns : DDS_INFINITY);
  dds_qset_latency_budget(q, 0);  // non-zero turns on batching
  // High-rate state: a process never needs its own samples back (saves a copy per write).
  if (!s.reliable) dds_qset_ignorelocal(q, DDS_IGNORELOCAL_PARTICIPANT);
  return q;
}

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};

// Partitions are publisher/subscriber QoS: an endpoint with partitions gets its own
// publisher or subscriber (deleting it deletes the endpoint).
dds_entity_t MakeScope(dds_entity_t participant, const std::vector<std::string>& partitions,
                       bool publisher) {
  if (partitions.empty()) return participant;
  std::vector<const char*> names;
  for (const std::string& n : partitions) names.push_back(n.c_str());
  std::unique_ptr<dds_qos_t, QosDeleter> q(dds_create_qos());
  dds_qset_partition(q.get(), static_cast<uint32_t>(names.size()), names.data());
  const dds_entity_t e = publisher ? dds_create_publisher(participant, q.get(), nullptr)
                                   : dds_create_subscriber(participant, q.get(), nullptr);
  if (e < 0) throw std::runtime_error(DdsError("create publisher/subscriber", e));
  return e;
}

// ---- writer / reader ----------------------------------------------------------------------
template <class Plain, class Gen>
class CycloneWriter final : public RawWriter {
 public:
  CycloneWriter(dds_entity_t participant, dds_entity_t topic, const QosSettings& s,
                const EndpointOptions& o, std::string note)
      : note_(std::move(note)) {
    scope_ = MakeScope(participant, o.partitions, true);
    std::unique_ptr<dds_qos_t, QosDeleter> q(MakeQos(s));
    writer_ = dds_create_writer(scope_, topic, q.get(), nullptr);
    if (writer_ < 0) {
      if (scope_ != participant) dds_delete(scope_);
      throw std::runtime_error(DdsError("create writer", writer_));
    }
    if (scope_ == participant) scope_ = writer_;
    if (o.realtime_key_sample != nullptr) {
      // A registered instance is not created and collected again on every write.
      ToWire(*static_cast<const Plain*>(o.realtime_key_sample), wire_, scratch_);
      dds_instance_handle_t ih = 0;
      dds_register_instance(writer_, &ih, &wire_);
    }
  }
  ~CycloneWriter() override { dds_delete(scope_); }
  bool Write(const void* sample) noexcept override {
    ToWire(*static_cast<const Plain*>(sample), wire_, scratch_);
    return dds_write(writer_, &wire_) == DDS_RETCODE_OK;
  }
  std::string RealtimeNote() const override { return note_; }
  int MatchedReaders() const override {
    dds_publication_matched_status_t st{};
    dds_get_publication_matched_status(writer_, &st);
    return static_cast<int>(st.current_count);
  }

 private:
  std::string note_;
  dds_entity_t scope_ = 0;
  dds_entity_t writer_ = 0;
  Gen wire_{};
  WireScratch scratch_;
};

#if HVT_CYCLONE_RT
// The topic's sertype, which 0.10 does not expose: write one sample through a probe writer in
// a partition of its own to a probe reader of the same topic and take it as serdata
// (start-up only). Returns a new reference or nullptr.
const ddsi_sertype* ProbeSertype(dds_entity_t participant, dds_entity_t topic) {
  static std::atomic<int> probes{0};
  const std::vector<std::string> part = {"hvt.probe." + std::to_string(getpid()) + "." +
                                         std::to_string(probes.fetch_add(1))};
  const dds_entity_t pub = MakeScope(participant, part, true);
  const dds_entity_t sub = MakeScope(participant, part, false);
  const ddsi_sertype* type = nullptr;
  const dds_entity_t rd = dds_create_reader(sub, topic, nullptr, nullptr);
  const dds_entity_t wr = dds_create_writer(pub, topic, nullptr, nullptr);
  if (rd > 0 && wr > 0) {
    hvt_msg_HapticState zero{};
    if (dds_write(wr, &zero) == DDS_RETCODE_OK) {  // local delivery is synchronous
      ddsi_serdata* sd = nullptr;
      dds_sample_info_t info;
      if (dds_takecdr(rd, &sd, 1, &info, DDS_ANY_STATE) == 1 && sd != nullptr) {
        type = ddsi_sertype_ref(sd->type);
        ddsi_serdata_unref(sd);
      }
    }
  }
  dds_delete(pub);
  dds_delete(sub);
  return type;
}

// The loop's own HapticState writer without allocation: a small ring of serdata built at
// start-up from a sample with full padding (so its buffer fits every sample) and this writer's
// key, refilled in place and handed to dds_writecdr with an extra reference. A serdata is
// reused only when Cyclone has dropped every reference to it (refcount back to 1); when none
// is, the sample is dropped and counted (best effort), never allocated.
class CycloneStateRtWriter final : public RawWriter {
 public:
  static constexpr std::size_t kRing = 8;

  CycloneStateRtWriter(dds_entity_t participant, dds_entity_t topic, const QosSettings& s,
                       const EndpointOptions& o)
      : key_(static_cast<const core::HapticStateMsg*>(o.realtime_key_sample)->user_id) {
    type_ = ProbeSertype(participant, topic);
    if (type_ == nullptr) throw std::runtime_error("cyclonedds: cannot find the state sertype");
    scope_ = MakeScope(participant, o.partitions, true);
    std::unique_ptr<dds_qos_t, QosDeleter> q(MakeQos(s));
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_publication_matched(l, &CycloneStateRtWriter::OnMatched);
    writer_ = dds_create_writer(scope_, topic, q.get(), l);
    dds_delete_listener(l);
    if (writer_ < 0) {
      ddsi_sertype_unref(const_cast<ddsi_sertype*>(type_));
      if (scope_ != participant) dds_delete(scope_);
      throw std::runtime_error(DdsError("create writer", writer_));
    }
    if (scope_ == participant) scope_ = writer_;
    core::HapticStateMsg full = *static_cast<const core::HapticStateMsg*>(o.realtime_key_sample);
    dds_instance_handle_t ih = 0;
    ToWire(full, wire_, scratch_);
    dds_register_instance(writer_, &ih, &wire_);
    full.padding_bytes = 4096;
    ToWire(full, wire_, scratch_);
    for (ddsi_serdata*& d : ring_) {
      d = ddsi_serdata_from_sample(type_, SDK_DATA, &wire_);
      if (d == nullptr) throw std::runtime_error("cyclonedds: cannot build the serdata ring");
    }
  }
  ~CycloneStateRtWriter() override {
    dds_delete(scope_);  // first: drops the writer's references to the ring
    for (ddsi_serdata* d : ring_) {
      if (d != nullptr) ddsi_serdata_unref(d);
    }
    ddsi_sertype_unref(const_cast<ddsi_sertype*>(type_));
  }
  bool Write(const void* sample) noexcept override {
    const auto& p = *static_cast<const core::HapticStateMsg*>(sample);
    ToWire(p, wire_, scratch_);
    if (p.user_id != key_) {  // not the instance the ring was built for: the allocating path
      foreign_key_.fetch_add(1, std::memory_order_relaxed);
      return dds_write(writer_, &wire_) == DDS_RETCODE_OK;
    }
    for (std::size_t k = 0; k < kRing; ++k) {
      const std::size_t i = (next_ + k) % kRing;
      if (ddsrt_atomic_ld32(&ring_[i]->refc) != 1) continue;
      next_ = (i + 1) % kRing;
      auto* d = reinterpret_cast<ddsi_serdata_default*>(ring_[i]);
      d->pos = 0;
      dds_ostream_t os;
      dds_ostream_from_serdata_default(&os, d);
      const bool ok = dds_stream_write_sample(&os, &wire_,
                                              reinterpret_cast<const ddsi_sertype_default*>(type_));
      dds_ostream_add_to_serdata_default(&os, &d);  // d moves only if the buffer had grown
      ring_[i] = &d->c;
      if (!ok) return false;
      return dds_writecdr(writer_, ddsi_serdata_ref(ring_[i])) >= 0;  // consumes the new ref
    }
    misses_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  bool RealtimeSafe() const noexcept override { return true; }
  std::string RealtimeNote() const override {
    return "cyclonedds: preallocated serdata ring (" + std::to_string(misses_.load()) +
           " ring misses, " + std::to_string(foreign_key_.load()) + " foreign-key writes)";
  }
  int MatchedReaders() const override {
    dds_publication_matched_status_t st{};
    dds_get_publication_matched_status(writer_, &st);
    return static_cast<int>(st.current_count);
  }
  uint64_t MatchEvents() const noexcept override {
    return match_events_.load(std::memory_order_acquire);
  }

 private:
  static void OnMatched(dds_entity_t, const dds_publication_matched_status_t, void* self) {
    static_cast<CycloneStateRtWriter*>(self)->match_events_.fetch_add(1, std::memory_order_release);
  }
  std::atomic<uint64_t> match_events_{0};
  uint32_t key_;
  const ddsi_sertype* type_ = nullptr;
  dds_entity_t scope_ = 0;
  dds_entity_t writer_ = 0;
  std::array<ddsi_serdata*, kRing> ring_{};
  std::size_t next_ = 0;
  std::atomic<uint64_t> misses_{0};
  std::atomic<uint64_t> foreign_key_{0};
  hvt_msg_HapticState wire_{};
  WireScratch scratch_;
};
#endif  // HVT_CYCLONE_RT

template <class Plain, class Gen>
class CycloneReader final : public RawReader {
 public:
  CycloneReader(dds_entity_t participant, dds_entity_t topic, const QosSettings& s,
                const dds_topic_descriptor_t* desc, SampleCallback cb, const EndpointOptions& o)
      : desc_(desc), cb_(std::move(cb)) {
    scope_ = MakeScope(participant, o.partitions, false);
    std::unique_ptr<dds_qos_t, QosDeleter> q(MakeQos(s));
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_data_available(l, &CycloneReader::OnData);
    dds_lset_sample_lost(l, &CycloneReader::OnLost);
    reader_ = dds_create_reader(scope_, topic, q.get(), l);
    dds_delete_listener(l);
    if (reader_ < 0) {
      if (scope_ != participant) dds_delete(scope_);
      throw std::runtime_error(DdsError("create reader", reader_));
    }
    if (scope_ == participant) scope_ = reader_;
  }
  ~CycloneReader() override {
    dds_delete(scope_);  // waits for a listener call in flight
    dds_sample_free(&wire_, desc_, DDS_FREE_CONTENTS);
  }
  int MatchedWriters() const override {
    dds_subscription_matched_status_t st{};
    dds_get_subscription_matched_status(reader_, &st);
    return static_cast<int>(st.current_count);
  }
  uint64_t LostSamples() const override { return lost_.load(std::memory_order_relaxed); }

 private:
  static void OnData(dds_entity_t rd, void* arg) {
    auto* self = static_cast<CycloneReader*>(arg);
    void* samples[1] = {&self->wire_};
    dds_sample_info_t info[1];
    while (dds_take(rd, samples, info, 1, 1) > 0) {
      if (!info[0].valid_data) continue;
      const int64_t arrival = core::MonotonicNs();
      FromWire(self->wire_, self->plain_);
      self->cb_(&self->plain_, arrival);
    }
  }
  static void OnLost(dds_entity_t, const dds_sample_lost_status_t st, void* arg) {
    static_cast<CycloneReader*>(arg)->lost_.store(st.total_count, std::memory_order_relaxed);
  }

  const dds_topic_descriptor_t* desc_;
  SampleCallback cb_;
  dds_entity_t scope_ = 0;
  dds_entity_t reader_ = 0;
  Gen wire_{};
  Plain plain_;
  std::atomic<uint64_t> lost_{0};
};

// ---- DDS Security ---------------------------------------------------------------------------
// The plug-in libraries: by name (found on the loader's path), except where the Debian
// package keeps them in a private folder beside libddsc (…/libddsc0debian/), found at run time.
std::string SecurityLibrary(const char* name) {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&dds_create_participant), &info) && info.dli_fname) {
    std::string dir(info.dli_fname);
    dir = dir.substr(0, dir.rfind('/') + 1);
    const std::string debian = dir + "libddsc0debian/lib" + name + ".so";
    if (access(debian.c_str(), R_OK) == 0) return debian;
  }
  return name;
}

// The builtin plugins (dds_security_auth/ac/crypto) set by participant QoS properties.
void AddSecurityProperties(dds_qos_t* q, const SecurityFiles& f) {
  const std::string uri = "file:";
  dds_qset_prop(q, DDS_SEC_PROP_AUTH_LIBRARY_PATH, SecurityLibrary("dds_security_auth").c_str());
  dds_qset_prop(q, DDS_SEC_PROP_AUTH_LIBRARY_INIT, "init_authentication");
  dds_qset_prop(q, DDS_SEC_PROP_AUTH_LIBRARY_FINALIZE, "finalize_authentication");
  dds_qset_prop(q, DDS_SEC_PROP_CRYPTO_LIBRARY_PATH,
                SecurityLibrary("dds_security_crypto").c_str());
  dds_qset_prop(q, DDS_SEC_PROP_CRYPTO_LIBRARY_INIT, "init_crypto");
  dds_qset_prop(q, DDS_SEC_PROP_CRYPTO_LIBRARY_FINALIZE, "finalize_crypto");
  dds_qset_prop(q, DDS_SEC_PROP_ACCESS_LIBRARY_PATH, SecurityLibrary("dds_security_ac").c_str());
  dds_qset_prop(q, DDS_SEC_PROP_ACCESS_LIBRARY_INIT, "init_access_control");
  dds_qset_prop(q, DDS_SEC_PROP_ACCESS_LIBRARY_FINALIZE, "finalize_access_control");
  dds_qset_prop(q, DDS_SEC_PROP_AUTH_IDENTITY_CA, (uri + f.identity_ca).c_str());
  dds_qset_prop(q, DDS_SEC_PROP_AUTH_IDENTITY_CERT, (uri + f.identity_certificate).c_str());
  dds_qset_prop(q, DDS_SEC_PROP_AUTH_PRIV_KEY, (uri + f.private_key).c_str());
  dds_qset_prop(q, DDS_SEC_PROP_ACCESS_PERMISSIONS_CA, (uri + f.permissions_ca).c_str());
  dds_qset_prop(q, DDS_SEC_PROP_ACCESS_GOVERNANCE, (uri + f.governance).c_str());
  dds_qset_prop(q, DDS_SEC_PROP_ACCESS_PERMISSIONS, (uri + f.permissions).c_str());
}

class CycloneParticipant final : public Participant {
 public:
  explicit CycloneParticipant(const TransportConfig& c) : secure_(!c.security_dir.empty()) {
    Domain& dom = TheDomain();
    std::lock_guard<std::mutex> lock(dom.mu);
    if (!dom.created) {
      const std::string xml = CycloneDdsConfigXml(c);
      const dds_entity_t d =
          dds_create_domain(static_cast<dds_domainid_t>(c.domain_id), xml.c_str());
      if (d < 0 && d != DDS_RETCODE_PRECONDITION_NOT_MET) {
        throw std::runtime_error(DdsError("create domain", d));
      }
      dom.created = true;
      dom.handle = d > 0 ? d : 0;
    }
    std::unique_ptr<dds_qos_t, QosDeleter> pq(dds_create_qos());
    if (!c.security_dir.empty()) AddSecurityProperties(pq.get(), ResolveSecurityFiles(c));
    participant_ =
        dds_create_participant(static_cast<dds_domainid_t>(c.domain_id), pq.get(), nullptr);
    if (participant_ < 0) {
      if (!c.security_dir.empty()) {  // the user's documents: invalid, expired, badly signed
        throw core::InputError("--secure: cyclonedds refused the documents of " + c.security_dir +
                               " for identity '" + c.security_identity + "' (" +
                               dds_strretcode(participant_) +
                               "; the vendor's log line above says why)");
      }
      throw std::runtime_error(DdsError("create participant", participant_));
    }
    ++dom.participants;
  }
  ~CycloneParticipant() override {
    dds_delete(participant_);
    // The last participant also stops the domain's threads: left running past main(), a
    // receive thread decrypting a peer's packet races OpenSSL's exit-time cleanup (SIGSEGV in
    // EVP_CipherInit_ex seen with --secure).
    Domain& dom = TheDomain();
    std::lock_guard<std::mutex> lock(dom.mu);
    if (--dom.participants == 0 && dom.handle > 0) {
      dds_delete(dom.handle);
      dom.handle = 0;
      dom.created = false;
    }
  }
  Vendor vendor() const noexcept override { return Vendor::kCycloneDds; }

  using Participant::CreateReader;
  using Participant::CreateWriter;

  std::unique_ptr<RawWriter> CreateWriter(const TopicSpec& t, const EndpointOptions& o) override {
    const QosSettings s = EffectiveSettings(t.qos);
    const dds_entity_t topic = GetTopic(t);
    std::string note = "cyclonedds: dds_write allocates a serdata per sample";
    if (t.type == MessageType::kHapticState && o.realtime_key_sample != nullptr && secure_) {
      note = "cyclonedds: DDS Security encrypts in every write (allocates): no real-time path";
    } else if (t.type == MessageType::kHapticState && o.realtime_key_sample != nullptr) {
#if HVT_CYCLONE_RT
      const char* env = std::getenv("HVT_CYCLONE_RT");
      if (env == nullptr || std::strcmp(env, "off") != 0) {
        return std::make_unique<CycloneStateRtWriter>(participant_, topic, s, o);
      }
      note = "cyclonedds: real-time write path switched off (HVT_CYCLONE_RT=off)";
#else
      note = "cyclonedds: built against Cyclone DDS " DDS_VERSION
             ", the preallocated write path is pinned to 0.10.2";
#endif
    }
    switch (t.type) {
#define HVT_WRITER_CASE(N, T_, Q_)                                                               \
  case MessageType::k##N:                                                                        \
    return std::make_unique<CycloneWriter<core::N##Msg, hvt_msg_##N>>(participant_, topic, s, o, \
                                                                      note);
      HVT_MESSAGE_TYPES(HVT_WRITER_CASE)
#undef HVT_WRITER_CASE
    }
    throw std::logic_error("cyclonedds: unknown message type");
  }

  std::unique_ptr<RawReader> CreateReader(const TopicSpec& t, SampleCallback cb,
                                          const EndpointOptions& o) override {
    const QosSettings s = EffectiveSettings(t.qos);
    const dds_entity_t topic = GetTopic(t);
    const dds_topic_descriptor_t* d = Descriptor(t.type);
    switch (t.type) {
#define HVT_READER_CASE(N, T_, Q_)                                                               \
  case MessageType::k##N:                                                                        \
    return std::make_unique<CycloneReader<core::N##Msg, hvt_msg_##N>>(participant_, topic, s, d, \
                                                                      std::move(cb), o);
      HVT_MESSAGE_TYPES(HVT_READER_CASE)
#undef HVT_READER_CASE
    }
    throw std::logic_error("cyclonedds: unknown message type");
  }

 private:
  // One Cyclone domain per process, created with this project's XML by the first participant.
  struct Domain {
    std::mutex mu;
    bool created = false;
    dds_entity_t handle = 0;
    int participants = 0;
  };
  static Domain& TheDomain() {
    static Domain d;
    return d;
  }
  static const dds_topic_descriptor_t* Descriptor(MessageType m) {
    switch (m) {
#define HVT_DESCRIPTOR_CASE(N, T_, Q_) \
  case MessageType::k##N:              \
    return &hvt_msg_##N##_desc;
      HVT_MESSAGE_TYPES(HVT_DESCRIPTOR_CASE)
#undef HVT_DESCRIPTOR_CASE
    }
    return nullptr;
  }
  dds_entity_t GetTopic(const TopicSpec& t) {
    // dds_create_topic returns the existing topic for the same name and type.
    const dds_entity_t topic =
        dds_create_topic(participant_, Descriptor(t.type), t.name, nullptr, nullptr);
    if (topic < 0)
      throw std::runtime_error(DdsError((std::string("create topic ") + t.name).c_str(), topic));
    return topic;
  }

  dds_entity_t participant_ = 0;
  bool secure_ = false;  ///< DDS Security on: the crypto plug-in allocates in every write
};

}  // namespace

namespace internal {
std::unique_ptr<Participant> CreateCycloneDdsParticipant(const TransportConfig& c) {
  return std::make_unique<CycloneParticipant>(c);
}
}  // namespace internal

}  // namespace hvt::transport
