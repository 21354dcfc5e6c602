#pragma once
/// Command-line conventions shared by every node: CLI11 parsing where any usage error is one
/// stderr line and exit code 2, and a guard that maps core::InputError to exit code 2 and any
/// other exception to exit code 1 — never a crash, never a stack trace.

#include <arpa/inet.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <functional>
#include <string>

#include "hvt/core/error.hpp"
#include "hvt/core/input_file.hpp"
#include "hvt/core/messages.hpp"

namespace hvt::cli {

/// A number in [lo, hi] — and finite: CLI::Range lets NaN through (every comparison with NaN
/// is false), so every floating-point flag uses this one. `unit` is shown in the message.
inline CLI::Validator FiniteRange(double lo, double hi, const std::string& unit = "") {
  const std::string range = "[" + core::FormatNumber(lo) + ", " + core::FormatNumber(hi) + "]" +
                            (unit.empty() ? "" : " " + unit);
  return CLI::Validator(
      [lo, hi, range](std::string& in) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(in.c_str(), &end);
        if (end == in.c_str() || *end != '\0') return "'" + in + "' is not a number";
        if (!std::isfinite(v)) return "'" + in + "' is not finite; accepted: " + range;
        if (v < lo || v > hi) return in + " is outside " + range;
        return "";
      },
      range);
}

/// A run time in seconds: 0 (= until SIGINT/SIGTERM) or a finite value in
/// [min_s, max_s] — so that nan, inf, 1e300 and 0.0001 are refused with one line.
inline CLI::Validator DurationSeconds(double min_s, double max_s = 30.0 * 86400.0) {
  const std::string range = "0 (until SIGINT) or [" + core::FormatNumber(min_s) + ", " +
                            core::FormatNumber(max_s) + "] s";
  return CLI::Validator(
      [min_s, max_s, range](std::string& in) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(in.c_str(), &end);
        if (end == in.c_str() || *end != '\0') return "'" + in + "' is not a number";
        if (v == 0.0) return "";
        if (!std::isfinite(v) || v < min_s || v > max_s) {
          return "'" + in + "' is not a usable duration; accepted: " + range;
        }
        return "";
      },
      range);
}

/// A user name (core::IsValidUserName): 1-15 characters of [A-Za-z0-9_-]. `allow_empty`
/// for an optional name (--peer: none = a node alone).
inline CLI::Validator UserName(bool allow_empty = false) {
  return CLI::Validator(
      [allow_empty](std::string& in) -> std::string {
        if (in.empty() && allow_empty) return "";
        if (core::IsValidUserName(in)) return "";
        return "'" + core::Printable(in) + "' is not a user name; accepted: " + core::kUserNameRule;
      },
      "NAME");
}

/// An IPv4 address in dotted form that this process may listen on (0.0.0.0 = every
/// interface); inet_pton decides, so 999.1.1.1 and names are refused.
inline CLI::Validator Ipv4Address() {
  return CLI::Validator(
      [](std::string& in) -> std::string {
        in_addr a{};
        if (inet_pton(AF_INET, in.c_str(), &a) == 1) return "";
        return "'" + core::Printable(in) +
               "' is not an IPv4 address; accepted: a dotted address such as 127.0.0.1, or "
               "0.0.0.0 for every interface";
      },
      "ADDR");
}

/// A non-negative decimal integer (for unsigned options such as --seed: CLI11 would wrap
/// "-5" around to 18446744073709551611).
inline CLI::Validator NonNegativeInteger() {
  return CLI::Validator(
      [](std::string& in) -> std::string {
        if (in.empty() || in.find_first_not_of("0123456789") != std::string::npos) {
          return "'" + core::Printable(in) + "' is not a non-negative integer";
        }
        return "";
      },
      "UINT");
}

/// An integer in [lo, hi], refusing what is not a decimal integer.
inline CLI::Validator IntRange(long long lo, long long hi, const std::string& meaning = "") {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]" +
                            (meaning.empty() ? "" : " (" + meaning + ")");
  return CLI::Validator(
      [lo, hi, range](std::string& in) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(in.c_str(), &end, 10);
        if (end == in.c_str() || *end != '\0' || errno == ERANGE) {
          return "'" + core::Printable(in) + "' is not an integer; accepted: " + range;
        }
        if (v < lo || v > hi) return in + " is outside " + range;
        return "";
      },
      range);
}

/// A CPU index this machine has (for --cpu); -1 = any.
inline CLI::Validator CpuIndex() {
  return CLI::Validator(
      [](std::string& in) -> std::string {
        char* end = nullptr;
        const long v = std::strtol(in.c_str(), &end, 10);
        if (end == in.c_str() || *end != '\0') return "'" + in + "' is not an integer";
        const long n = sysconf(_SC_NPROCESSORS_ONLN);
        if (v == -1) return "";
        if (v < 0 || v >= n) {
          return "CPU " + in + " does not exist: this machine has CPUs 0-" + std::to_string(n - 1) +
                 " (or -1 = any)";
        }
        return "";
      },
      "CPU index or -1");
}

/// Checks before the run that `path` can be written (creates or truncates it), so that a bad
/// output path fails at start-up, not after a long run. Throws core::InputError naming `flag`.
inline void CheckWritable(const std::string& path, const std::string& flag) {
  if (path.empty()) return;
  std::FILE* f = std::fopen(path.c_str(), "a");
  if (!f) {
    throw core::InputError(flag + ": cannot write '" + path + "': " + std::strerror(errno));
  }
  std::fclose(f);
}

/// Parses argv. Returns -1 to continue; otherwise the exit code to return from main
/// (0 after --help, kExitUsage after a usage error, printed as "<prog>: <message>").
inline int Parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
    return -1;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s (see --help)\n", app.get_name().c_str(), e.what());
    return core::kExitUsage;
  }
}

/// Runs `body`, mapping exceptions to exit codes with one stderr line.
inline int Guarded(const std::string& prog, const std::function<int()>& body) {
  try {
    return body();
  } catch (const core::InputError& e) {
    std::fprintf(stderr, "%s: %s\n", prog.c_str(), e.what());
    return core::kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", prog.c_str(), e.what());
    return 1;
  }
}

}  // namespace hvt::cli
