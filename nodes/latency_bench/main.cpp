// latency_bench — the two-process peer exchange at 1 kHz, measured on the same-host monotonic
// clock, per vendor pair, against baselines measured in the same invocation (ddsperf
// ping/pong, cyclictest). Writes every figure to --json and prints a table.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <thread>

#include "hvt/cli/cli.hpp"
#include "hvt/proc/process.hpp"
#include "hvt/rt/histogram.hpp"
#include "hvt/transport/transport.hpp"

using nlohmann::json;
using namespace hvt;

namespace {

constexpr int kStateWireBytes = 324;  // HapticState with empty padding, incl. encapsulation

struct Options {
  double duration_s = 10;
  double rate_hz = 1000;
  int payload = kStateWireBytes;
  bool baseline = false;
  bool realtime = true;
  bool publish_inline = false;
  bool compare_deadline = false;  // each pair also with the former DDS deadline/liveliness
  bool rt_modes = false;          // each pair under every RtModes() variant
  bool compare_publish = false;   // each pair also with the hand-off publisher thread
  std::vector<std::string> pairs;
  std::string haptic_node;
  std::string workdir;
  std::string op_trainer = "sine:amplitude=3,frequency=0.5";
  std::string op_student = "sine:amplitude=2,frequency=0.7";
  bool quiet = false;
  bool vr_server = false;  // also run vr_server; both users drill (contact latency)
  std::string vr_server_path;
  std::string secure_dir;  // --secure: also run the same-vendor pairs with DDS Security
};

rt::Histogram FromJson(const json& j) {
  rt::Histogram h;
  for (const auto& b : j.at("histogram"))
    h.RecordMany(b[0].get<int64_t>() * 1000 + 500, b[1].get<uint64_t>());
  h.NoteMax(j.at("max_ns").get<int64_t>());
  return h;
}

json Figures(const rt::Histogram& h, bool full) {
  json j;
  j["p50"] = h.PercentileUs(0.5);
  if (full) j["p90"] = h.PercentileUs(0.9);
  j["p99"] = h.PercentileUs(0.99);
  if (full) j["p999"] = h.PercentileUs(0.999);
  j["max"] = h.max_us();
  j["count"] = h.count();
  return j;
}

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", s);
  return buf;
}

void Progress(const Options& o, const std::string& s) {
  if (!o.quiet) std::fprintf(stderr, "latency_bench: %s\n", s.c_str());
}

// How the two nodes of a pair run: real-time set-up, pinning, environment.
struct Variant {
  std::string name;                      // "" = the default run
  bool realtime = true;                  // --rt
  bool dds_fifo = true;                  // --rt-dds fifo (else cfs)
  int cpu_trainer = 1, cpu_student = 0;  // -1 = unpinned
  std::vector<std::string> env;          // e.g. HVT_STATE_DEADLINE_MS=5
  std::string publish;                   // haptic_node --publish ("" = its default, auto)
  std::string secure_dir;                // --secure DIR on every process of the pair ("" = plain)
  // --vr-server: vr_server --rt (its DDS threads SCHED_FIFO 70) when the nodes' DDS threads
  // are SCHED_FIFO; false keeps it under CFS whatever the nodes do.
  bool vr_server_rt = true;
};

// The --rt-modes comparison: scheduling and pinning choices, one run of each pair each.
// With --vr-server also the default with vr_server left under CFS.
std::vector<Variant> RtModes(bool vr_server) {
  std::vector<Variant> v = {{"fifo_loop_cfs_dds", true, false, 1, 0, {}, "", "", true},
                            {"fifo_all", true, true, 1, 0, {}, "", "", true},
                            {"fifo_all_same_cpu", true, true, 1, 1, {}, "", "", true},
                            {"fifo_all_unpinned", true, true, -1, -1, {}, "", "", true},
                            {"fifo_loop_unpinned_cfs_dds", true, false, -1, -1, {}, "", "", true},
                            {"cfs_all", false, false, -1, -1, {}, "", "", true}};
  if (vr_server) {
    Variant cfs_server{"fifo_all_vr_server_cfs", true, true, 1, 0, {}, "", "", true};
    cfs_server.vr_server_rt = false;
    v.push_back(cfs_server);
  }
  return v;
}

proc::Child StartCyclictest(const Options& o, const std::string& log);
json FinishCyclictest(const Options& o, proc::Child& c, const std::string& log);

// The command line of one haptic_node of a pair.
struct NodeRun {
  std::string user, role, peer, vendor, op;
  int cpu;
};

std::vector<std::string> NodeArgs(const Options& o, const Variant& var, const std::string& tag,
                                  int domain, const NodeRun& n) {
  const long warmup_ticks = std::lround(std::min(1.0, o.duration_s / 2) * o.rate_hz);
  std::vector<std::string> v = {o.haptic_node, "--user", n.user, "--role", n.role, "--peer", n.peer,
                                "--dds", n.vendor, "--domain", std::to_string(domain), "--rate",
                                std::to_string(o.rate_hz), "--duration",
                                std::to_string(o.duration_s), "--payload",
                                std::to_string(std::max(0, o.payload - kStateWireBytes)),
                                "--operator", n.op, "--stats-json", tag + "_" + n.user + ".json",
                                // loop allocations counted after discovery: a Cyclone writer
                                // allocates in its first write after each new match
                                "--warmup-ticks", std::to_string(warmup_ticks), "--quiet"};
  if (var.realtime) {
    v.insert(v.end(),
             {"--rt", "--cpu", std::to_string(n.cpu), "--rt-dds", var.dds_fifo ? "fifo" : "cfs"});
  }
  if (o.publish_inline) v.push_back("--publish-inline");
  if (!var.publish.empty()) v.insert(v.end(), {"--publish", var.publish});
  if (o.vr_server) v.insert(v.end(), {"--scene", "drilling"});
  if (!var.secure_dir.empty()) v.insert(v.end(), {"--secure", var.secure_dir});  // id = user
  return v;
}

