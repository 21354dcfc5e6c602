#pragma once
/// Plain, fixed-size mirrors of the DDS types in idl/hvt_types.idl. Transport backends copy
/// between these and the vendor's generated types; nothing else sees generated code.
/// Every struct is trivially copyable (no heap), so it can cross the real-time boundary
/// through a latest-value slot. Units SI; frames world unless named otherwise.

#include <array>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <type_traits>

namespace hvt::core {

inline constexpr std::size_t kNameLength = 16;
/// NUL-padded fixed-size name, as on the wire (char[16]).
using Name = std::array<char, kNameLength>;

/// Copies at most kNameLength-1 characters of `s` (longer names are refused by the callers
/// that take user input: see IsValidUserName).
Name MakeName(std::string_view s) noexcept;
std::string_view NameView(const Name& n) noexcept;

/// A user name the product accepts: 1 to kNameLength-1 (15) characters, each of
/// [A-Za-z0-9_-]. Names from the command line outside this are refused (exit 2); names
/// received over DDS outside it are marked invalid wherever they are shown. Real-time safe.
bool IsValidUserName(std::string_view name) noexcept;
/// The accepted form, for error messages.
inline constexpr const char* kUserNameRule = "1-15 characters of A-Z a-z 0-9 _ -";

/// FNV-1a of a user name: the DDS key of HapticState/Contact.
uint32_t UserId(std::string_view name) noexcept;

enum class WireRole : uint32_t { kStudent = 0, kTrainer = 1, kModel = 2 };
enum class WireDeviceMode : uint32_t { kIdle = 0, kImpedance = 1, kAdmittance = 2, kFault = 3 };

using Vec3 = std::array<double, 3>;
using Quat = std::array<double, 4>;  ///< w, x, y, z

struct HapticStateMsg {
  uint32_t user_id = 0;
  Name user_name{};
  WireRole role = WireRole::kStudent;
  WireDeviceMode device_mode = WireDeviceMode::kIdle;
  uint64_t sequence_number = 0;
  int64_t send_time_ns = 0;
  Vec3 position{};
  Quat orientation{1.0, 0.0, 0.0, 0.0};
  Vec3 linear_velocity{};
  Vec3 angular_velocity{};
  Vec3 measured_force{};
  Vec3 measured_torque{};
  Vec3 commanded_force{};
  double passivity_energy = 0.0;
  uint32_t scene_state = 0;
  uint64_t peer_sequence = 0;
  /// Length of the opaque `padding` octet sequence on the wire (benchmark payload sizing).
  uint16_t padding_bytes = 0;
  // Scene state for viewers and the trainer console.
  double progress = 0.0;                ///< [m] depth past entry / button travel
  double indicator_force = 0.0;         ///< [N]
  double indicator_velocity = 0.0;      ///< [m/s]
  double indicator_acceleration = 0.0;  ///< [m/s^2]
  uint8_t force_indicator = 0;          ///< 0 off, 1 too small, 2 correct, 3 too large
  uint8_t acoustic_cue = 0;             ///< 0 none, 1 too small, 2 drilling, 3 excessive
  bool end_position_warning = false;
  uint32_t scene_events = 0;  ///< SceneEvent bits of this tick
  Vec3 deflection{};          ///< [m]
  // Fault handling.
  uint64_t incarnation = 0;          ///< random per process start; 0 = not set
  double coupling_energy_in = 0.0;   ///< [J] cumulative, into the user-user coupling (TDPA)
  double coupling_energy_out = 0.0;  ///< [J] cumulative, out of the coupling (TDPA)
  /// The publisher's DDS: 0 unknown, 1 Fast DDS, 2 Cyclone DDS, 3 in-process
  /// (transport::WireVendor / WireVendorName).
  uint8_t vendor = 0;
  /// The user's active training strategy: index in training::StrategyNames(), 255 = unknown
  /// (the 3D view draws the trainer's avatar under FD only).
  uint8_t strategy = 255;
};

struct ContactMsg {
  uint32_t user_id = 0;
  bool in_contact = false;
  uint32_t object_id = 0;
  Vec3 entry_point{};
  Vec3 normal{0.0, 0.0, 1.0};
  Vec3 axis{0.0, 0.0, 1.0};
  double depth = 0.0;
  uint64_t pose_sequence = 0;
  int64_t pose_send_time_ns = 0;
  int64_t send_time_ns = 0;
};

struct ObjectPoseMsg {
  uint32_t object_id = 0;
  Vec3 position{};
  Quat orientation{1.0, 0.0, 0.0, 0.0};
};

inline constexpr std::size_t kMaxSceneObjects = 16;
inline constexpr std::size_t kMaxSceneUsers = 4;

struct SceneStateMsg {
  uint64_t sequence_number = 0;
  int64_t send_time_ns = 0;
  Name scene_name{};
  uint32_t scene_state = 0;
  uint32_t object_count = 0;
  std::array<ObjectPoseMsg, kMaxSceneObjects> objects{};
  uint32_t user_count = 0;
  std::array<HapticStateMsg, kMaxSceneUsers> users{};
};

enum class CommandKind : uint32_t {
  kConfigure = 0,
  kStartTrial,
  kStopTrial,
  kSetStrategy,
  kSetParameter,
  kLoadModel,
  kShutdown
};

struct TrainingCommandMsg {
  uint64_t sequence_number = 0;
  int64_t send_time_ns = 0;
  CommandKind kind = CommandKind::kConfigure;
  Name target_user{};
  Name scenario{};
  Name strategy{};
  std::array<char, 32> parameter{};
  double value = 0.0;
  uint32_t trial = 0;
  std::array<char, 257> text{};  ///< string<256> on the wire, NUL-terminated
};

enum class CueKind : uint32_t { kNone = 0, kVisual, kAcoustic, kHaptic, kVerbal };

struct CueMsg {
  uint64_t sequence_number = 0;
  int64_t send_time_ns = 0;
  Name target_user{};
  CueKind kind = CueKind::kNone;
  uint32_t code = 0;
  double intensity = 0.0;
  std::array<char, 129> text{};  ///< string<128> on the wire
};

enum class TrialEventKind : uint32_t {
  kTrialStart = 0,
  kSimStart,
  kDrillStart,
  kSimStop,
  kEndPoint,
  kOvershoot,
  kTimeLimit,
  kTrialStop,
  kLayerChange,
  kPeerLost,
  kPeerBack,
  kContactLost,
  kContactBack,
  kDuplicateUser,
  kStrategySwitch,
  kModelPause,
  kModelPlay
};

struct TrialEventMsg {
  uint64_t sequence_number = 0;
  int64_t send_time_ns = 0;
  Name user_name{};
  uint32_t trial = 0;
  TrialEventKind kind = TrialEventKind::kTrialStart;
  double trial_time = 0.0;
  Vec3 position{};
  double force = 0.0;
  /// HapticState.sequence_number of the tick that raised the event (0: not from a loop).
  uint64_t sample_sequence = 0;
};

struct TrialResultMsg {
  uint64_t sequence_number = 0;
  int64_t send_time_ns = 0;
  Name user_name{};
  uint32_t trial = 0;
  bool success = false;
  double skill_level = 0.0;
  std::array<double, 7> features{};
  double distance = 0.0;
  double t_sim_start = 0.0;
  double t_drill_start = 0.0;
  double t_sim_stop = 0.0;
  uint32_t flags = 0;  ///< trial.flags (kTrialFlag* below; eval_logger README)
};

/// Bits of TrialResultMsg::flags / eval_logger's trial.flags that a consumer of results
/// needs (the others: nodes/eval_logger/README.md).
inline constexpr uint32_t kTrialFlagStartedInContact = 512;    ///< not a valid trial
inline constexpr uint32_t kTrialFlagSamplesIncomplete = 1024;  ///< evaluated after the wait
inline constexpr uint32_t kTrialFlagTrainer = 2048;  ///< a trainer's / model's reference trial

/// Copies a NUL-terminated text into a fixed char array, truncating.
template <std::size_t N>
void SetText(std::array<char, N>& dst, std::string_view s) noexcept {
  const std::size_t n = s.size() < N - 1 ? s.size() : N - 1;
  std::memcpy(dst.data(), s.data(), n);
  std::memset(dst.data() + n, 0, N - n);
}
template <std::size_t N>
std::string_view TextView(const std::array<char, N>& a) noexcept {
  return std::string_view(a.data(), strnlen(a.data(), N));
}

static_assert(std::is_trivially_copyable_v<HapticStateMsg>);
static_assert(std::is_trivially_copyable_v<SceneStateMsg>);
static_assert(std::is_trivially_copyable_v<TrainingCommandMsg>);

}  // namespace hvt::core
