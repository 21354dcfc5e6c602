#pragma once
/// Command-line conventions shared by every node: CLI11 parsing where any usage error is one
/// stderr line and exit code 2, and a guard that maps core::InputError to exit code 2 and any
/// other exception to exit code 1 — never a crash, never a stack trace.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <functional>
#include <string>

#include "hvt/core/error.hpp"

namespace hvt::cli {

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