// --vr-server: vr_server on the trainer's vendor, started before the nodes.
proc::Child StartVrServer(const Options& o, const Variant& var, const std::string& tag,
                          const std::string& vendor, int domain) {
  std::vector<std::string> sv = {o.vr_server_path,
                                 "--dds",
                                 vendor,
                                 "--domain",
                                 std::to_string(domain),
                                 "--duration",
                                 std::to_string(o.duration_s + 4),
                                 "--stats-json",
                                 tag + "_vr_server.json",
                                 "--quiet"};
  if (!var.secure_dir.empty()) sv.insert(sv.end(), {"--secure", var.secure_dir});
  if (var.realtime && var.dds_fifo && var.vr_server_rt) sv.push_back("--rt");
  proc::Child server = proc::Spawn(sv, tag + "_vr_server.log");
  usleep(1'000'000);  // BVH build and discovery before the nodes start
  return server;
}

// The figures of a pair from the two nodes' --stats-json (jt: trainer, js: student).
json PairFigures(const json& jt, const json& js, const std::string& a, const std::string& b,
                 json p) {
  // Both directions merged: trainer's one-way is student→trainer and vice versa.
  auto merged = [&](const char* k) {
    rt::Histogram h = FromJson(jt[k]);
    h.Merge(FromJson(js[k]));
    return h;
  };
  p["trainer_vendor"] = a;
  p["student_vendor"] = b;
  p["oneway_us"] = Figures(merged("oneway_us"), true);
  p["age_at_use_us"] = Figures(merged("age_at_use_us"), false);
  p["period_jitter_us"] = Figures(merged("period_jitter_us"), false);
  auto sum = [&](const char* k) { return jt.value(k, uint64_t{0}) + js.value(k, uint64_t{0}); };
  p["missed_deadlines"] = sum("missed_deadlines");
  p["lost"] = sum("lost");
  p["stale"] = sum("stale");
  p["rejected"] = sum("rejected_total");
  p["ticks"] = sum("ticks");
  p["received"] = sum("received");
  p["loop_allocations"] = jt["loop_allocations"].is_null() || js["loop_allocations"].is_null()
                              ? json()
                              : json(sum("loop_allocations"));
  // Inside the vendor's state write (Cyclone's message pool), counted apart by the loop.
  p["write_allocations"] = jt["write_allocations"].is_null() || js["write_allocations"].is_null()
                               ? json()
                               : json(sum("write_allocations"));
  p["tick_work_us"] = Figures(merged("tick_work_us"), true);
  p["publish"] = jt.value("publish", "");
  p["publish_writer"] = jt.value("publish_writer", "");
  p["realtime"] = jt.value("realtime", "");
  auto dir = [](const json& j) {
    json d;
    for (const char* k : {"oneway_us", "age_at_use_us", "period_jitter_us"}) {
      d[k] = j[k];
      d[k].erase("histogram");
      d[k].erase("max_ns");
    }
    for (const char* k : {"missed_deadlines", "lost", "stale", "received", "ticks"}) d[k] = j[k];
    return d;
  };
  p["directions"][b + "_to_" + a] = dir(jt);
  p["directions"][a + "_to_" + b] = dir(js);
  return p;
}

json RunPair(const Options& o, const std::string& a, const std::string& b, int domain,
             const Variant& var) {
  const std::string tag = o.workdir + "/" + (var.secure_dir.empty() ? "" : "secure_") + a + "_" +
                          b + (var.name.empty() ? "" : "_" + var.name);
  proc::Child server;
  if (o.vr_server) server = StartVrServer(o, var, tag, a, domain);
  Progress(o, std::string(var.secure_dir.empty() ? "" : "secure ") + "pair " + a +
                  " (trainer) <-> " + b + " (student)" +
                  (var.name.empty() ? "" : " [" + var.name + "]") + ", " + Seconds(o.duration_s) +
                  " ...");
  // --baseline: cyclictest beside the default pairs, so their missed deadlines are compared
  // with the machine's late wake-ups in the same seconds (a VM's stalls come and go).
  const bool during = o.baseline && var.name.empty() && var.secure_dir.empty();
  proc::Child cyclictest;
  if (during) cyclictest = StartCyclictest(o, tag + "_cyclictest.log");
  proc::Child t =
      proc::Spawn(NodeArgs(o, var, tag, domain,
                           {"trainer", "trainer", "student", a, o.op_trainer, var.cpu_trainer}),
                  tag + "_trainer.log", var.env);
  proc::Child s =
      proc::Spawn(NodeArgs(o, var, tag, domain,
                           {"student", "student", "trainer", b, o.op_student, var.cpu_student}),
                  tag + "_student.log", var.env);
  const double timeout = o.duration_s + 30;
  const int rt_ = proc::WaitFor(t, timeout);
  const int rs = proc::WaitFor(s, timeout);
  if (o.vr_server && proc::WaitFor(server, 30) != 0) {
    throw std::runtime_error("vr_server failed; log: " + proc::ReadFile(tag + "_vr_server.log"));
  }
  if (rt_ != 0 || rs != 0) {
    throw std::runtime_error("pair " + a + "_" + b + ": haptic_node exited with " +
                             std::to_string(rt_) + "/" + std::to_string(rs) + "; logs: " + tag +
                             "_*.log:\n" + proc::ReadFile(tag + "_trainer.log") +
                             proc::ReadFile(tag + "_student.log"));
  }
  const json jt = json::parse(proc::ReadFile(tag + "_trainer.json"));
  const json js = json::parse(proc::ReadFile(tag + "_student.json"));
  json p;
  if (during) p["cyclictest_during_us"] = FinishCyclictest(o, cyclictest, tag + "_cyclictest.log");
  if (o.vr_server) {
    rt::Histogram contact = FromJson(jt["contact_latency_us"]);
    contact.Merge(FromJson(js["contact_latency_us"]));
    p["contact_latency_us"] = Figures(contact, false);
    p["contact_latency_us"]["histogram"] = jt["contact_latency_us"]["histogram"];
    p["vr_server"] = json::parse(proc::ReadFile(tag + "_vr_server.json"));
  }
  return PairFigures(jt, js, a, b, std::move(p));
}

