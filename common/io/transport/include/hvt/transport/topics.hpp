#pragma once
/// Every topic name and QoS profile of the system, in one place. Explained for readers in
/// docs/architecture.md, "Topics and QoS".

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace hvt::transport {

/// Named QoS profiles. The numbers are the same on both vendors.
enum class QosProfile : uint8_t {
  /// High-rate state: best effort, keep-last 1, volatile, latency budget 0, synchronous
  /// publishing; no DDS deadline and infinite liveliness (measured: README "The 1 kHz thread";
  /// the loop's own staleness watchdog guards the user).
  kState,
  /// Commands, configuration, cues and trial events/results: reliable, transient-local,
  /// keep-last 64, so a late joiner gets the current configuration.
  kCommand,
  /// Viewer data (60 Hz scene): best effort, keep-last 1, volatile.
  kScene,
};

struct QosSettings {
  bool reliable;
  bool transient_local;
  int32_t history_depth;
  int64_t deadline_ns;          ///< 0 = infinite
  int64_t liveliness_lease_ns;  ///< 0 = infinite
};

constexpr QosSettings SettingsOf(QosProfile p) {
  switch (p) {
    case QosProfile::kState:
      return {false, false, 1, 0, 0};
    case QosProfile::kCommand:
      return {true, true, 64, 0, 0};
    case QosProfile::kScene:
      return {false, false, 1, 0, 0};
  }
  return {false, false, 1, 0, 0};
}

/// The settings the backends apply (both vendors call this, so mixed pairs stay
/// requested/offered compatible): SettingsOf(p), except that for kState the environment
/// variable HVT_STATE_DEADLINE_MS=N (benchmarks only, latency_bench --compare-deadline) sets
/// the former DDS deadline of N ms and an automatic liveliness lease of 20·N ms.
QosSettings EffectiveSettings(QosProfile p);

/// The one table of message types (X-macro): X(Name, topic name, QoS profile). Each row is a
/// plain struct core::<Name>Msg (hvt/core/messages.hpp), an IDL struct hvt::msg::<Name>
/// (idl/hvt_types.idl), its field list HVT_FIELDS_<Name> (src/transport_fields_internal.hpp),
/// MessageType::k<Name> and the topic k<Name>Topic. The enum, the topics, the type traits,
/// both vendors' backends and the transport probe expand this table, so a new message type is
/// one row here plus its struct in the IDL and in messages.hpp, its field list, and its probe
/// values.
// clang-format off
#define HVT_MESSAGE_TYPES(X)                                  \
  X(HapticState,     "hvt_haptic_state",     kState)          \
  X(Contact,         "hvt_contact",          kState)          \
  X(SceneState,      "hvt_scene_state",      kScene)          \
  X(TrainingCommand, "hvt_training_command", kCommand)        \
  X(Cue,             "hvt_cue",              kCommand)        \
  X(TrialEvent,      "hvt_trial_event",      kCommand)        \
  X(TrialResult,     "hvt_trial_result",     kCommand)
// clang-format on

/// The message types that can travel. Each maps to one IDL struct (hvt::msg::<Type>).
enum class MessageType : uint8_t {
#define HVT_MESSAGE_ENUM(Name, topic, qos) k##Name,
  HVT_MESSAGE_TYPES(HVT_MESSAGE_ENUM)
#undef HVT_MESSAGE_ENUM
};

/// How many rows the table has.
inline constexpr std::size_t kMessageTypeCount = 0
#define HVT_MESSAGE_COUNT(Name, topic, qos) +1
    HVT_MESSAGE_TYPES(HVT_MESSAGE_COUNT)
#undef HVT_MESSAGE_COUNT
    ;

/// The type's name as in the IDL ("HapticState"); "?" for a value outside the table.
constexpr const char* MessageTypeName(MessageType t) noexcept {
  switch (t) {
#define HVT_MESSAGE_NAME(Name, topic, qos) \
  case MessageType::k##Name:               \
    return #Name;
    HVT_MESSAGE_TYPES(HVT_MESSAGE_NAME)
#undef HVT_MESSAGE_NAME
  }
  return "?";
}

struct TopicSpec {
  const char* name;
  MessageType type;
  QosProfile qos;
};

/// k<Name>Topic for every row of HVT_MESSAGE_TYPES.
#define HVT_MESSAGE_TOPIC(Name, topic, qos) \
  inline constexpr TopicSpec k##Name##Topic{topic, MessageType::k##Name, QosProfile::qos};
HVT_MESSAGE_TYPES(HVT_MESSAGE_TOPIC)
#undef HVT_MESSAGE_TOPIC

/// Every topic, in table order.
inline constexpr TopicSpec kAllTopics[] = {
#define HVT_MESSAGE_TOPIC_REF(Name, topic, qos) k##Name##Topic,
    HVT_MESSAGE_TYPES(HVT_MESSAGE_TOPIC_REF)
#undef HVT_MESSAGE_TOPIC_REF
};

/// State-topic partitions. Each user's HapticState writer publishes in StatePartition(user);
/// a user's peer reader subscribes to StatePartition(peer), so no process ever matches its own
/// state writer (Fast DDS would deliver to such a reader inside write(), allocating). Readers
/// of every user (vr_server, loggers) subscribe to kAllStatePartitions. Partitions are
/// standard QoS: Fast DDS and Cyclone DDS match them, wildcards included, across vendors.
inline constexpr const char* kAllStatePartitions = "hvt.user.*";
inline std::string StatePartition(std::string_view user) {
  return std::string("hvt.user.") + std::string(user);
}
/// A haptic node's presence (its name and incarnation on the state topic, a few times a
/// second, from a non-real-time thread) goes to PresencePartition(user), where the node also
/// listens: a second live node under the same name is heard there (twin watch). No state
/// reader matches it (kAllStatePartitions is hvt.user.*), and under DDS Security each identity
/// may publish state only in its own user's two partitions (launch-scripts/security-setup).
inline std::string PresencePartition(std::string_view user) {
  return std::string("hvt.presence.") + std::string(user);
}

}  // namespace hvt::transport
