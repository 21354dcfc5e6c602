// collision_bench --json FILE [--samples N] [--paced-seconds S] [--seed K] [--bv obbrss,rss,obb]
//
// Times hvt::collision::ContactQuery::Update on the generated Table 2.3 meshes (skull 48 752
// triangles, drill 4 288) for tool poses near contact: a scripted approach → drill 5 cm →
// retract → hover path with jitter, plus random poses near the surface. Reports, for every BV
// type, the full update and its parts (FCL candidate collide, exact segment–triangle tests,
// optional tool-mesh collide), and two users interleaved, unpaced and paced at 1 kHz.
// Prints a summary and writes JSON (keys collision_query_us.{p50,p99,max}, …). Never asserts.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "hvt/collision/contact_query.hpp"
#include "hvt/core/clock.hpp"
#include "hvt/core/error.hpp"

namespace hvt::collision {
namespace {

using Eigen::Vector3d;
using nlohmann::json;

core::ToolState Pose(const Vector3d& tip_W, const Vector3d& axis_W) {
  core::ToolState t;
  t.p_W = tip_W;
  t.q_WT = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis_W.normalized());
  return t;
}

/// Percentiles in µs of samples in ns (nearest rank).
json Stats(std::vector<int64_t> ns) {
  json j;
  if (ns.empty()) return json{{"n", 0}};
  std::sort(ns.begin(), ns.end());
  auto q = [&](double p) {
    return 1e-3 * static_cast<double>(ns[static_cast<std::size_t>(p * (ns.size() - 1))]);
  };
  double sum = 0.0;
  for (auto v : ns) sum += static_cast<double>(v);
  j["n"] = ns.size();
  j["p50"] = q(0.50);
  j["p90"] = q(0.90);
  j["p99"] = q(0.99);
  j["p999"] = q(0.999);
  j["max"] = 1e-3 * static_cast<double>(ns.back());
  j["mean"] = 1e-3 * sum / static_cast<double>(ns.size());
  return j;
}

/// A drilling site: the skull surface point where the ray from outside along `axis` enters.
struct Site {
  Vector3d axis;
  Vector3d entry;
};

Site FindSite(ContactQuery& q, const Vector3d& outward_dir) {
  const Vector3d axis = -outward_dir.normalized();
  // Move the tip in from 30 cm in 5 cm steps until the 12 cm axis segment reaches the surface.
  for (double r = 0.30; r > 0.0; r -= 0.05) {
    const auto hit = q.CastAxis(Pose(-r * axis, axis));
    if (hit) return {axis, hit->point_W};
  }
  throw core::InputError("collision_bench: no skull surface along the site direction");
}

/// 1 kHz samples: approach from 2 cm out at 1 cm/s, drill 5 cm at 1 cm/s, retract at 5 cm/s to
/// 2 cm out, hover 0–3 mm above the surface; Gaussian jitter on position (50 µm) and axis
/// (0.2°). Repeated until n samples.
std::vector<core::ToolState> ScriptedPath(const Site& site, std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> pos(0.0, 50e-6), ang(0.0, 0.2 * M_PI / 180.0);
  std::vector<double> s;  // tip position along the axis, 0 at the entry point [m]
  for (int k = 0; k < 2000; ++k) s.push_back(-0.02 + 1e-5 * k);
  for (int k = 0; k < 5000; ++k) s.push_back(1e-5 * k);
  for (int k = 0; k < 1400; ++k) s.push_back(0.05 - 5e-5 * k);
  for (int k = 0; k < 1600; ++k) s.push_back(-0.0015 + 0.0015 * std::sin(2 * M_PI * k / 400.0));
  const Vector3d e1 = site.axis.unitOrthogonal(), e2 = site.axis.cross(e1);
  std::vector<core::ToolState> path;
  path.reserve(n);
  while (path.size() < n) {
    for (double sk : s) {
      if (path.size() == n) break;
      const Vector3d axis = (site.axis + ang(rng) * e1 + ang(rng) * e2).normalized();
      const Vector3d tip = site.entry + sk * site.axis + Vector3d(pos(rng), pos(rng), pos(rng));
      path.push_back(Pose(tip, axis));
    }
  }
  return path;
}

/// Random poses near the surface: tip −3…+8 cm from a random surface point, axis within 70° of
/// the inward normal (as in the unit test).
std::vector<core::ToolState> RandomNearSurface(const TriangleMesh& skull, std::size_t n,
                                               unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<std::size_t> tri(0, skull.triangles.size() - 1);
  std::vector<core::ToolState> poses;
  poses.reserve(n);
  while (poses.size() < n) {
    const auto& t = skull.triangles[tri(rng)];
    double m1 = u(rng), m2 = u(rng);
    if (m1 + m2 > 1.0) {
      m1 = 1.0 - m1;
      m2 = 1.0 - m2;
    }
    const Vector3d& p0 = skull.vertices_m[t[0]];
    const Vector3d d1 = skull.vertices_m[t[1]] - p0, d2 = skull.vertices_m[t[2]] - p0;
    const Vector3d n_out = d1.cross(d2).normalized();
    const Eigen::AngleAxisd spin(2.0 * M_PI * u(rng), n_out);
    const Vector3d axis =
        Eigen::AngleAxisd(70.0 * M_PI / 180.0 * u(rng), spin * n_out.unitOrthogonal()) * -n_out;
    poses.push_back(Pose(p0 + m1 * d1 + m2 * d2 + (-0.03 + 0.11 * u(rng)) * axis, axis));
  }
  return poses;
}

struct Timings {
  std::vector<int64_t> update, update_casting, broadphase, ray, body, candidates;
  std::size_t contact_started = 0, drilling = 0, free = 0;
};

/// Full updates, timed from outside (no phase clocks inside), then again with phase times.
Timings RunPath(const std::shared_ptr<const CollisionWorld>& world,
                const std::vector<core::ToolState>& path) {
  Timings t;
  core::ContactInfo out;
  {
    ContactQuery q(world);
    for (const auto& p : path) q.Update(p, out);  // warm-up pass
    q.Reset();
    for (const auto& p : path) {
      const int64_t t0 = core::MonotonicNs();
      const ContactStatus s = q.Update(p, out);
      const int64_t dt = core::MonotonicNs() - t0;
      t.update.push_back(dt);
      if (q.Diagnostics().axis_cast) t.update_casting.push_back(dt);
      t.contact_started += s == ContactStatus::kContactStarted;
      t.drilling += s == ContactStatus::kDrilling;
      t.free += s == ContactStatus::kFree || s == ContactStatus::kReleased;
    }
  }
  ContactQueryConfig c;
  c.record_phase_times = true;
  ContactQuery q(world, c);
  for (const auto& p : path) {
    q.Update(p, out);
    const QueryDiagnostics& d = q.Diagnostics();
    if (d.axis_cast) {
      t.broadphase.push_back(d.broadphase_ns);
      t.ray.push_back(d.ray_ns);
      t.candidates.push_back(d.candidates * 1000);  // Stats() divides by 1000
    }
    if (!q.Latched()) {
      (void)q.ToolBodyContact(p);
      t.body.push_back(q.Diagnostics().tool_body_ns);
    }
  }
  return t;
}

json RandomNear(const std::shared_ptr<const CollisionWorld>& world,
                const std::vector<core::ToolState>& poses) {
  ContactQuery q(world);
  core::ContactInfo out;
  std::vector<int64_t> ns;
  std::size_t hits = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (const auto& p : poses) {
      q.Reset();  // always from free: every update casts
      const int64_t t0 = core::MonotonicNs();
      q.Update(p, out);
      const int64_t dt = core::MonotonicNs() - t0;
      if (pass == 1) {
        ns.push_back(dt);
        hits += out.in_contact;
      }
    }
  }
  json j = Stats(ns);
  j["hit_fraction"] = static_cast<double>(hits) / static_cast<double>(poses.size());
  return j;
}