// The figures a comparison row needs.
json Summary(const json& p) {
  json s = {{"oneway_p50", p["oneway_us"]["p50"]},
            {"oneway_p99", p["oneway_us"]["p99"]},
            {"oneway_p999", p["oneway_us"]["p999"]},
            {"oneway_max", p["oneway_us"]["max"]},
            {"tick_work_p50", p["tick_work_us"]["p50"]},
            {"tick_work_p99", p["tick_work_us"]["p99"]},
            {"jitter_p99", p["period_jitter_us"]["p99"]},
            {"jitter_max", p["period_jitter_us"]["max"]},
            {"missed_deadlines", p["missed_deadlines"]},
            {"lost", p["lost"]},
            {"loop_allocations", p["loop_allocations"]},
            {"write_allocations", p["write_allocations"]},
            {"publish", p["publish"]}};
  if (p.contains("contact_latency_us")) {
    for (const char* k : {"p50", "p99", "max"}) {
      s[std::string("contact_") + k] = p["contact_latency_us"][k];
    }
  }
  return s;
}

// ddsperf prints, once a second, "50% X 90% Y 99% Z max W" of HALF the round trip.
json RunDdsperf(const Options& o, int domain, const std::string& when) {
  Progress(o, "baseline: ddsperf ping/pong " + when + ", " + Seconds(o.duration_s) + " ...");
  transport::TransportConfig tc;
  const std::string uri = "CYCLONEDDS_URI=" + transport::CycloneDdsConfigXml(tc);
  const std::string d = std::to_string(static_cast<int>(std::ceil(o.duration_s)) + 1);
  const std::string rate = std::to_string(static_cast<int>(o.rate_hz)) + "Hz";
  const std::string log_pong = o.workdir + "/ddsperf_pong.log",
                    log_ping = o.workdir + "/ddsperf_ping.log";
  // With --rt the pairs' loops are pinned apart (trainer CPU 1, student CPU 0), so every hop
  // crosses CPUs: ddsperf's pong and ping are pinned the same way. Unpinned, the scheduler put
  // them on one CPU or on two from one invocation to the next, and the floor flipped between
  // ≈ 41 and ≈ 68 µs half round trip (measured 10 s each on the 2-core VM).
  auto pinned = [&](int cpu, std::vector<std::string> argv) {
    if (o.realtime) argv.insert(argv.begin(), {"taskset", "-c", std::to_string(cpu)});
    return argv;
  };
  proc::Child pong = proc::Spawn(
      pinned(1, {"ddsperf", "-u", "-i", std::to_string(domain), "-D", d, "pong"}), log_pong, {uri});
  usleep(300000);
  proc::Child ping =
      proc::Spawn(pinned(0, {"ddsperf", "-u", "-i", std::to_string(domain), "-D", d, "ping", rate,
                             "size", std::to_string(std::max(0, o.payload - 32))}),
                  log_ping, {uri});
  proc::WaitFor(ping, o.duration_s + 20);
  proc::WaitFor(pong, 5);
  const std::string out = proc::ReadFile(log_ping);
  const std::regex re(
      R"(50% ([0-9.]+)us 90% ([0-9.]+)us 99% ([0-9.]+)us max ([0-9.]+)us cnt ([0-9]+))");
  std::vector<double> p50, p99, mx;
  uint64_t cnt = 0;
  for (auto it = std::sregex_iterator(out.begin(), out.end(), re); it != std::sregex_iterator();
       ++it) {
    p50.push_back(std::stod((*it)[1]));
    p99.push_back(std::stod((*it)[3]));
    mx.push_back(std::stod((*it)[4]));
    cnt += std::stoull((*it)[5]);
  }
  if (p50.empty()) throw std::runtime_error("ddsperf produced no latency lines; see " + log_ping);
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  json j;
  // RTT = 2 × the printed half round trip; per-second figures summarised by their median.
  j["p50"] = 2 * median(p50);
  j["p99"] = 2 * median(p99);
  j["max"] = 2 * *std::max_element(mx.begin(), mx.end());
  j["seconds"] = p50.size();
  j["roundtrips"] = cnt;
  j["method"] = "ddsperf -u ping " + rate + " size N / pong" +
                std::string(o.realtime ? " (ping on CPU 0, pong on CPU 1, as the pairs' loops)"
                                       : " (unpinned)") +
                "; RTT = 2 x printed; median of per-second figures";
  return j;
}

