// hvt_listen_fastdds: hvt_listen.c's twin on the other vendor. C++ types generated from
// idl/hvt_types.idl by Fast DDS's own fastddsgen at build time; links libfastrtps and
// libfastcdr only (nothing of this project's code). Same flags (but --discovery: loopback or
// env, the vendor's defaults / FASTRTPS_DEFAULT_PROFILES_FILE) and the same output lines:
//   state user=NAME id=ID role=R mode=M vendor=V seq=N incarnation=I send_ns=T pos=X,Y,Z
//         force=FX,FY,FZ
//   result user=NAME trial=N success=S L=L D=D flags=F seq=N t_sim_start=T t_sim_stop=T
//   summary states=N results=M
// The topics, partitions, QoS and discovery it mirrors: docs/interop.md.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <memory>
#include <string>
#include <type_traits>

#include "hvt_typesPubSubTypes.h"

namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

volatile std::sig_atomic_t stop_requested = 0;

void OnSignal(int) { stop_requested = 1; }

struct Options {
  int domain = -1;
  std::string discovery = "loopback";
  uint64_t every = 1;
  long results = 0;
  double seconds = 60;
};

// The nodes' loopback discovery (docs/interop.md "Discovery"): UDPv4 on 127.0.0.1 only,
// unicast discovery to the first 24 participant ports there, no multicast.
dds::DomainParticipantQos LoopbackQos() {
  dds::DomainParticipantQos pq = dds::PARTICIPANT_QOS_DEFAULT;
  pq.name("hvt_listen_fastdds");
  pq.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->maxInitialPeersRange = 24;
  udp->interfaceWhiteList.push_back("127.0.0.1");
  pq.transport().user_transports.push_back(udp);
  auto& builtin = pq.wire_protocol().builtin;
  builtin.avoid_builtin_multicast = true;
  Locator_t peer, meta, user;
  IPLocator::setIPv4(peer, "127.0.0.1");
  IPLocator::setIPv4(meta, "127.0.0.1");
  IPLocator::setIPv4(user, "127.0.0.1");
  builtin.initialPeersList.push_back(peer);
  builtin.metatrafficUnicastLocatorList.push_back(meta);
  pq.wire_protocol().default_unicast_locator_list.push_back(user);
  return pq;
}

// Requested QoS (docs/interop.md "Topics, partitions and QoS"): state best effort, volatile,
// 64 per user kept between takes; results reliable, transient-local, keep-last 64.
dds::DataReaderQos ReaderQos(bool reliable) {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind =
      reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind =
      reliable ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 64;
  return q;
}

void Print(const hvt::msg::HapticState& s) {
  const auto& p = s.position();
  const auto& f = s.measured_force();
  std::printf(
      "state user=%.16s id=%u role=%d mode=%d vendor=%u seq=%llu incarnation=%llu "
      "send_ns=%lld pos=%.9g,%.9g,%.9g force=%.6g,%.6g,%.6g\n",
      s.user_name().data(), static_cast<unsigned>(s.user_id()), static_cast<int>(s.role()),
      static_cast<int>(s.device_mode()), static_cast<unsigned>(s.vendor()),
      static_cast<unsigned long long>(s.sequence_number()),
      static_cast<unsigned long long>(s.incarnation()), static_cast<long long>(s.send_time_ns()),
      p[0], p[1], p[2], f[0], f[1], f[2]);
}

void Print(const hvt::msg::TrialResult& r) {
  std::printf(
      "result user=%.16s trial=%u success=%d L=%.6g D=%.6g flags=%u seq=%llu "
      "t_sim_start=%.6g t_sim_stop=%.6g\n",
      r.user_name().data(), static_cast<unsigned>(r.trial()), r.success() ? 1 : 0, r.skill_level(),
      r.distance(), static_cast<unsigned>(r.flags()),
      static_cast<unsigned long long>(r.sequence_number()), r.t_sim_start(), r.t_sim_stop());
}

