// Counting allocator: interposes the malloc family and forwards to glibc's implementation.
// Counting is per thread (armed flag in initial-exec TLS, so reading it never allocates).
#include "hvt/rt/alloc_counter.hpp"

#include <execinfo.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
}

namespace {
__thread bool g_armed __attribute__((tls_model("initial-exec"))) = false;
std::atomic<uint64_t> g_armed_allocations{0};
}  // namespace
/// Called for every counted allocation: a place for a debugger breakpoint
/// (gdb -ex 'break hvt_counted_allocation') to see who allocates on a real-time thread.
extern "C" __attribute__((noinline)) void hvt_counted_allocation() { asm volatile(""); }
namespace {
struct Site {
  void* frames[24];
  int depth;
  size_t size;
};
constexpr int kSites = hvt::rt::AllocCounter::kMaxSites;
Site g_sites[kSites];
std::atomic<int> g_sites_taken{0};
std::atomic<int> g_sites_done{0};

inline void Count(size_t n) noexcept {
  if (g_armed) {
    g_armed_allocations.fetch_add(1, std::memory_order_relaxed);
    hvt_counted_allocation();
    const int i = g_sites_taken.fetch_add(1, std::memory_order_relaxed);
    if (i < kSites) {
      g_armed = false;  // backtrace() may allocate (the unwinder's first use): not counted
      g_sites[i].depth = backtrace(g_sites[i].frames, 24);
      g_sites[i].size = n;
      g_sites_done.fetch_add(1, std::memory_order_release);
      g_armed = true;
    }
  }
}
}  // namespace

extern "C" {
void* malloc(size_t n) {
  Count(n);
  return __libc_malloc(n);
}
void* calloc(size_t a, size_t b) {
  Count(a * b);
  return __libc_calloc(a, b);
}
void* realloc(void* p, size_t n) {
  Count(n);
  return __libc_realloc(p, n);
}
void* memalign(size_t align, size_t n) {
  Count(n);
  return __libc_memalign(align, n);
}
void* aligned_alloc(size_t align, size_t n) {
  Count(n);
  return __libc_memalign(align, n);
}
int posix_memalign(void** out, size_t align, size_t n) {
  Count(n);
  void* p = __libc_memalign(align, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}

namespace hvt::rt {
bool AllocCounter::Available() noexcept { return true; }
void AllocCounter::ArmThisThread() noexcept {
  // The unwinder is loaded on backtrace()'s first use (dlopen, allocations): do it here, at
  // arming, and not in the real-time thread at its first counted allocation.
  void* f[2];
  backtrace(f, 2);
  g_armed = true;
}
void AllocCounter::DisarmThisThread() noexcept { g_armed = false; }
uint64_t AllocCounter::ArmedAllocations() noexcept {
  return g_armed_allocations.load(std::memory_order_relaxed);
}
std::vector<std::string> AllocCounter::Sites() {
  std::vector<std::string> out;
  const int n = std::min(g_sites_done.load(std::memory_order_acquire), kSites);
  for (int i = 0; i < n; ++i) {
    const Site& s = g_sites[i];
    std::string text = "size " + std::to_string(s.size) + ":";
    char** names = backtrace_symbols(s.frames, s.depth);
    for (int k = 0; k < s.depth; ++k) {
      text += "\n  ";
      text += names ? names[k] : "?";
    }
    std::free(names);
    out.push_back(std::move(text));
  }
  return out;
}
}  // namespace hvt::rt