// cyclictest at the loops' rate and priority for the run's duration, its output to `log`.
proc::Child StartCyclictest(const Options& o, const std::string& log) {
  const int interval_us = static_cast<int>(std::lround(1e6 / o.rate_hz));
  return proc::Spawn(
      {"cyclictest", "-m", "-t1", "-p80", "-i", std::to_string(interval_us), "-D",
       std::to_string(static_cast<int>(std::ceil(o.duration_s))), "-q", "-h", "5000"},
      log);
}

// Waits for a StartCyclictest child and reads its histogram.
json FinishCyclictest(const Options& o, proc::Child& c, const std::string& log) {
  const int interval_us = static_cast<int>(std::lround(1e6 / o.rate_hz));
  const int rc = proc::WaitFor(c, o.duration_s + 20);
  const std::string out = proc::ReadFile(log);
  rt::Histogram h;
  std::istringstream in(out);
  std::string line;
  uint64_t overflows = 0;
  int64_t max_us = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line[0] != '#') {
      long long us = 0, n = 0;
      if (std::sscanf(line.c_str(), "%lld %lld", &us, &n) == 2 && n > 0)
        h.RecordMany(us * 1000 + 500, n);
    } else if (line.rfind("# Histogram Overflows:", 0) == 0) {
      overflows = std::stoull(line.substr(22));
    } else if (line.rfind("# Max Latencies:", 0) == 0) {
      max_us = std::stoll(line.substr(16));
    }
  }
  if (h.count() == 0) {
    throw std::runtime_error("cyclictest produced no histogram (exit " + std::to_string(rc) +
                             "); see " + log);
  }
  h.RecordMany(5000LL * 1000 + 500, overflows);
  h.NoteMax(max_us * 1000);
  json j;
  j["p50"] = h.PercentileUs(0.5);
  j["p99"] = h.PercentileUs(0.99);
  j["max"] = static_cast<double>(max_us);
  j["over_1ms"] = h.CountAbove(1000);
  j["samples"] = h.count();
  j["method"] = "cyclictest -m -t1 -p80 -i " + std::to_string(interval_us) + " -D S -q -h 5000";
  return j;
}

// The machine's own wake-up figures, alone after the pairs.
json RunCyclictest(const Options& o) {
  Progress(o, "baseline: cyclictest, " + Seconds(o.duration_s) + " ...");
  const std::string log = o.workdir + "/cyclictest.log";
  proc::Child c = StartCyclictest(o, log);
  return FinishCyclictest(o, c, log);
}

json Machine() {
  json m;
  m["nproc"] = sysconf(_SC_NPROCESSORS_ONLN);
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpu, line)) {
    if (line.rfind("model name", 0) == 0) {
      m["cpu"] = line.substr(line.find(':') + 2);
      break;
    }
  }
  std::ifstream os("/proc/sys/kernel/osrelease");
  std::string k;
  std::getline(os, k);
  m["kernel"] = k;
  return m;
}

void PrintPairs(const json& r) {
  std::printf("\n%-24s %8s %8s %8s %8s %8s | %8s %8s | %8s %8s %8s | %6s %5s %6s %6s\n",
              "pair (trainer_student)", "1way p50", "p90", "p99", "p99.9", "max", "age p50", "p99",
              "jit p50", "p99", "max", "missed", "lost", "stale", "allocs");
  for (const auto& [name, p] : r["pairs"].items()) {
    const auto& o = p["oneway_us"];
    std::printf(
        "%-24s %8.1f %8.1f %8.1f %8.1f %8.1f | %8.1f %8.1f | %8.1f %8.1f %8.1f | %6llu %5llu %6llu "
        "%6s\n",
        name.c_str(), o["p50"].get<double>(), o["p90"].get<double>(), o["p99"].get<double>(),
        o["p999"].get<double>(), o["max"].get<double>(), p["age_at_use_us"]["p50"].get<double>(),
        p["age_at_use_us"]["p99"].get<double>(), p["period_jitter_us"]["p50"].get<double>(),
        p["period_jitter_us"]["p99"].get<double>(), p["period_jitter_us"]["max"].get<double>(),
        static_cast<unsigned long long>(p["missed_deadlines"].get<uint64_t>()),
        static_cast<unsigned long long>(p["lost"].get<uint64_t>()),
        static_cast<unsigned long long>(p["stale"].get<uint64_t>()),
        p["loop_allocations"].is_null()
            ? "n/a"
            : std::to_string(p["loop_allocations"].get<uint64_t>()).c_str());
  }
  std::printf(
      "(all figures µs; one-way = send → hand-over in the peer process, both directions merged)\n");
  for (const auto& [name, p] : r["pairs"].items()) {
    if (!p.contains("cyclictest_during_us")) continue;
    const json& c = p["cyclictest_during_us"];
    std::printf(
        "cyclictest beside %s: wake-up p50 %.1f p99 %.1f max %.1f µs, %llu of %llu over 1 ms\n",
        name.c_str(), c["p50"].get<double>(), c["p99"].get<double>(), c["max"].get<double>(),
        static_cast<unsigned long long>(c["over_1ms"].get<uint64_t>()),
        static_cast<unsigned long long>(c["samples"].get<uint64_t>()));
  }
}

