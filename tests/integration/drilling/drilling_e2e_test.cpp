// End-to-end bone drilling: vr_server and haptic_node as real processes over DDS. A scripted
// operator pushes the simulated drill with 42 N; the recorded trial must show the collision,
// drilling at ≈1.0 cm/s (eq. 2.23: 42 N ⇒ 1.0 cm/s) and the end point 5 cm past the entry.
// Every figure is taken in the simulation's own time — ticks of the record (1 ms each, the
// display integrates one period per tick) — never in wall-clock time: a loaded VM stretches
// wall time (the loop skips overrun periods) but not the physics.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hvt/proc/process.hpp"
#include "hvt/scenes/scene.hpp"

namespace {

constexpr double kRateHz = 1000.0;

struct Row {
  double t;  // wall clock [s]: never asserted
  uint64_t seq;
  double z, vz, fz, depth;
  uint32_t state, events;
  int in_contact;
};

std::vector<Row> ReadTrial(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  std::vector<std::string> cols;
  {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cols.push_back(c);
  }
  auto idx = [&](const std::string& n) {
    return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), n) - cols.begin());
  };
  const std::size_t it = idx("t_ns"), iq = idx("seq"), iz = idx("z"), ivz = idx("vz"),
                    ifz = idx("fz"), id = idx("depth"), is = idx("scene_state"), ie = idx("events"),
                    ic = idx("in_contact");
  std::vector<Row> rows;
  while (std::getline(f, line)) {
    std::vector<std::string> v;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) v.push_back(c);
    rows.push_back({std::stod(v[it]) * 1e-9, std::stoull(v[iq]), std::stod(v[iz]),
                    std::stod(v[ivz]), std::stod(v[ifz]), std::stod(v[id]),
                    static_cast<uint32_t>(std::stoul(v[is])),
                    static_cast<uint32_t>(std::stoul(v[ie])), std::stoi(v[ic])});
  }
  return rows;
}

class Drilling : public ::testing::TestWithParam<std::pair<const char*, const char*>> {};

TEST_P(Drilling, ScriptedOperatorCollidesDrillsAtOneCmPerSecondAndReachesTheEndPoint) {
  const auto [server_dds, node_dds] = GetParam();
  char tmpl[] = "/tmp/hvt_drilling.XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  const std::string domain = std::to_string(170 + getpid() % 40);
  hvt::proc::Child server =
      hvt::proc::Spawn({HVT_VR_SERVER, "--dds", server_dds, "--domain", domain, "--duration", "14",
                        "--stats-json", dir + "/vr.json"},
                       dir + "/vr.log");
  usleep(1'000'000);  // BVH build
  // The operator waits 1.5 s before pushing: discovery between vendors takes up to ≈1 s.
  hvt::proc::Child node = hvt::proc::Spawn(
      {HVT_HAPTIC_NODE, "--user", "student", "--role", "student", "--peer", "trainer", "--dds",
       node_dds, "--domain", domain, "--scene", "drilling", "--operator",
       "force:force=42,ramp=1,start=1.5", "--duration", "9.5", "--record", dir + "/trial.csv",
       "--stats-json", dir + "/node.json",
       // Count the loop's allocations from when the operator starts, after discovery: a
       // Cyclone writer allocates in its first write after each new remote match (README
       // "The 1 kHz thread"), and Fast DDS <-> Cyclone discovery takes up to ~1 s.
       "--warmup-ticks", "1500", "--quiet"},
      dir + "/node.log");
  ASSERT_EQ(hvt::proc::WaitFor(node, 40), 0) << hvt::proc::ReadFile(dir + "/node.log");
  ASSERT_EQ(hvt::proc::WaitFor(server, 40), 0) << hvt::proc::ReadFile(dir + "/vr.log");

  const std::vector<Row> rows = ReadTrial(dir + "/trial.csv");
  ASSERT_EQ(rows.size(), 9500u);
  auto first = [&](uint32_t bit) {
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (rows[i].events & bit) return static_cast<long>(i);
    }
    return -1L;
  };
  const long collision = first(hvt::scenes::kEventCollision);
  const long drill = first(hvt::scenes::kEventDrillStart);
  const long end = first(hvt::scenes::kEventEndPoint);
  ASSERT_GE(collision, 0) << "no collision event";
  ASSERT_GE(drill, collision) << "drilling must start after the collision";
  ASSERT_GT(end, drill) << "no end-point event after drilling started";
  // The skull surface is placed 2 cm ahead of the tool (vr_server --gap default).
  EXPECT_NEAR(rows[collision].z, 0.02, 0.003);
  // End point: 5 cm past entry; the event fires on entering the ±2 mm window. The recorded
  // depth is vr_server's, one contact round trip (≈ 1–2 ms, 10–20 µm) behind the scene's own.
  EXPECT_GE(rows[end].depth, 0.048 - 0.0005);
  EXPECT_LE(rows[end].depth, 0.052);
  // Drilling velocity between drill start and end point: Λ f² with the measured thrust.
  std::vector<double> v;
  for (long i = drill + 500; i < end; ++i) v.push_back(rows[i].vz);
  ASSERT_GT(v.size(), 1000u);
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  EXPECT_NEAR(v[v.size() / 2], 0.010, 0.0005) << "median drilling velocity [m/s]";
  // Depth rate while drilling, from the record's own depth and tick counts (simulated time).
  const long from = drill + 500;
  const double sim_s = static_cast<double>(rows[end].seq - rows[from].seq) / kRateHz;
  ASSERT_GT(sim_s, 1.0);
  EXPECT_NEAR((rows[end].depth - rows[from].depth) / sim_s, 0.010, 0.001) << "depth rate [m/s]";
  // Drill start to end point: ≈5 cm at 1 cm/s, ≈5 s of simulated time (ticks, not wall time).
  EXPECT_NEAR(static_cast<double>(rows[end].seq - rows[drill].seq) / kRateHz, 5.0, 0.4);
  // Tick counts stand for simulated time only if the record has no gap.
  for (long i = drill + 1; i <= end; ++i) {
    ASSERT_EQ(rows[i].seq, rows[i - 1].seq + 1) << "record has a gap at row " << i;
  }

  const nlohmann::json node_stats = nlohmann::json::parse(hvt::proc::ReadFile(dir + "/node.json"));
  EXPECT_GT(node_stats["contacts"].get<uint64_t>(), 5000u);
  EXPECT_EQ(node_stats["loop_allocations"].get<uint64_t>(), 0u);
  const nlohmann::json vr = nlohmann::json::parse(hvt::proc::ReadFile(dir + "/vr.json"));
  EXPECT_GT(vr["users"]["student"]["poses"].get<uint64_t>(), 8000u);
  EXPECT_EQ(vr["users"]["student"]["invalid_poses"].get<uint64_t>(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Vendors, Drilling,
                         ::testing::Values(std::make_pair("cyclonedds", "cyclonedds"),
                                           std::make_pair("fastdds", "cyclonedds")),
                         [](const auto& info) {
                           return std::string(info.param.first) + "_" + info.param.second;
                         });

}  // namespace
