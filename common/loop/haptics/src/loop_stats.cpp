#include "hvt/haptics/loop_stats.hpp"

namespace hvt::haptics {

uint64_t LoopStats::TotalRejected() const noexcept {
  uint64_t n = 0;
  for (const auto& r : rejected) n += r.load(std::memory_order_relaxed);
  return n;
}

namespace {
nlohmann::json Percentiles(const rt::Histogram& h, bool full) {
  nlohmann::json j;
  j["p50"] = h.PercentileUs(0.50);
  if (full) j["p90"] = h.PercentileUs(0.90);
  j["p99"] = h.PercentileUs(0.99);
  if (full) j["p999"] = h.PercentileUs(0.999);
  j["max"] = h.max_us();
  j["mean"] = h.mean_us();
  j["count"] = h.count();
  // Sparse histogram [[µs, count], ...] plus the exact max, so that runs can be merged.
  nlohmann::json bins = nlohmann::json::array();
  h.ForEachBin([&](int64_t us, uint64_t n) { bins.push_back({us, n}); });
  j["histogram"] = bins;
  j["max_ns"] = h.max_ns();
  return j;
}
}  // namespace

nlohmann::json LoopStats::ToJson() const {
  nlohmann::json j;
  j["oneway_us"] = Percentiles(oneway, true);
  j["age_at_use_us"] = Percentiles(age_at_use, false);
  j["period_us"] = Percentiles(period, false);
  j["period_jitter_us"] = Percentiles(jitter, false);
  j["tick_work_us"] = Percentiles(tick_work, false);
  j["contact_latency_us"] = Percentiles(contact_latency, false);
  j["contacts"] = contacts.load();
  j["contacts_rejected"] = contacts_rejected.load();
  j["ticks"] = ticks;
  j["missed_deadlines"] = missed_deadlines;
  j["received"] = received.load();
  j["lost"] = lost.load();
  j["stale"] = stale;
  j["fresh"] = fresh;
  nlohmann::json rej;
  for (std::size_t i = 1; i < rejected.size(); ++i) {
    rej[RejectionName(static_cast<Rejection>(i))] = rejected[i].load();
  }
  j["rejected"] = rej;
  j["rejected_total"] = TotalRejected();
  j["loop_allocations"] = allocations_counted ? nlohmann::json(loop_allocations) : nlohmann::json();
  j["write_allocations"] =
      allocations_counted ? nlohmann::json(write_allocations) : nlohmann::json();
  j["match_allocations"] =
      allocations_counted ? nlohmann::json(match_allocations) : nlohmann::json();
  if (!loop_allocation_sites.empty()) j["loop_allocation_sites"] = loop_allocation_sites;
  return j;
}

}  // namespace hvt::haptics
