// Counting allocator: interposes the malloc family and forwards to glibc's implementation.
// Counting is per thread (armed flag in initial-exec TLS, so reading it never allocates).
#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdint>

#include "hvt/rt/alloc_counter.hpp"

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
inline void Count() noexcept {
  if (g_armed) {
    g_armed_allocations.fetch_add(1, std::memory_order_relaxed);
    hvt_counted_allocation();
  }
}
}  // namespace

extern "C" {
void* malloc(size_t n) {
  Count();
  return __libc_malloc(n);
}
void* calloc(size_t a, size_t b) {
  Count();
  return __libc_calloc(a, b);
}
void* realloc(void* p, size_t n) {
  Count();
  return __libc_realloc(p, n);
}
void* memalign(size_t align, size_t n) {
  Count();
  return __libc_memalign(align, n);
}
void* aligned_alloc(size_t align, size_t n) {
  Count();
  return __libc_memalign(align, n);
}
int posix_memalign(void** out, size_t align, size_t n) {
  Count();
  void* p = __libc_memalign(align, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}

namespace hvt::rt {
bool AllocCounter::Available() noexcept { return true; }
void AllocCounter::ArmThisThread() noexcept { g_armed = true; }
void AllocCounter::DisarmThisThread() noexcept { g_armed = false; }
uint64_t AllocCounter::ArmedAllocations() noexcept {
  return g_armed_allocations.load(std::memory_order_relaxed);
}
}  // namespace hvt::rt
