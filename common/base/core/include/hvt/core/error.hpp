#pragma once
/// Errors caused by the user: bad flags, bad files, bad values. `main` turns an InputError
/// into one stderr line and exit code 2 (kExitUsage). Invariant violations use HVT_DEMAND.

#include <stdexcept>
#include <string>

namespace hvt::core {

inline constexpr int kExitUsage = 2;

/// Thrown for any problem with user input (flags, configuration, data files). The message
/// names the file/row/field/flag and the accepted values.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A number for an error message: shortest form, "nan"/"inf" spelled out.
std::string FormatNumber(double v);

[[noreturn]] void DemandFailed(const char* condition, const char* file, int line,
                               const std::string& message);

}  // namespace hvt::core

/// Always-on invariant check (also in release builds). Not for real-time code.
#define HVT_DEMAND(cond, msg)                                                 \
  do {                                                                        \
    if (!(cond)) ::hvt::core::DemandFailed(#cond, __FILE__, __LINE__, (msg)); \
  } while (0)
