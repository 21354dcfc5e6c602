#pragma once
/// Every topic name and QoS profile of the system, in one place (DESIGN.md "Transport").

#include <cstdint>

namespace hvt::transport {

/// The message types that can travel. Each maps to one IDL struct (hvt::msg::<Type>).
enum class MessageType : uint8_t {
  kHapticState, kContact, kSceneState, kTrainingCommand, kCue, kTrialEvent, kTrialResult
};

/// Named QoS profiles. The numbers are the same on both vendors.
enum class QosProfile : uint8_t {
  /// High-rate state: best effort, keep-last 1, volatile, reader deadline 5 ms,
  /// automatic liveliness 100 ms, latency budget 0, synchronous publishing.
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
      return {false, false, 1, 5'000'000, 100'000'000};
    case QosProfile::kCommand:
      return {true, true, 64, 0, 0};
    case QosProfile::kScene:
      return {false, false, 1, 0, 0};
  }
  return {false, false, 1, 0, 0};
}

struct TopicSpec {
  const char* name;
  MessageType type;
  QosProfile qos;
};

inline constexpr TopicSpec kHapticStateTopic{"hvt_haptic_state", MessageType::kHapticState,
                                             QosProfile::kState};
inline constexpr TopicSpec kContactTopic{"hvt_contact", MessageType::kContact,
                                         QosProfile::kState};
inline constexpr TopicSpec kSceneStateTopic{"hvt_scene_state", MessageType::kSceneState,
                                            QosProfile::kScene};
inline constexpr TopicSpec kTrainingCommandTopic{"hvt_training_command",
                                                 MessageType::kTrainingCommand,
                                                 QosProfile::kCommand};
inline constexpr TopicSpec kCueTopic{"hvt_cue", MessageType::kCue, QosProfile::kCommand};
inline constexpr TopicSpec kTrialEventTopic{"hvt_trial_event", MessageType::kTrialEvent,
                                            QosProfile::kCommand};
inline constexpr TopicSpec kTrialResultTopic{"hvt_trial_result", MessageType::kTrialResult,
                                             QosProfile::kCommand};

}  // namespace hvt::transport
