#include "hvt/vr/vr_server_app.hpp"

#include <chrono>
#include <cmath>

#include "hvt/core/clock.hpp"
#include "hvt/rt/alloc_counter.hpp"
#include "hvt/vr/pose_contact.hpp"

namespace hvt::vr {

namespace {
// Places the skull so that the tool axis through the world origin (+z, where every simulated
// display starts) meets its surface `gap_m` ahead of the tip.
Eigen::Isometry3d PlaceOnAxis(const collision::TriangleMesh& mesh, double gap_m) {
  const Eigen::AlignedBox3d box = mesh.Bounds();
  const Eigen::Vector3d c = box.center();
  double zmin = box.max().z();
  double best_r = 1e9;
  for (const auto& v : mesh.vertices_m) {
    const double r = std::hypot(v.x() - c.x(), v.y() - c.y());
    if (r < 0.005 && v.z() < zmin) zmin = v.z();
    best_r = std::min(best_r, r);
  }
  if (zmin == box.max().z()) zmin = box.min().z();  // no vertex near the axis: use the bounds
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(-c.x(), -c.y(), gap_m - zmin);
  return X;
}
}  // namespace

std::shared_ptr<const collision::CollisionWorld> MakeDrillingWorld(
    collision::TriangleMesh skull_mesh, collision::TriangleMesh drill_mesh, double gap_m,
    collision::BoundingVolume bv, const std::optional<Eigen::Vector3d>& skull_at) {
  collision::SceneObject skull;
  skull.id = 1;
  skull.name = "skull";
  skull.mesh = std::move(skull_mesh);
  if (skull_at) {
    skull.X_WO.translation() = *skull_at;
  } else {
    skull.X_WO = PlaceOnAxis(skull.mesh, gap_m);
  }
  collision::ToolModel tool;
  tool.mesh = std::move(drill_mesh);
  collision::CollisionWorldConfig wc;
  wc.bounding_volume = bv;
  std::vector<collision::SceneObject> objects;
  objects.push_back(std::move(skull));
  return collision::CollisionWorld::Create(std::move(objects), std::move(tool), wc);
}

VrServer::VrServer(const VrServerConfig& config, transport::Participant& participant,
                   std::shared_ptr<const collision::CollisionWorld> world)
    : config_(config), world_(std::move(world)) {
  contact_writer_ =
      std::make_unique<transport::Writer<core::ContactMsg>>(participant, transport::kContactTopic);
  scene_writer_ = std::make_unique<transport::Writer<core::SceneStateMsg>>(
      participant, transport::kSceneStateTopic);
  scene_.scene_name = core::MakeName(config.scene_name);
  scene_.object_count =
      static_cast<uint32_t>(std::min(world_->NumObjects(), core::kMaxSceneObjects));
  for (uint32_t i = 0; i < scene_.object_count; ++i) {
    const auto& o = world_->Object(i);
    scene_.objects[i].object_id = o.id;
    const Eigen::Vector3d t = o.X_WO.translation();
    const Eigen::Quaterniond q(o.X_WO.rotation());
    scene_.objects[i].position = {t.x(), t.y(), t.z()};
    scene_.objects[i].orientation = {q.w(), q.x(), q.y(), q.z()};
  }
  transport::CheckTopicType<core::HapticStateMsg>(transport::kHapticStateTopic);
  // Every user's state: each user writes in its own partition (topics.hpp).
  transport::EndpointOptions all;
  all.partitions = {transport::kAllStatePartitions};
  pose_reader_ = participant.CreateReader(
      transport::kHapticStateTopic,
      [this](const void* s, int64_t arrival_ns) {
        OnPose(*static_cast<const core::HapticStateMsg*>(s), arrival_ns);
      },
      all);
}

VrServer::~VrServer() {
  Stop();
  pose_reader_.reset();  // no callback after this
}

void VrServer::Start() {
  scene_thread_ = std::thread([this] {
    const auto period = std::chrono::duration<double>(1.0 / config_.scene_rate_hz);
    auto next = std::chrono::steady_clock::now();
    while (!stop_.load()) {
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      std::this_thread::sleep_until(next);
      PublishScene();
    }
  });
}

void VrServer::Stop() {
  stop_.store(true);
  if (scene_thread_.joinable()) scene_thread_.join();
}

void VrServer::OnPose(const core::HapticStateMsg& m, int64_t arrival_ns) {
  User* u = nullptr;
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = users_.find(m.user_id);
    if (it == users_.end()) {
      if (users_.size() >= config_.max_users) {
        ++refused_users_;
        return;
      }
      it = users_.emplace(m.user_id, std::make_unique<User>(world_)).first;
    }
    u = it->second.get();
    if (m.incarnation != u->incarnation) {  // a restarted node counts from 1 again
      if (u->poses != 0) ++u->restarts;
      u->incarnation = m.incarnation;
      u->last_sequence = 0;
    }
    if (u->last_sequence != 0 && m.sequence_number <= u->last_sequence) {
      ++u->out_of_order;  // stale or replayed: never answer with an older pose
      return;
    }
    u->last_sequence = m.sequence_number;
    u->last = m;
    u->last.padding_bytes = 0;
    ++u->poses;
  }
  // The query itself runs outside the lock: only this receive thread touches u->query.
  core::ContactMsg out;
  const collision::ContactStatus st = AnswerPose(u->query, m, out);
  if (st == collision::ContactStatus::kInvalidPose) {
    ++u->invalid;  // NaN/inf/out-of-range pose: never answered, the latch is kept
    return;
  }
  if (st == collision::ContactStatus::kContactStarted) ++u->contacts_started;
  // The Contact goes out inline from this receive thread (two hops, one query per round trip).
  // Proof that the write allocates nothing once warm: counted around the write only (an
  // over-count if two receive threads write at once, never an under-count). Warm per user: the
  // first Contact to a user adds its instance to the writer's history (Fast DDS allocates a
  // map node there, find_or_add_key), and a user may join long after the first.
  contact_writes_.fetch_add(1, std::memory_order_relaxed);
  const bool counted = u->contacts_written++ >= kWriteWarmup;
  const uint64_t before = counted ? rt::AllocCounter::ArmedAllocations() : 0;
  if (counted) rt::AllocCounter::ArmThisThread();
  if (!contact_writer_->Write(out)) write_failures_.fetch_add(1, std::memory_order_relaxed);
  if (counted) {
    rt::AllocCounter::DisarmThisThread();
    contact_write_allocations_.fetch_add(rt::AllocCounter::ArmedAllocations() - before,
                                         std::memory_order_relaxed);
  }
  query_time_.Record(out.send_time_ns - arrival_ns);
}

