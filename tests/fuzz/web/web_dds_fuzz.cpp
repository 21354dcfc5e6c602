// libFuzzer target: DDS user names and numbers → the console's and vr_server's JSON
// (entry point and checks: tests/fuzz/fuzz_entries.hpp). Build and run: see README.md, "Tests"
// (ctest -R fuzz_libfuzzer, or the sub-build by hand).
#include <cstddef>
#include <cstdint>

#include "fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  hvt::fuzz::FuzzWebDdsStrings(data, size);
  return 0;
}
