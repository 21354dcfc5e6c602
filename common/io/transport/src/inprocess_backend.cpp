// In-process backend for unit tests: every participant of the process shares one bus;
// Write() delivers synchronously to every reader of the topic on the writer's thread.
#include <algorithm>
#include <map>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <vector>

#include "hvt/core/clock.hpp"
#include "transport_backends_internal.hpp"

namespace hvt::transport {
namespace {

struct Subscription {
  int domain;
  std::string topic;
  SampleCallback* cb;
};

class Bus {
 public:
  static Bus& Instance() {
    static Bus bus;
    return bus;
  }
  void Add(Subscription s) {
    std::unique_lock<std::shared_mutex> lock(mu_);
    subs_.push_back(std::move(s));
  }
  void Remove(SampleCallback* cb) {
    std::unique_lock<std::shared_mutex> lock(mu_);
    subs_.erase(std::remove_if(subs_.begin(), subs_.end(),
                               [cb](const Subscription& s) { return s.cb == cb; }),
                subs_.end());
  }
  int Count(int domain, const std::string& topic) const {
    std::shared_lock<std::shared_mutex> lock(mu_);
    return static_cast<int>(std::count_if(subs_.begin(), subs_.end(), [&](const Subscription& s) {
      return s.domain == domain && s.topic == topic;
    }));
  }
  void Deliver(int domain, const char* topic, const void* sample) noexcept {
    std::shared_lock<std::shared_mutex> lock(mu_);
    const int64_t now = core::MonotonicNs();
    for (const Subscription& s : subs_) {
      if (s.domain == domain && s.topic == topic) (*s.cb)(sample, now);
    }
  }

 private:
  mutable std::shared_mutex mu_;
  std::vector<Subscription> subs_;
};

class InProcWriter final : public RawWriter {
 public:
  InProcWriter(int domain, const TopicSpec& t) : domain_(domain), topic_(t.name) {}
  bool Write(const void* sample) noexcept override {
    Bus::Instance().Deliver(domain_, topic_.c_str(), sample);
    return true;
  }
  int MatchedReaders() const override { return Bus::Instance().Count(domain_, topic_); }
  std::string RealtimeNote() const override {
    return "inprocess: readers run on the writer's thread";
  }

 private:
  int domain_;
  std::string topic_;
};

class InProcReader final : public RawReader {
 public:
  InProcReader(int domain, const TopicSpec& t, SampleCallback cb) : cb_(std::move(cb)) {
    Bus::Instance().Add({domain, t.name, &cb_});
  }
  ~InProcReader() override { Bus::Instance().Remove(&cb_); }
  int MatchedWriters() const override { return 1; }
  uint64_t LostSamples() const override { return 0; }

 private:
  SampleCallback cb_;
};

class InProcParticipant final : public Participant {
 public:
  explicit InProcParticipant(const TransportConfig& c) : domain_(c.domain_id) {}
  Vendor vendor() const noexcept override { return Vendor::kInProcess; }
  using Participant::CreateReader;
  using Participant::CreateWriter;
  // Partitions are ignored: every reader of a topic gets every sample (the filters of the
  // readers still apply).
  std::unique_ptr<RawWriter> CreateWriter(const TopicSpec& t, const EndpointOptions&) override {
    return std::make_unique<InProcWriter>(domain_, t);
  }
  std::unique_ptr<RawReader> CreateReader(const TopicSpec& t, SampleCallback cb,
                                          const EndpointOptions&) override {
    return std::make_unique<InProcReader>(domain_, t, std::move(cb));
  }

 private:
  int domain_;
};

}  // namespace

namespace internal {
std::unique_ptr<Participant> CreateInProcessParticipant(const TransportConfig& c) {
  return std::make_unique<InProcParticipant>(c);
}
}  // namespace internal

}  // namespace hvt::transport
