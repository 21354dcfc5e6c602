#pragma once
/// Child processes for benchmarks and integration tests: spawn with output to a file, wait
/// with a deadline. Not for real-time code.
#include <sys/types.h>

#include <string>
#include <vector>

namespace hvt::proc {

struct Child {
  pid_t pid = -1;
  std::string name;
};

/// Starts argv[0] (searched in PATH if it has no '/') with stdout+stderr to `log_path`.
/// Throws std::runtime_error naming the program if it cannot be started.
Child Spawn(const std::vector<std::string>& argv, const std::string& log_path,
            const std::vector<std::string>& extra_env = {});

/// Waits for the child until `timeout_s`; then SIGTERM, 2 s later SIGKILL. Returns the exit
/// status (128+signal when killed by a signal, -1 when it had to be killed for the timeout).
int WaitFor(Child& c, double timeout_s);

/// Path of a sibling executable of this one in the build or install tree, else `name` (PATH).
std::string FindSibling(const std::string& name);

std::string ReadFile(const std::string& path);

}  // namespace hvt::proc
