#pragma once
/// Every topic name and QoS profile of the system, in one place (DESIGN.md "Transport").

#include <cstdint>
#include <string>
#include <string_view>

namespace hvt::transport {

/// The message types that can travel. Each maps to one IDL struct (hvt::msg::<Type>).
enum class MessageType : uint8_t {
  kHapticState,
  kContact,
  kSceneState,
  kTrainingCommand,
  kCue,
  kTrialEvent,
  kTrialResult
};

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

struct TopicSpec {
  const char* name;
  MessageType type;
  QosProfile qos;
};

inline constexpr TopicSpec kHapticStateTopic{"hvt_haptic_state", MessageType::kHapticState,
                                             QosProfile::kState};
inline constexpr TopicSpec kContactTopic{"hvt_contact", MessageType::kContact, QosProfile::kState};
inline constexpr TopicSpec kSceneStateTopic{"hvt_scene_state", MessageType::kSceneState,
                                            QosProfile::kScene};
inline constexpr TopicSpec kTrainingCommandTopic{
    "hvt_training_command", MessageType::kTrainingCommand, QosProfile::kCommand};
inline constexpr TopicSpec kCueTopic{"hvt_cue", MessageType::kCue, QosProfile::kCommand};
inline constexpr TopicSpec kTrialEventTopic{"hvt_trial_event", MessageType::kTrialEvent,
                                            QosProfile::kCommand};
inline constexpr TopicSpec kTrialResultTopic{"hvt_trial_result", MessageType::kTrialResult,
                                             QosProfile::kCommand};

/// State-topic partitions. Each user's HapticState writer publishes in StatePartition(user);
/// a user's peer reader subscribes to StatePartition(peer), so no process ever matches its own
/// state writer (Fast DDS would deliver to such a reader inside write(), allocating). Readers
/// of every user (vr_server, loggers) subscribe to kAllStatePartitions. Partitions are
/// standard QoS: Fast DDS and Cyclone DDS match them, wildcards included, across vendors.
inline constexpr const char* kAllStatePartitions = "hvt.user.*";
inline std::string StatePartition(std::string_view user) {
  return std::string("hvt.user.") + std::string(user);
}

}  // namespace hvt::transport