void PrintContactAndComparisons(const json& r) {
  if (r.contains("contact_latency_us")) {
    for (const auto& [name, p] : r["pairs"].items()) {
      std::printf(
          "contact round trip (pose sent → Contact back from vr_server), %s: p50 %.1f p99 %.1f max "
          "%.1f µs; vr_server query p50 %.1f p99 %.1f µs\n",
          name.c_str(), p["contact_latency_us"]["p50"].get<double>(),
          p["contact_latency_us"]["p99"].get<double>(),
          p["contact_latency_us"]["max"].get<double>(),
          p["vr_server"]["query_us"]["p50"].get<double>(),
          p["vr_server"]["query_us"]["p99"].get<double>());
    }
  }
  for (const char* section : {"deadline_liveliness", "publish_thread", "rt_modes"}) {
    if (!r.contains(section)) continue;
    std::printf("%s (one-way p50/p99/p99.9, tick work p50/p99, jitter p99, missed):\n", section);
    for (const auto& [k, per] : r[section].items()) {
      for (const auto& [k2, f] : per.items()) {
        std::printf("  %-24s %-36s %7.1f %7.1f %7.1f | %6.1f %6.1f | %6.1f | %llu", k.c_str(),
                    k2.c_str(), f["oneway_p50"].get<double>(), f["oneway_p99"].get<double>(),
                    f["oneway_p999"].get<double>(), f["tick_work_p50"].get<double>(),
                    f["tick_work_p99"].get<double>(), f["jitter_p99"].get<double>(),
                    static_cast<unsigned long long>(f["missed_deadlines"].get<uint64_t>()));
        if (f.contains("contact_p50")) {
          std::printf(" | contact p50 %.1f p99 %.1f", f["contact_p50"].get<double>(),
                      f["contact_p99"].get<double>());
        }
        std::printf("\n");
      }
    }
  }
}

void PrintSecurityAndBaseline(const json& r) {
  if (r.contains("security")) {
    for (const auto& [vendor, s] : r["security"].items()) {
      if (!s.is_object() || !s.contains("oneway_us")) continue;
      std::printf(
          "security (%s), %s: one-way p50 %.1f p99 %.1f µs (plain %.1f / %.1f), "
          "missed %llu lost %llu\n",
          r["security"].value("protection", "").c_str(), vendor.c_str(),
          s["oneway_us"]["p50"].get<double>(), s["oneway_us"]["p99"].get<double>(),
          s["plain_oneway_us"]["p50"].get<double>(), s["plain_oneway_us"]["p99"].get<double>(),
          static_cast<unsigned long long>(s["missed_deadlines"].get<uint64_t>()),
          static_cast<unsigned long long>(s["lost"].get<uint64_t>()));
    }
    if (r["security"].contains("skipped")) {
      for (const auto& [pair, why] : r["security"]["skipped"].items()) {
        std::printf("security, %s: not run: %s\n", pair.c_str(), why.get<std::string>().c_str());
      }
    }
  }
  if (r.contains("baseline")) {
    const auto& b = r["baseline"];
    const json& d = b["ddsperf_rtt_us"];
    if (d.contains("before")) {
      std::printf("baseline: ddsperf RTT p50 %.1f before / %.1f after the pairs, p99 %.1f / %.1f\n",
                  d["before"]["p50"].get<double>(), d["after"]["p50"].get<double>(),
                  d["before"]["p99"].get<double>(), d["after"]["p99"].get<double>());
    }
    std::printf(
        "baseline: ddsperf RTT p50 %.1f p99 %.1f µs; cyclictest wake-up p50 %.1f p99 %.1f max %.1f "
        "µs, %llu of %llu over 1 ms\n",
        d["p50"].get<double>(), d["p99"].get<double>(), b["cyclictest_us"]["p50"].get<double>(),
        b["cyclictest_us"]["p99"].get<double>(), b["cyclictest_us"]["max"].get<double>(),
        static_cast<unsigned long long>(b["cyclictest_us"]["over_1ms"].get<uint64_t>()),
        static_cast<unsigned long long>(b["cyclictest_us"]["samples"].get<uint64_t>()));
  }
}

void PrintTable(const json& r) {
  PrintPairs(r);
  PrintContactAndComparisons(r);
  PrintSecurityAndBaseline(r);
  if (r.contains("targets")) {
    std::printf("targets:\n");
    for (const auto& [name, t] : r["targets"].items()) {
      std::printf("  %-40s %10.3f  limit %10.3f  %s\n", name.c_str(), t["value"].get<double>(),
                  t["limit"].get<double>(), t["met"].get<bool>() ? "met" : "NOT MET");
    }
  }
}

void AddTarget(json& r, const std::string& name, double value, double limit) {
  r["targets"][name] = {{"value", value}, {"limit", limit}, {"met", value <= limit}};
}

// The flags that are not Options.
struct Args {
  std::string json_path, pairs_csv;
  bool no_rt = false;
};

