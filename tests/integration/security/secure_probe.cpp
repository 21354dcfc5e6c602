// Integration probe for DDS Security: publishes this process's HapticState (user name =
// --name, or --as USER to pose as another user) at 200 Hz on hvt_haptic_state in that user's
// state partition, as haptic_node does, and counts the HapticState samples it receives per
// sender name from every user's partition. The transport flags are the nodes' own
// (cli::TransportOptions), so `--secure DIR` takes the same path as in haptic_node; the
// identity is --name.
//   secure_probe --name alice --dds fastdds --domain 210 [--secure DIR] [--duration 4] [--as bob]
// Prints one JSON line {"name":…,"as":…,"vendor":…,"secure":…,"writer":"ok"|"refused",
// "matched_readers":…,"refused_samples":…,"received":{…}} and exits 0 (a writer the vendor
// refuses is reported, the probe still listens); 2 for bad input (one stderr line), 1 when the
// vendor fails. refused_samples: samples the backend refused because their writer may not
// publish as the user they name (RawReader::RefusedSamples).
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "hvt/cli/cli.hpp"
#include "hvt/cli/transport_options.hpp"
#include "hvt/core/clock.hpp"
#include "hvt/core/messages.hpp"
#include "hvt/transport/typed.hpp"

int main(int argc, char** argv) {
  using namespace hvt;
  CLI::App app{"secure_probe: publish HapticState, count received samples per sender",
               "secure_probe"};
  std::string name;
  double duration_s = 4;
  cli::TransportOptions net;
  std::string as;
  app.add_option("--name", name, "this probe's user name (and security identity)")->required();
  app.add_option("--as", as, "publish as this user instead (an impostor with a valid identity)");
  app.add_option("--duration", duration_s, "seconds")->check(CLI::Range(0.1, 120.0));
  net.AddTo(app);
  if (const int rc = cli::Parse(app, argc, argv); rc >= 0) return rc;

  return cli::Guarded("secure_probe", [&]() -> int {
    const transport::TransportConfig tc = net.ToConfig("probe_" + name, name);
    auto part = transport::CreateParticipant(tc);
    std::mutex mu;
    std::map<std::string, uint64_t> received;
    if (as.empty()) as = name;
    transport::EndpointOptions all, own;
    all.partitions = {transport::kAllStatePartitions};
    own.partitions = {transport::StatePartition(as)};
    auto reader = part->CreateReader(
        transport::kHapticStateTopic,
        [&](const void* s, int64_t) {
          const auto& m = *static_cast<const core::HapticStateMsg*>(s);
          std::lock_guard<std::mutex> lock(mu);
          ++received[std::string(core::NameView(m.user_name))];
        },
        all);
    std::unique_ptr<transport::Writer<core::HapticStateMsg>> writer;
    std::string refused;
    try {
      writer = std::make_unique<transport::Writer<core::HapticStateMsg>>(
          *part, transport::kHapticStateTopic, own);
    } catch (const std::exception& e) {
      refused = e.what();  // the local access control refused it: listen only
    }
    core::HapticStateMsg m;
    m.user_id = core::UserId(as);
    m.user_name = core::MakeName(as);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
    int matched = 0;
    int64_t writes_failed = 0;  // samples the writer did not take
    while (std::chrono::steady_clock::now() < end) {
      ++m.sequence_number;
      m.send_time_ns = core::MonotonicNs();
      if (writer) {
        writes_failed += !writer->Write(m);
        matched = std::max(matched, writer->MatchedReaders());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::string out = "{\"name\":\"" + name + "\",\"as\":\"" + as + "\",\"vendor\":\"" + net.dds +
                      "\",\"secure\":" + (net.secure_dir.empty() ? "false" : "true") +
                      ",\"writer\":\"" + (writer ? "ok" : "refused") +
                      "\",\"matched_readers\":" + std::to_string(matched) +
                      ",\"refused_samples\":" + std::to_string(reader->RefusedSamples()) +
                      ",\"writes_failed\":" + std::to_string(writes_failed) + ",\"received\":{";
    {
      std::lock_guard<std::mutex> lock(mu);
      bool first = true;
      for (const auto& [sender, n] : received) {
        if (sender == as) continue;  // own samples (Fast DDS delivers them locally)
        out += (first ? "\"" : ",\"") + sender + "\":" + std::to_string(n);
        first = false;
      }
    }
    out += "}}";
    std::printf("%s\n", out.c_str());
    if (!refused.empty())
      std::fprintf(stderr, "secure_probe: writer refused: %s\n", refused.c_str());
    return 0;
  });
}
