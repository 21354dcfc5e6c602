// Proves that every scene's Update(), PassivityMonitor, VirtualCoupling, VrIndependentControl
// and the FEM solve do not allocate: this executable replaces the global operator new/delete
// with counting versions that are armed only around the real-time loops.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "hvt/scenes/factory.hpp"
#include "hvt/scenes/fem.hpp"
#include "hvt/scenes/stability.hpp"
#include "hvt/scenes/vr_independent_control.hpp"

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_allocations{0};

void* Allocate(std::size_t n) {
  if (g_armed.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) { return Allocate(n); }
void* operator new[](std::size_t n) { return Allocate(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (g_armed.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace hvt::scenes {
namespace {

struct Armed {
  Armed() {
    g_allocations = 0;
    g_armed = true;
  }
  ~Armed() { g_armed = false; }
};

TEST(NoAlloc, GuardCountsAllocations) {
  long n = 0;
  {
    Armed guard;
    auto* p = new int(3);
    delete p;
    n = g_allocations;
  }
  EXPECT_EQ(n, 1);
}

TEST(NoAlloc, EverySceneUpdateIsAllocationFree) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const auto& name : SceneNames()) {
    auto scene = MakeScene(name, nlohmann::json(), DeviceLimits{});
    VrIndependentControl control({}, DeviceLimits{});
    PassivityMonitor monitor;
    VirtualCoupling coupling({});
    // Inputs that exercise free space, contact and deep contact in each scene.
    std::vector<SceneInput> inputs(64);
    for (size_t i = 0; i < inputs.size(); ++i) {
      SceneInput& in = inputs[i];
      in.t_s = 0.01 * i;
      in.self.p_W = Eigen::Vector3d(0.05 * u(rng), 0.05 * u(rng), 0.08 * u(rng));
      if (name == "saw") {
        in.self.q_WT = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
        in.self.p_W.z() = 0.1 + 0.003 * u(rng);
      }
      in.self.v_W = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.1;
      in.self.f_meas_W = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 60.0;
      in.peer = in.self;
      in.peer.p_W *= -1.0;
      in.peer_valid = i > 3;
      in.contact_valid = i > 1;
      in.contact.in_contact = (i % 16) > 2;
      in.contact.depth_m = 0.06 * (i % 16) / 16.0;
    }
    SceneOutput out;
    Eigen::Vector3d x_d, v_d, f_c;
    Eigen::Quaterniond q_d;
    long allocations = 0;
    {
      Armed guard;
      for (int k = 0; k < 3000; ++k) {
        const SceneInput& in = inputs[static_cast<size_t>(k) % inputs.size()];
        scene->Update(in, out);
        monitor.Step(in, out);
        control.Step(in.self, out, in.dt_s, x_d, v_d, q_d);
        f_c = coupling.ForceOnDevice(in.self.p_W, in.self.v_W, x_d, v_d);
        if (k % 1000 == 999) scene->Reset();
      }
      allocations = g_allocations;
    }
    EXPECT_EQ(allocations, 0) << name;
  }
}

TEST(NoAlloc, FemSolveIsAllocationFree) {
  std::vector<int> fixed;
  for (int iy = 0; iy <= 5; ++iy) {
    fixed.push_back(2 * fem::RectangleNode(0, iy, 5));
    fixed.push_back(2 * fem::RectangleNode(0, iy, 5) + 1);
  }
  fem::FemModel model(fem::MakeRectangleMesh(0.1, 0.02, 40, 5), {200e9, 0.3, 1e-3}, fixed);
  Eigen::VectorXd f = Eigen::VectorXd::Ones(model.num_dofs()), u(model.num_dofs()),
                  s(model.num_free_dofs());
  long allocations = 0;
  {
    Armed guard;
    for (int k = 0; k < 100; ++k) model.Solve(f, u, s);
    allocations = g_allocations;
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(u.norm(), 0.0);
}

}  // namespace
}  // namespace hvt::scenes
