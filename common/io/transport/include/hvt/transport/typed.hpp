#pragma once
/// Typed publish/subscribe over the raw transport seam.
///  * Writer<T>        — Write(const T&), real-time safe.
///  * LatestReader<T>  — keeps the latest accepted sample in a LatestSlot; TryTake() is
///                       real-time safe. An optional filter runs on the receive thread.
///  * QueueReader<T>   — non-real-time queue of every sample (commands, events).

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "hvt/core/messages.hpp"
#include "hvt/transport/latest_slot.hpp"
#include "hvt/transport/transport.hpp"

namespace hvt::transport {

/// Maps each plain message struct to its MessageType.
template <class T>
struct MessageTraits;
#define HVT_MESSAGE_TRAITS(Name, topic, qos)                   \
  template <>                                                  \
  struct MessageTraits<core::Name##Msg> {                      \
    static constexpr MessageType kType = MessageType::k##Name; \
  };
HVT_MESSAGE_TYPES(HVT_MESSAGE_TRAITS)
#undef HVT_MESSAGE_TRAITS

template <class T>
void CheckTopicType(const TopicSpec& topic) {
  if (topic.type != MessageTraits<T>::kType) {
    throw std::logic_error(std::string("topic ") + topic.name + " carries another type");
  }
}

template <class T>
class Writer {
 public:
  Writer(Participant& p, const TopicSpec& topic, const EndpointOptions& options = {}) {
    CheckTopicType<T>(topic);
    raw_ = p.CreateWriter(topic, options);
  }
  /// Real-time safe when RealtimeSafe() is (see RawWriter::Write).
  [[nodiscard]] bool Write(const T& sample) noexcept { return raw_->Write(&sample); }
  /// See RawWriter::RealtimeSafe (call at start-up).
  bool RealtimeSafe() const noexcept { return raw_->RealtimeSafe(); }
  std::string RealtimeNote() const { return raw_->RealtimeNote(); }
  int MatchedReaders() const { return raw_->MatchedReaders(); }
  /// See RawWriter::MatchEvents (real-time safe).
  uint64_t MatchEvents() const noexcept { return raw_->MatchEvents(); }

 private:
  std::unique_ptr<RawWriter> raw_;
};

template <class T>
class LatestReader {
 public:
  /// `accept` (optional) runs on the receive thread for every sample; return false to drop it.
  /// `arrival_ns` is the backend's hand-over time.
  using Filter = std::function<bool(const T& sample, int64_t arrival_ns)>;

  LatestReader(Participant& p, const TopicSpec& topic, Filter accept = {},
               const EndpointOptions& options = {})
      : accept_(std::move(accept)) {
    CheckTopicType<T>(topic);
    raw_ = p.CreateReader(
        topic,
        [this](const void* s, int64_t arrival_ns) {
          const T& sample = *static_cast<const T*>(s);
          if (accept_ && !accept_(sample, arrival_ns)) return;
          slot_.Store(sample, arrival_ns);
        },
        options);
  }
  /// Real-time safe. Copies the latest accepted sample; `version` grows with every new one.
  bool TryTake(T& out, int64_t& arrival_ns, uint64_t& version) const noexcept {
    return slot_.TryLoad(out, arrival_ns, version);
  }
  int MatchedWriters() const { return raw_->MatchedWriters(); }
  uint64_t LostSamples() const { return raw_->LostSamples(); }
  /// See RawReader::RefusedSamples.
  uint64_t RefusedSamples() const { return raw_->RefusedSamples(); }

 private:
  Filter accept_;
  LatestSlot<T> slot_;
  std::unique_ptr<RawReader> raw_;  // last: destroyed first, so no callback outlives the slot
};

template <class T>
class QueueReader {
 public:
  explicit QueueReader(Participant& p, const TopicSpec& topic, std::size_t capacity = 4096)
      : capacity_(capacity) {
    CheckTopicType<T>(topic);
    raw_ = p.CreateReader(topic, [this](const void* s, int64_t) {
      std::lock_guard<std::mutex> lock(mu_);
      if (queue_.size() >= capacity_) {
        queue_.pop_front();
        ++dropped_;
      }
      queue_.push_back(*static_cast<const T*>(s));
      cv_.notify_one();
    });
  }
  /// Not real-time safe. Waits up to `timeout` for a sample.
  template <class Duration>
  std::optional<T> Pop(Duration timeout) {
    std::unique_lock<std::mutex> lock(mu_);
    if (!cv_.wait_for(lock, timeout, [this] { return !queue_.empty(); })) return std::nullopt;
    T v = queue_.front();
    queue_.pop_front();
    return v;
  }
  std::optional<T> TryPop() { return Pop(std::chrono::nanoseconds(0)); }
  uint64_t Dropped() const {
    std::lock_guard<std::mutex> lock(mu_);
    return dropped_;
  }
  int MatchedWriters() const { return raw_->MatchedWriters(); }
  /// See RawReader::RefusedSamples.
  uint64_t RefusedSamples() const { return raw_->RefusedSamples(); }

 private:
  std::size_t capacity_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<T> queue_;
  uint64_t dropped_ = 0;
  std::unique_ptr<RawReader> raw_;
};

}  // namespace hvt::transport
