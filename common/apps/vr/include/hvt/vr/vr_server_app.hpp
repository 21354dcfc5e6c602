#pragma once
// vr_server (thesis Computer I): collision detection per pose for every user, Contact out,
// SceneState for viewers at 60 Hz.
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "hvt/collision/collision_world.hpp"
#include "hvt/collision/contact_query.hpp"
#include "hvt/collision/triangle_mesh.hpp"
#include "hvt/rt/histogram.hpp"
#include "hvt/transport/typed.hpp"

namespace hvt::vr {

/// The drilling scene's world: the skull placed so that the tool axis through the world origin
/// (+z, where every simulated display starts) meets its surface `gap_m` ahead of the tip, or at
/// `skull_at`; the drill as the tool. Builds the FCL hierarchies (may take a second).
std::shared_ptr<const collision::CollisionWorld> MakeDrillingWorld(
    collision::TriangleMesh skull, collision::TriangleMesh drill, double gap_m = 0.02,
    collision::BoundingVolume bv = collision::BoundingVolume::kOBBRSS,
    const std::optional<Eigen::Vector3d>& skull_at = std::nullopt);

struct VrServerConfig {
  std::string scene_name = "drilling";
  double scene_rate_hz = 60.0;
  std::size_t max_users = 8;
};

class VrServer {
 public:
  VrServer(const VrServerConfig& config, transport::Participant& participant,
           std::shared_ptr<const collision::CollisionWorld> world);
  ~VrServer();
  void Start();
  void Stop();
  [[nodiscard]] nlohmann::json StatsJson() const;
  /// Every user's latest pose and screen state (a copy; for the 3D view).
  [[nodiscard]] std::vector<core::HapticStateMsg> LatestStates() const;
  const collision::CollisionWorld& world() const noexcept { return *world_; }

 private:
  struct User {
    explicit User(std::shared_ptr<const collision::CollisionWorld> w) : query(std::move(w)) {}
    collision::ContactQuery query;
    core::HapticStateMsg last{};
    uint64_t last_sequence = 0;  ///< of the current incarnation
    uint64_t incarnation = 0;
    uint64_t restarts = 0;  ///< new incarnations after the first
    uint64_t poses = 0, invalid = 0, out_of_order = 0, contacts_started = 0;
    uint64_t contacts_written = 0;  ///< only its receive thread writes it
  };
  // Runs on the transport's receive thread: one contact query per new pose.
  void OnPose(const core::HapticStateMsg& m, int64_t arrival_ns);
  void PublishScene();

  VrServerConfig config_;
  std::shared_ptr<const collision::CollisionWorld> world_;
  mutable std::mutex mu_;  // users_ (receive thread vs scene thread); never held across DDS writes
  std::map<uint32_t, std::unique_ptr<User>> users_;
  uint64_t refused_users_ = 0;
  rt::Histogram query_time_;  // pose hand-over → Contact written
  // Contact writes to each user before its writes' allocations are counted.
  static constexpr uint64_t kWriteWarmup = 200;
  std::atomic<uint64_t> contact_writes_{0};
  std::atomic<uint64_t> contact_write_allocations_{0};
  std::atomic<uint64_t> write_failures_{0};  ///< Contact/SceneState writes the vendor refused
  std::unique_ptr<transport::Writer<core::ContactMsg>> contact_writer_;
  std::unique_ptr<transport::Writer<core::SceneStateMsg>> scene_writer_;
  std::unique_ptr<transport::RawReader> pose_reader_;
  core::SceneStateMsg scene_{};
  std::atomic<bool> stop_{false};
  std::thread scene_thread_;
};

}  // namespace hvt::vr