/// Two users, A then B in every tick; unpaced (back to back) or paced at 1 kHz (absolute
/// CLOCK_MONOTONIC deadlines, as vr_server would see samples arrive).
json TwoUsers(const std::shared_ptr<const CollisionWorld>& world,
              const std::vector<core::ToolState>& a, const std::vector<core::ToolState>& b,
              bool paced) {
  ContactQuery qa(world), qb(world);
  core::ContactInfo out;
  std::vector<int64_t> update, tick;
  const std::size_t n = std::min(a.size(), b.size());
  update.reserve(2 * n);
  tick.reserve(n);
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  std::size_t late = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (paced) {
      next.tv_nsec += 1'000'000;
      if (next.tv_nsec >= 1'000'000'000) {
        next.tv_nsec -= 1'000'000'000;
        ++next.tv_sec;
      }
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    }
    const int64_t t0 = core::MonotonicNs();
    qa.Update(a[i], out);
    const int64_t t1 = core::MonotonicNs();
    qb.Update(b[i], out);
    const int64_t t2 = core::MonotonicNs();
    update.push_back(t1 - t0);
    update.push_back(t2 - t1);
    tick.push_back(t2 - t0);
    late += (t2 - t0) > 1'000'000;
  }
  json j;
  j["update_us"] = Stats(update);
  j["tick_us"] = Stats(tick);
  j["ticks_over_1ms"] = late;
  j["paced_1khz"] = paced;
  return j;
}