// Takes everything the reader holds; returns the number of valid samples.
template <class Sample>
long TakeAll(dds::DataReader* reader, uint64_t every) {
  long valid = 0;
  Sample s;
  dds::SampleInfo info;
  while (reader->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    ++valid;
    if constexpr (std::is_same_v<Sample, hvt::msg::HapticState>) {
      if (s.sequence_number() % every == 0) Print(s);
    } else {
      Print(s);
    }
  }
  return valid;
}

int Listen(const Options& o) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  // Pass PARTICIPANT_QOS_DEFAULT itself for env: only that object makes Fast DDS use the XML
  // default profile (FASTRTPS_DEFAULT_PROFILES_FILE); a copy of it would not.
  dds::DomainParticipant* participant =
      o.discovery == "loopback"
          ? factory->create_participant(o.domain, LoopbackQos())
          : factory->create_participant(o.domain, dds::PARTICIPANT_QOS_DEFAULT);
  if (participant == nullptr) {
    std::fprintf(stderr, "hvt_listen_fastdds: cannot create a participant on domain %d\n",
                 o.domain);
    return 1;
  }
  dds::TypeSupport state_type(new hvt::msg::HapticStatePubSubType());
  dds::TypeSupport result_type(new hvt::msg::TrialResultPubSubType());
  state_type.register_type(participant);
  result_type.register_type(participant);
  dds::Topic* state_topic = participant->create_topic(
      "hvt_haptic_state", state_type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  dds::Topic* result_topic = participant->create_topic(
      "hvt_trial_result", result_type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  // Every user's state partition; not hvt.presence.* (a node's presence beacon).
  dds::SubscriberQos sq = dds::SUBSCRIBER_QOS_DEFAULT;
  sq.partition().push_back("hvt.user.*");
  dds::Subscriber* state_sub = participant->create_subscriber(sq);
  dds::Subscriber* result_sub = participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  dds::DataReader* states = state_sub && state_topic
                                ? state_sub->create_datareader(state_topic, ReaderQos(false))
                                : nullptr;
  dds::DataReader* results = result_sub && result_topic
                                 ? result_sub->create_datareader(result_topic, ReaderQos(true))
                                 : nullptr;
  int status = 0;
  if (states == nullptr || results == nullptr) {
    std::fprintf(stderr, "hvt_listen_fastdds: cannot create the readers\n");
    status = 1;
  }
  long n_states = 0, n_results = 0;
  if (status == 0) {
    dds::WaitSet ws;
    for (dds::DataReader* r : {states, results}) {
      r->get_statuscondition().set_enabled_statuses(dds::StatusMask::data_available());
      ws.attach_condition(r->get_statuscondition());
    }
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(o.seconds));
    while (!stop_requested && std::chrono::steady_clock::now() < deadline &&
           (o.results == 0 || n_results < o.results)) {
      dds::ConditionSeq active;
      ws.wait(active, eprosima::fastrtps::Duration_t(0, 100'000'000));  // timeout: loop again
      n_states += TakeAll<hvt::msg::HapticState>(states, o.every);
      n_results += TakeAll<hvt::msg::TrialResult>(results, 1);
      std::fflush(stdout);
    }
  }
  std::printf("summary states=%ld results=%ld\n", n_states, n_results);
  std::fflush(stdout);
  participant->delete_contained_entities();
  factory->delete_participant(participant);
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Prints every user's HapticState and every TrialResult of a live session."};
  app.add_option("--domain", o.domain, "the nodes' --domain")
      ->required()
      ->check(CLI::Range(0, 232));
  app.add_option("--discovery", o.discovery, "loopback (the nodes' settings) | env (defaults)")
      ->check(CLI::IsMember({"loopback", "env"}));
  app.add_option("--every", o.every, "print the states whose sequence number is a multiple")
      ->check(CLI::Range(uint64_t{1}, uint64_t{1'000'000'000}));
  app.add_option("--results", o.results, "stop after this many TrialResults (0: never)")
      ->check(CLI::Range(0L, 1'000'000L));
  app.add_option("--seconds", o.seconds, "stop after this long")->check(CLI::Range(0.1, 3600.0));
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "hvt_listen_fastdds: %s\n", e.what());
    return 2;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  return Listen(o);
}
