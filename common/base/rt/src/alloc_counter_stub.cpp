// Weak defaults: the executable did not link hvt::alloc_counter.
#include "hvt/rt/alloc_counter.hpp"

namespace hvt::rt {
__attribute__((weak)) bool AllocCounter::Available() noexcept { return false; }
__attribute__((weak)) void AllocCounter::ArmThisThread() noexcept {}
__attribute__((weak)) void AllocCounter::DisarmThisThread() noexcept {}
__attribute__((weak)) uint64_t AllocCounter::ArmedAllocations() noexcept { return 0; }
__attribute__((weak)) std::vector<std::string> AllocCounter::Sites() { return {}; }
}  // namespace hvt::rt
