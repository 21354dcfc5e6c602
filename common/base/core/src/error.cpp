#include "hvt/core/error.hpp"

#include <sstream>

namespace hvt::core {

std::string FormatNumber(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;  // prints nan / inf / -inf for the non-finite values
  return os.str();
}

void DemandFailed(const char* condition, const char* file, int line, const std::string& message) {
  std::ostringstream os;
  os << "internal invariant failed: " << condition << " at " << file << ":" << line << ": "
     << message;
  throw std::logic_error(os.str());
}

}  // namespace hvt::core
