#include "hvt/rt/realtime.hpp"

#include <dirent.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "hvt/core/clock.hpp"

namespace hvt::rt {

std::string ApplyRealtime(const RealtimeOptions& opt, const char* who) {
  if (!opt.enable) return "rt: off (use --rt for SCHED_FIFO, mlockall and CPU affinity)";
  std::string summary = "rt:";
  std::string refused;  // everything not permitted, reported in one line
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    summary += " memory locked";
  } else {
    refused += std::string(refused.empty() ? "" : "; ") + "mlockall (" + std::strerror(errno) + ")";
    summary += " memory not locked";
  }
  sched_param sp{};
  sp.sched_priority = opt.priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  if (rc == 0) {
    summary += ", SCHED_FIFO " + std::to_string(opt.priority);
  } else {
    refused += std::string(refused.empty() ? "" : "; ") + "SCHED_FIFO " +
               std::to_string(opt.priority) + " (" + std::strerror(rc) + ")";
    summary += ", SCHED_OTHER";
  }
  if (opt.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(opt.cpu, &set);
    const int arc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (arc == 0) {
      summary += ", cpu " + std::to_string(opt.cpu);
    } else {
      refused += std::string(refused.empty() ? "" : "; ") + "pinning to cpu " +
                 std::to_string(opt.cpu) + " (" + std::strerror(arc) + ")";
      summary += ", unpinned";
    }
  }
  if (!refused.empty()) {
    std::fprintf(stderr, "%s: --rt: not permitted: %s; continuing without them\n", who,
                 refused.c_str());
  }
  return summary;
}

bool LockMemory(const char* who) {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) return true;
  std::fprintf(stderr, "%s: --rt: cannot lock memory (%s); continuing\n", who,
               std::strerror(errno));
  return false;
}

int RaiseOtherThreads(int priority, const char* who, bool skip_caller) {
  DIR* d = opendir("/proc/self/task");
  if (!d) return 0;
  const auto self = static_cast<pid_t>(syscall(SYS_gettid));
  int raised = 0;
  bool warned = false;
  while (dirent* e = readdir(d)) {
    if (e->d_name[0] == '.') continue;
    const pid_t tid = static_cast<pid_t>(std::atoi(e->d_name));
    if (skip_caller && tid == self) continue;
    if (sched_getscheduler(tid) != SCHED_OTHER) continue;
    sched_param sp{};
    sp.sched_priority = priority;
    if (sched_setscheduler(tid, SCHED_FIFO, &sp) == 0) {
      ++raised;
    } else if (!warned) {
      std::fprintf(stderr, "%s: cannot raise DDS threads to SCHED_FIFO %d (%s); continuing\n", who,
                   priority, std::strerror(errno));
      warned = true;
    }
  }
  closedir(d);
  return raised;
}

namespace {
void AddNs(timespec& t, int64_t ns) noexcept {
  t.tv_nsec += ns;
  while (t.tv_nsec >= 1'000'000'000) {
    t.tv_nsec -= 1'000'000'000;
    ++t.tv_sec;
  }
}
int64_t ToNs(const timespec& t) noexcept {
  return static_cast<int64_t>(t.tv_sec) * 1'000'000'000LL + t.tv_nsec;
}
}  // namespace

void PeriodicTimer::Start() noexcept {
  clock_gettime(CLOCK_MONOTONIC, &next_);
  AddNs(next_, period_ns_);
}

int64_t PeriodicTimer::WaitNext() noexcept {
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next_, nullptr) == EINTR) {
  }
  const int64_t now = core::MonotonicNs();
  AddNs(next_, period_ns_);
  // More than a period behind: skip forward instead of bursting to catch up.
  while (ToNs(next_) < now) {
    AddNs(next_, period_ns_);
    ++skipped_;
  }
  return now;
}

}  // namespace hvt::rt
