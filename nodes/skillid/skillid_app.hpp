#pragma once
/// skillid: hybrid identification of trainer skill from the command line (thesis Ch. 3).
///   skillid identify --input FILE.csv --output-column f --regressors xdd,xd,x,1
///                    --method wkm|ssimp|kmeans --states N|auto [...] --out model.json
///   skillid simulate --model model.json --velocity FILE.csv --out f.csv
///   skillid report   --model model.json --input FILE.csv
/// The logic lives here so that tests can call it in-process; main() only forwards.

#include <ostream>

namespace hvt::skillid {

/// Runs the tool. Returns 0 on success (and for --help), core::kExitUsage (2) for a usage or
/// input error after printing one line "skillid: <message>" to `err`, 1 for an internal error.
int RunSkillid(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace hvt::skillid
