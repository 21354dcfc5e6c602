#pragma once
/// Off-thread publishing for real-time code: the real-time thread hands its latest sample to a
/// LatestSlot and posts a semaphore (wait-free, no allocation, no lock, no DDS call); a
/// publisher thread wakes and writes it through the vendor. Latest-value semantics: if the
/// real-time thread posts twice before the publisher runs, only the newer sample is sent —
/// right for best-effort state, never used for commands or events.
///
/// The fallback of the haptic loop when its writer is not RealtimeSafe() (a Cyclone version
/// the preallocated path was not built for, a Fast DDS writer that could match a reader of its
/// own process): write() then allocates, so it must not run on the loop. README "The 1 kHz
/// thread".

#include <semaphore.h>

#include <atomic>
#include <thread>

#include "hvt/transport/typed.hpp"

namespace hvt::transport {

template <class T>
class AsyncWriter {
 public:
  AsyncWriter(Participant& p, const TopicSpec& topic, const EndpointOptions& options = {})
      : writer_(p, topic, options) {
    sem_init(&sem_, 0, 0);
  }
  /// Takes over an existing writer (e.g. one that turned out not to be real-time safe).
  explicit AsyncWriter(Writer<T>&& writer) : writer_(std::move(writer)) { sem_init(&sem_, 0, 0); }
  ~AsyncWriter() {
    Stop();
    sem_destroy(&sem_);
  }

  /// Starts the publisher thread. `on_start` runs first on that thread (e.g. to give it a
  /// real-time priority just below the loop's).
  template <class F>
  void Start(F&& on_start) {
    thread_ = std::thread([this, f = std::forward<F>(on_start)]() mutable {
      f();
      Publish();
    });
  }
  void Start() {
    Start([] {});
  }
  void Stop() {
    if (!thread_.joinable()) return;
    stop_.store(true);
    sem_post(&sem_);
    thread_.join();
  }

  /// Real-time safe: copies the sample into the slot and wakes the publisher.
  void Post(const T& sample) noexcept {
    slot_.Store(sample, 0);
    sem_post(&sem_);
  }
  uint64_t written() const noexcept { return written_.load(std::memory_order_relaxed); }
  uint64_t coalesced() const noexcept { return coalesced_.load(std::memory_order_relaxed); }
  /// Of the written samples, those the vendor refused (Writer::Write returned false).
  uint64_t failed() const noexcept { return failed_.load(std::memory_order_relaxed); }
  int MatchedReaders() const { return writer_.MatchedReaders(); }

 private:
  void Publish() {
    T sample{};
    uint64_t last = 0;
    while (true) {
      while (sem_wait(&sem_) != 0) {
      }
      if (stop_.load()) break;
      int64_t stamp = 0;
      uint64_t version = 0;
      if (!slot_.TryLoad(sample, stamp, version) || version == last) continue;
      if (version > last + 1 && last != 0)
        coalesced_.fetch_add(version - last - 1, std::memory_order_relaxed);
      last = version;
      if (!writer_.Write(sample)) failed_.fetch_add(1, std::memory_order_relaxed);
      written_.fetch_add(1, std::memory_order_relaxed);
    }
  }

  Writer<T> writer_;
  LatestSlot<T> slot_;
  sem_t sem_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> written_{0};
  std::atomic<uint64_t> coalesced_{0};
  std::atomic<uint64_t> failed_{0};
  std::thread thread_;
};

}  // namespace hvt::transport