void AddOptions(CLI::App& app, Options& o, Args& a) {
  app.add_option("--duration", o.duration_s, "seconds per pair and per baseline")
      ->check(cli::FiniteRange(1.0, 3600.0, "s"))
      ->capture_default_str();
  app.add_option("--rate", o.rate_hz, "loop rate [Hz]")
      ->check(cli::FiniteRange(10.0, 10000.0, "Hz"))
      ->capture_default_str();
  app.add_option("--payload", o.payload,
                 "HapticState size on the wire [bytes], ≥ 324 (the state itself)")
      ->check(CLI::Range(kStateWireBytes, 4096 + kStateWireBytes))
      ->capture_default_str();
  app.add_option("--pairs", a.pairs_csv,
                 "comma-separated trainer_student vendor pairs (default: fastdds_fastdds,"
                 "cyclonedds_cyclonedds,fastdds_cyclonedds)");
  app.add_flag("--baseline", o.baseline,
               "also run ddsperf ping/pong (before and after the pairs; the ratios use the mean) "
               "and cyclictest");
  app.add_flag("--no-rt", a.no_rt, "run the nodes without --rt (SCHED_OTHER, unpinned)");
  app.add_flag("--publish-inline", o.publish_inline, "nodes call DDS write() on the loop thread");
  app.add_flag("--compare-deadline", o.compare_deadline,
               "also run each pair with the state topic's former DDS deadline (5 ms) and "
               "liveliness (100 ms) on both vendors: deadline_liveliness in the JSON");
  app.add_flag("--rt-modes", o.rt_modes,
               "also run each pair under each scheduling/pinning choice (loop FIFO with DDS "
               "threads CFS, all FIFO, same CPU, unpinned, loop FIFO unpinned with DDS threads "
               "CFS, all CFS): rt_modes in the JSON");
  app.add_flag("--compare-publish", o.compare_publish,
               "also run each pair with haptic_node --publish thread (the former hand-off "
               "writer): publish_thread in the JSON");
  app.add_option("--json", a.json_path, "write every figure to this JSON file");
  app.add_option("--haptic-node", o.haptic_node,
                 "path of haptic_node (default: next to this program)");
  app.add_option("--workdir", o.workdir,
                 "folder for the nodes' logs and JSON (default: a new temp folder)");
  app.add_flag("--quiet", o.quiet, "no progress lines");
  app.add_flag("--vr-server", o.vr_server,
               "also run vr_server (trainer's vendor); both users drill with 40 N, and the pose → "
               "Contact round trip is reported as contact_latency_us");
  app.add_option("--secure", o.secure_dir,
                 "DDS Security folder (launch-scripts/security-setup DIR, identities trainer, "
                 "student[, vr_server]): also run every same-vendor pair secured and report "
                 "security.<vendor>.oneway_us next to the plain figures of this invocation");
}

// --pairs into o.pairs; a bad item is an InputError naming it.
void ParsePairs(Options& o, std::string pairs_csv) {
  const std::vector<std::string> vendors = {"fastdds", "cyclonedds"};
  if (pairs_csv.empty()) pairs_csv = "fastdds_fastdds,cyclonedds_cyclonedds,fastdds_cyclonedds";
  std::stringstream ss(pairs_csv);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto us = item.find('_');
    const std::string a = item.substr(0, us),
                      b = us == std::string::npos ? "" : item.substr(us + 1);
    if (std::find(vendors.begin(), vendors.end(), a) == vendors.end() ||
        std::find(vendors.begin(), vendors.end(), b) == vendors.end()) {
      throw core::InputError("--pairs: '" + item +
                             "' is not VENDOR_VENDOR with vendors fastdds, cyclonedds");
    }
    o.pairs.push_back(item);
  }
}

// The programs, the operators, the security folder (checked before any pair runs: one line
// and exit 2) and the work folder.
void Prepare(Options& o) {
  if (o.haptic_node.empty()) o.haptic_node = proc::FindSibling("haptic_node");
  o.vr_server_path = proc::FindSibling("vr_server");
  if (o.vr_server) {
    o.op_trainer = "force:force=40,ramp=1,start=1.5";
    o.op_student = "force:force=40,ramp=1,start=1.5";
  }
  if (!o.secure_dir.empty()) {
    std::vector<std::string> ids = {"trainer", "student"};
    if (o.vr_server) ids.push_back("vr_server");
    for (const std::string& id : ids) {
      transport::TransportConfig tc;
      tc.security_dir = o.secure_dir;
      tc.security_identity = id;
      transport::ResolveSecurityFiles(tc);
    }
  }
  if (o.workdir.empty()) {
    char tmpl[] = "/tmp/latency_bench.XXXXXX";
    if (!mkdtemp(tmpl)) throw std::runtime_error("cannot create a temp folder");
    o.workdir = tmpl;
  }
}

std::pair<std::string, std::string> Vendors(const std::string& pair) {
  const auto us = pair.find('_');
  return {pair.substr(0, us), pair.substr(us + 1)};
}