void VrServer::PublishScene() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    scene_.user_count = 0;
    for (const auto& [id, u] : users_) {
      if (scene_.user_count >= core::kMaxSceneUsers) break;
      scene_.users[scene_.user_count++] = u->last;
    }
  }
  ++scene_.sequence_number;
  scene_.send_time_ns = core::MonotonicNs();
  if (!scene_writer_->Write(scene_)) write_failures_.fetch_add(1, std::memory_order_relaxed);
}

std::vector<core::HapticStateMsg> VrServer::LatestStates() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<core::HapticStateMsg> r;
  r.reserve(users_.size());
  for (const auto& [id, u] : users_) {
    if (u->poses > 0) r.push_back(u->last);
  }
  return r;
}

nlohmann::json VrServer::StatsJson() const {
  std::lock_guard<std::mutex> lock(mu_);
  nlohmann::json j;
  j["query_us"] = {{"p50", query_time_.PercentileUs(0.5)},
                   {"p99", query_time_.PercentileUs(0.99)},
                   {"max", query_time_.max_us()},
                   {"count", query_time_.count()}};
  j["scene_states"] = scene_.sequence_number;
  j["contact_writes"] = contact_writes_.load();
  j["write_failures"] = write_failures_.load();  // Contact and SceneState writes refused
  j["contact_write_allocations"] = rt::AllocCounter::Available()
                                       ? nlohmann::json(contact_write_allocations_.load())
                                       : nlohmann::json();
  // Only the Contact write arms the counter in this process: where its allocations came from.
  if (contact_write_allocations_.load() > 0) {
    j["contact_write_allocation_sites"] = rt::AllocCounter::Sites();
  }
  j["refused_users"] = refused_users_;
  nlohmann::json users = nlohmann::json::object();
  for (const auto& [id, u] : users_) {
    users[std::string(core::NameView(u->last.user_name))] = {
        {"poses", u->poses},
        {"invalid_poses", u->invalid},
        {"out_of_order", u->out_of_order},
        {"restarts", u->restarts},
        {"contacts_started", u->contacts_started}};
  }
  j["users"] = users;
  return j;
}

}  // namespace hvt::vr
