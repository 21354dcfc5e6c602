// Proves that ContactQuery::Update does not allocate in steady state, FCL's collide included.
// This executable replaces the global operator new/delete with counting versions.

#include <gtest/gtest.h>

// GCC flags free() in a replaced operator delete as mismatched; it pairs with our malloc.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

#include <fcl/narrowphase/collision_result.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>
#include <vector>

#include "hvt/collision/contact_query.hpp"

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_armed.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  if (g_armed.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& t) noexcept {
  return operator new(size, t);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace hvt::collision {
namespace {

using Eigen::Vector3d;

core::ToolState Pose(const Vector3d& tip_W, const Vector3d& axis_W) {
  core::ToolState t;
  t.p_W = tip_W;
  t.q_WT = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis_W.normalized());
  return t;
}

/// Approach, drill, retract at several sites with jitter; also invalid samples.
std::vector<core::ToolState> Path() {
  std::vector<core::ToolState> poses;
  std::mt19937 rng(5u);
  std::normal_distribution<double> jitter(0.0, 1e-4);
  for (const Vector3d& dir : {Vector3d(0, 0, 1), Vector3d(1, 0.2, 0.3), Vector3d(-0.3, 1, 0.5)}) {
    const Vector3d axis = -dir.normalized();
    // Start 20 cm out from the centre; the skull surface is 10–16 cm from it.
    for (int k = 0; k < 400; ++k) {
      const Vector3d tip =
          -0.20 * axis + (0.0004 * k) * axis + Vector3d(jitter(rng), jitter(rng), jitter(rng));
      poses.push_back(Pose(tip, axis));
    }
    for (int k = 400; k >= 0; k -= 4) poses.push_back(Pose(-0.20 * axis + 0.0004 * k * axis, axis));
  }
  core::ToolState bad;
  bad.p_W.x() = std::numeric_limits<double>::quiet_NaN();
  poses.push_back(bad);
  return poses;
}

TEST(ContactQueryAllocations, SteadyStateUpdateDoesNotAllocate) {
  const auto world = CollisionWorld::CreateDefault();
  ContactQueryConfig c;
  c.check_tool_body = true;  // include the tool-mesh collide in the proof
  c.record_phase_times = true;
  ContactQuery query(world, c);
  const auto poses = Path();
  core::ContactInfo out;
  int contacts = 0;
  for (const auto& p : poses) contacts += query.Update(p, out) == ContactStatus::kContactStarted;
  ASSERT_GE(contacts, 3);  // the path really makes contact

  g_allocations = 0;
  g_armed = true;
  for (int rep = 0; rep < 3; ++rep) {
    for (const auto& p : poses) {
      query.Update(p, out);
      (void)query.CastAxis(p);
      (void)query.ToolBodyContact(p);
    }
  }
  g_armed = false;
  EXPECT_EQ(g_allocations.load(), 0) << "heap allocations in steady-state updates";
}

TEST(ContactQueryAllocations, CounterSeesAllocations) {
  g_allocations = 0;
  g_armed = true;
  auto* v = new std::vector<int>(100);
  g_armed = false;
  delete v;
  EXPECT_GE(g_allocations.load(), 2);
}

TEST(ContactQueryAllocations, CounterSeesAllocationsInsideLibfcl) {
  // CollisionResult<double>::addContact is compiled into libfcl.so (extern template); its vector
  // growth must be counted, or the zero above would prove nothing about FCL.
  fcl::CollisionResultd result;
  g_allocations = 0;
  g_armed = true;
  result.addContact(fcl::Contactd());
  g_armed = false;
  EXPECT_GE(g_allocations.load(), 1);
}

}  // namespace
}  // namespace hvt::collision