// A secured pair's figures next to the plain pair's.
json SecureFigures(const json& sp, const json& plain) {
  json sec;
  sec["oneway_us"] = {{"p50", sp["oneway_us"]["p50"]},
                      {"p99", sp["oneway_us"]["p99"]},
                      {"max", sp["oneway_us"]["max"]},
                      {"count", sp["oneway_us"]["count"]}};
  sec["plain_oneway_us"] = {{"p50", plain["oneway_us"]["p50"]}, {"p99", plain["oneway_us"]["p99"]}};
  sec["overhead_us"] = {
      {"p50", sp["oneway_us"]["p50"].get<double>() - plain["oneway_us"]["p50"].get<double>()},
      {"p99", sp["oneway_us"]["p99"].get<double>() - plain["oneway_us"]["p99"].get<double>()}};
  for (const char* k : {"period_jitter_us", "age_at_use_us"}) sec[k] = sp[k];
  for (const char* k : {"missed_deadlines", "lost", "stale", "received", "loop_allocations"}) {
    sec[k] = sp[k];
  }
  if (sp.contains("contact_latency_us")) {
    sec["contact_latency_us"] = sp["contact_latency_us"];
    sec["contact_latency_us"].erase("histogram");
  }
  return sec;
}

// --secure: the same-vendor pairs again with DDS Security.
void RunSecure(const Options& o, const Variant& def, int& domain, json& r) {
  // Same vendor only: secure Fast DDS <-> Cyclone DDS handshakes fail (cyclonedds #701).
  Variant secure = def;
  secure.secure_dir = o.secure_dir;
  for (const std::string& p : o.pairs) {
    const auto [a, b] = Vendors(p);
    if (a != b) {
      r["security"]["skipped"][p] = "mixed-vendor secure handshake fails (cyclonedds #701)";
      continue;
    }
    const json sp = RunPair(o, a, b, domain++, secure);
    r["security"][a] = SecureFigures(sp, r["pairs"][p]);
  }
  std::ifstream gov(o.secure_dir + "/governance.xml");
  const std::string g((std::istreambuf_iterator<char>(gov)), std::istreambuf_iterator<char>());
  const auto k = g.find("<data_protection_kind>");
  r["security"]["protection"] =
      k == std::string::npos ? "" : g.substr(k + 22, g.find('<', k + 22) - k - 22);
}

// --compare-deadline, --compare-publish, --rt-modes: each pair again per variant.
void RunComparisons(const Options& o, const Variant& def, int& domain, json& r) {
  if (o.compare_deadline) {
    Variant dl = def;
    dl.name = "deadline";
    dl.env = {"HVT_STATE_DEADLINE_MS=5"};
    for (const std::string& p : o.pairs) {
      const auto [a, b] = Vendors(p);
      const json with = RunPair(o, a, b, domain++, dl);
      r["deadline_liveliness"][p] = {{"without", Summary(r["pairs"][p])},
                                     {"with_deadline_5ms_liveliness_100ms", Summary(with)}};
    }
  }
  if (o.compare_publish) {
    Variant th = def;
    th.name = "thread";
    th.publish = "thread";
    for (const std::string& p : o.pairs) {
      const auto [a, b] = Vendors(p);
      r["publish_thread"][p] = {{"inline", Summary(r["pairs"][p])},
                                {"thread", Summary(RunPair(o, a, b, domain++, th))}};
    }
  }
  if (o.rt_modes) {
    for (const Variant& v : RtModes(o.vr_server)) {
      for (const std::string& p : o.pairs) {
        const auto [a, b] = Vendors(p);
        r["rt_modes"][v.name][p] = Summary(RunPair(o, a, b, domain++, v));
      }
    }
  }
}

// --vr-server: two users at 1 kHz per pair; the figure of the issue is the worst pair.
void ContactTargets(const Options& o, json& r) {
  double worst = -1;
  for (const std::string& p : o.pairs) {
    const auto& c = r["pairs"][p]["contact_latency_us"];
    if (c["p99"].get<double>() > worst) {
      worst = c["p99"].get<double>();
      r["contact_latency_us"] = {
          {"p50", c["p50"]}, {"p99", c["p99"]}, {"max", c["max"]}, {"pair", p}};
    }
    r["pairs"][p]["contact_latency_us"].erase("histogram");
    const json& vs = r["pairs"][p]["vr_server"];
    if (vs.contains("contact_write_allocations") && !vs["contact_write_allocations"].is_null()) {
      AddTarget(r, p + " vr_server Contact write allocations (== 0)",
                vs["contact_write_allocations"].get<double>(), 0);
    }
  }
  AddTarget(r, "contact latency p99 us, 2 users at 1 kHz (<= 300)", worst, 300);
}

// The ddsperf RTT of the invocation: the mean of one run before and one after the pairs.
json MeanRtt(const json& before, const json& after) {
  json rtt;
  for (const char* k : {"p50", "p99"}) {
    rtt[k] = 0.5 * (before[k].get<double>() + after[k].get<double>());
  }
  rtt["max"] = std::max(before["max"].get<double>(), after["max"].get<double>());
  rtt["method"] = before["method"].get<std::string>() +
                  "; the mean of one run before and one after the default pairs";
  rtt["before"] = before;
  rtt["after"] = after;
  return rtt;
}

bool SameVendor(const std::string& p) {
  const auto [a, b] = Vendors(p);
  return a == b;
}

