// libFuzzer target: raw HTTP and WebSocket bytes → the trainer console's real web server on a port
// (entry point and checks: tests/fuzz/fuzz_entries.hpp). Build and run: see README.md, "Tests"
// (ctest -R fuzz_libfuzzer, or the sub-build by hand).
#include <cstddef>
#include <cstdint>

#include "fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  hvt::fuzz::FuzzWebRequest(data, size);
  return 0;
}
