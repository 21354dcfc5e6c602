// libFuzzer target for the identification CSV reader (and the regression built from it).
// Build: cmake -DHVT_BUILD_FUZZERS=ON with CXX=clang++, or the ctest fuzz_libfuzzer_build.
// Run:   ./csv_fuzz common/domain/identification/test/testdata/fuzz_corpus
#include <cstddef>
#include <cstdint>

#include "hvt/identification/internal/fuzz_entry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  hvt::identification::internal::FuzzCsvEntry(data, size);
  return 0;
}