// --baseline: the pairs against ddsperf's half round trip and cyclictest beside them.
void BaselineTargets(const Options& o, json& r) {
  const double half50 = r["baseline"]["ddsperf_rtt_us"]["p50"].get<double>() / 2;
  const double half99 = r["baseline"]["ddsperf_rtt_us"]["p99"].get<double>() / 2;
  double worst50 = 0, worst99 = 0, slower_same_p50 = 0;
  for (const std::string& p : o.pairs) {
    const auto& f = r["pairs"][p]["oneway_us"];
    if (SameVendor(p)) {
      worst50 = std::max(worst50, f["p50"].get<double>());
      worst99 = std::max(worst99, f["p99"].get<double>());
      slower_same_p50 = std::max(slower_same_p50, f["p50"].get<double>());
    }
  }
  if (worst50 > 0) {
    r["ratio_p50"] = worst50 / half50;
    r["ratio_p99"] = worst99 / half99;
    AddTarget(r, "ratio_p50 (<= 1.5)", r["ratio_p50"], 1.5);
    AddTarget(r, "ratio_p99 (<= 2)", r["ratio_p99"], 2.0);
    AddTarget(r, "same-vendor one-way p50 us (<= 40)", worst50, 40);
    AddTarget(r, "same-vendor one-way p99 us (<= 150)", worst99, 150);
  }
  for (const std::string& p : o.pairs) {
    const auto& pr = r["pairs"][p];
    AddTarget(r, p + " jitter p99 us (<= 100)", pr["period_jitter_us"]["p99"].get<double>(), 100);
    AddTarget(r, p + " one-way p99.9 us (<= 1000)", pr["oneway_us"]["p999"].get<double>(), 1000);
    // cyclictest beside the pair, one wake-up per tick of one loop: scaled to both loops.
    const auto& ct = pr["cyclictest_during_us"];
    const double allowed = ct["over_1ms"].get<double>() * pr["ticks"].get<double>() /
                           std::max(1.0, ct["samples"].get<double>());
    AddTarget(r, p + " missed deadlines (<= cyclictest beside it)",
              pr["missed_deadlines"].get<double>(), allowed);
    if (!SameVendor(p) && slower_same_p50 > 0) {
      r["mixed_ratio_p50"] = pr["oneway_us"]["p50"].get<double>() / slower_same_p50;
      AddTarget(r, p + " p50 / slower same-vendor (<= 1.5)", r["mixed_ratio_p50"], 1.5);
    }
    if (!pr["loop_allocations"].is_null()) {
      AddTarget(r, p + " loop allocations (== 0)", pr["loop_allocations"].get<double>(), 0);
    }
  }
}

json Config(const Options& o) {
  return {{"duration_s", o.duration_s},
          {"rate_hz", o.rate_hz},
          {"payload_bytes", o.payload},
          {"realtime", o.realtime},
          {"publish_inline", o.publish_inline},
          {"rt_default",
           "loop SCHED_FIFO 80 pinned (trainer cpu 1, student cpu 0), DDS threads SCHED_FIFO 70"},
          {"qos", "best effort, keep-last 1, volatile"}};
}

// Every run of the invocation, in order: ddsperf before, the pairs, ddsperf after, secure
// pairs, comparisons, then cyclictest alone.
json RunAll(const Options& o) {
  json r;
  r["machine"] = Machine();
  r["config"] = Config(o);
  int domain = 60 + static_cast<int>(getpid() % 50);
  Variant def;
  def.realtime = o.realtime;
  // ddsperf's floor moves between minutes on a shared VM (57 and 99 µs RTT p50 in two
  // invocations minutes apart): the baseline brackets the default pairs, one run before and
  // one after, and the ratios use their mean.
  json ddsperf_before;
  if (o.baseline) ddsperf_before = RunDdsperf(o, domain++, "before the pairs");
  for (const std::string& p : o.pairs) {
    const auto [a, b] = Vendors(p);
    r["pairs"][p] = RunPair(o, a, b, domain++, def);
  }
  json ddsperf_after;
  if (o.baseline) ddsperf_after = RunDdsperf(o, domain++, "after the pairs");
  if (!o.secure_dir.empty()) RunSecure(o, def, domain, r);
  RunComparisons(o, def, domain, r);
  if (o.vr_server) ContactTargets(o, r);
  if (o.baseline) {
    r["baseline"]["ddsperf_rtt_us"] = MeanRtt(ddsperf_before, ddsperf_after);
    r["baseline"]["cyclictest_us"] = RunCyclictest(o);
    BaselineTargets(o, r);
  }
  r["workdir"] = o.workdir;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  Args args;
  CLI::App app{
      "latency_bench: runs a trainer and a student haptic_node as two processes on loopback and\n"
      "measures the direct peer exchange (one-way latency, age at use, loop jitter, missed\n"
      "deadlines, lost and stale samples) per DDS vendor pair; --baseline adds ddsperf\n"
      "ping/pong and cyclictest in the same invocation and reports the target ratios.",
      "latency_bench"};
  AddOptions(app, o, args);
  if (const int rc = cli::Parse(app, argc, argv); rc >= 0) return rc;
  o.realtime = !args.no_rt;

  return cli::Guarded("latency_bench", [&]() -> int {
    cli::CheckWritable(args.json_path, "--json");  // fail now, not after minutes of measuring
    ParsePairs(o, args.pairs_csv);
    Prepare(o);
    const json r = RunAll(o);
    if (!args.json_path.empty()) {
      std::ofstream f(args.json_path);
      if (!f) throw core::InputError("--json: cannot write '" + args.json_path + "'");
      f << r.dump(2) << "\n";
    }
    PrintTable(r);
    return 0;
  });
}