std::string CpuModel() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown";
}

int Run(int argc, char** argv) {
  CLI::App app{"collision_bench: contact-update timing on the Table 2.3 meshes"};
  std::string json_path;
  std::size_t samples = 20000;
  double paced_seconds = 10.0;
  unsigned seed = 1;
  app.add_option("--json", json_path, "write the results to this JSON file")->required();
  app.add_option("--samples", samples, "poses per path and per user (1 kHz samples)")
      ->check(CLI::Range(std::size_t{1000}, std::size_t{10'000'000}));
  app.add_option("--paced-seconds", paced_seconds,
                 "length of the two-user run paced at 1 kHz (0 = skip)")
      ->check(CLI::Range(0.0, 600.0));
  app.add_option("--seed", seed, "seed of the pose jitter");
  std::vector<std::string> bv_names = {"obbrss", "rss", "obb"};
  app.add_option("--bv", bv_names,
                 "bounding volumes to compare (obbrss first is the default; rss is ~1000x slower "
                 "with FCL 0.7 and takes ~3 of the 4 minutes)")
      ->delimiter(',');
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : core::kExitUsage;
  }

  json result;
  result["machine"]["cpu"] = CpuModel();
  result["samples"] = samples;
  json per_bv;
  std::vector<BoundingVolume> bvs;
  for (const auto& name : bv_names) bvs.push_back(ParseBoundingVolume(name));
  if (std::find(bvs.begin(), bvs.end(), BoundingVolume::kOBBRSS) == bvs.end()) {
    throw core::InputError("--bv must include obbrss (the default, reported at top level)");
  }
  for (BoundingVolume bv : bvs) {
    CollisionWorldConfig wc;
    wc.bounding_volume = bv;
    const int64_t b0 = core::MonotonicNs();
    const auto world = CollisionWorld::CreateDefault(wc);
    const double build_ms = 1e-6 * static_cast<double>(core::MonotonicNs() - b0);
    ContactQuery probe(world);
    const Site top = FindSite(probe, Vector3d(0.1, 0.2, 1.0));
    const Site side = FindSite(probe, Vector3d(1.0, -0.3, 0.2));
    const auto path_a = ScriptedPath(top, samples, seed);
    const auto path_b = ScriptedPath(side, samples, seed + 1);
    const auto random = RandomNearSurface(world->ObjectMesh(0), samples, seed + 2);

    const Timings t = RunPath(world, path_a);
    json j;
    j["world_build_ms"] = build_ms;
    j["collision_query_us"] = Stats(t.update);
    j["collision_query_casting_us"] = Stats(t.update_casting);
    j["broadphase_fcl_us"] = Stats(t.broadphase);
    j["ray_exact_us"] = Stats(t.ray);
    j["candidates"] = Stats(t.candidates);
    j["tool_body_collide_us"] = Stats(t.body);
    j["path_states"] = {
        {"contact_started", t.contact_started}, {"drilling", t.drilling}, {"free", t.free}};
    j["random_near_contact_us"] = RandomNear(world, random);
    j["two_users_interleaved"] = TwoUsers(world, path_a, path_b, false);
    per_bv[BoundingVolumeName(bv)] = j;
    std::printf(
        "%-7s build %6.1f ms | update p50 %5.2f p99 %6.2f max %7.1f us | casting p50 "
        "%5.2f p99 %6.2f | fcl p50 %5.2f p99 %6.2f | ray p50 %4.2f p99 %5.2f | body p50 "
        "%5.2f p99 %6.2f | random p50 %5.2f p99 %6.2f us\n",
        BoundingVolumeName(bv), build_ms, j["collision_query_us"]["p50"].get<double>(),
        j["collision_query_us"]["p99"].get<double>(), j["collision_query_us"]["max"].get<double>(),
        j["collision_query_casting_us"]["p50"].get<double>(),
        j["collision_query_casting_us"]["p99"].get<double>(),
        j["broadphase_fcl_us"]["p50"].get<double>(), j["broadphase_fcl_us"]["p99"].get<double>(),
        j["ray_exact_us"]["p50"].get<double>(), j["ray_exact_us"]["p99"].get<double>(),
        j["tool_body_collide_us"]["p50"].get<double>(),
        j["tool_body_collide_us"]["p99"].get<double>(),
        j["random_near_contact_us"]["p50"].get<double>(),
        j["random_near_contact_us"]["p99"].get<double>());
    if (bv == BoundingVolume::kOBBRSS && paced_seconds > 0.0) {
      const std::size_t n = static_cast<std::size_t>(paced_seconds * 1000.0);
      const auto pa = ScriptedPath(top, n, seed + 3), pb = ScriptedPath(side, n, seed + 4);
      per_bv["obbrss"]["two_users_paced_1khz"] = TwoUsers(world, pa, pb, true);
      const json& p = per_bv["obbrss"]["two_users_paced_1khz"];
      std::printf(
          "obbrss two users paced 1 kHz (%zu ticks): update p50 %.2f p99 %.2f max %.1f us,"
          " tick p99 %.2f us, ticks over 1 ms: %zu\n",
          n, p["update_us"]["p50"].get<double>(), p["update_us"]["p99"].get<double>(),
          p["update_us"]["max"].get<double>(), p["tick_us"]["p99"].get<double>(),
          p["ticks_over_1ms"].get<std::size_t>());
    }
  }
  // Top-level keys: the default BV (OBBRSS).
  const json& d = per_bv["obbrss"];
  result["bounding_volume"] = "obbrss";
  for (const char* key : {"collision_query_us", "collision_query_casting_us", "broadphase_fcl_us",
                          "ray_exact_us", "tool_body_collide_us", "random_near_contact_us",
                          "two_users_interleaved", "two_users_paced_1khz"}) {
    if (d.contains(key)) result[key] = d[key];
  }
  result["bv_comparison"] = per_bv;
  result["target"] = {{"collision_query_p99_us_max", 50.0},
                      {"met", d["collision_query_us"]["p99"].get<double>() <= 50.0 &&
                                  d["random_near_contact_us"]["p99"].get<double>() <= 50.0}};
  std::ofstream f(json_path);
  if (!f) throw core::InputError("--json '" + json_path + "': cannot open for writing");
  f << result.dump(2) << "\n";
  std::printf("wrote %s\n", json_path.c_str());
  return 0;
}

}  // namespace
}  // namespace hvt::collision

int main(int argc, char** argv) {
  try {
    return hvt::collision::Run(argc, argv);
  } catch (const hvt::core::InputError& e) {
    std::fprintf(stderr, "collision_bench: %s\n", e.what());
    return hvt::core::kExitUsage;
  }
}
