#include "hvt/identification/internal/fuzz_entry.hpp"

#include <string_view>

#include "hvt/core/error.hpp"
#include "hvt/identification/csv.hpp"
#include "hvt/identification/record.hpp"
#include "hvt/identification/regression.hpp"

namespace hvt::identification::internal {

int FuzzCsvEntry(const uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  CsvTable table;
  try {
    table = ParseCsv(text, "fuzz.csv");
  } catch (const core::InputError&) {
    return 1;
  }
  HVT_DEMAND(!table.header.empty() && table.rows() > 0, "accepted table without data");
  for (const auto& col : table.columns) {
    HVT_DEMAND(col.size() == table.rows(), "ragged table accepted");
  }
  int rejected = 0;
  static const std::vector<std::vector<std::string>> kSets = {
      {"xdd", "xd", "x", "1"}, {"xd", "x", "1"}, {"x", "1"}};
  for (const auto& set : kSets) {
    RegressionConfig rc;
    rc.regressors = set;
    rc.derivative.half_window = 2;
    try {
      const Regression r = BuildRegression(table, rc);
      HVT_DEMAND(r.X.rows() == static_cast<Eigen::Index>(table.rows()), "row count");
      // Large finite inputs may overflow in derivatives; that is data, not a crash, but the
      // parser itself must never let a non-finite cell through.
      HVT_DEMAND(r.y.allFinite(), "non-finite output accepted");
    } catch (const core::InputError&) {
      ++rejected;
    }
  }
  // The same table as a haptic_node record (most are refused for a missing column).
  for (const char* force : {"measured", "rendered"}) {
    RecordOptions o;
    o.force = force;
    o.time = force[0] == 'm' ? "clock" : "ticks";
    try {
      const RecordTrial tr = TrialFromRecord(table, o);
      HVT_DEMAND(tr.table.rows() == table.rows(), "record row count");
      const auto& t = tr.table.Column("t");
      for (std::size_t k = 1; k < t.size(); ++k) HVT_DEMAND(t[k] > t[k - 1], "record time order");
    } catch (const core::InputError&) {
    }
  }
  return rejected == static_cast<int>(kSets.size()) ? 1 : 0;
}

}  // namespace hvt::identification::internal
