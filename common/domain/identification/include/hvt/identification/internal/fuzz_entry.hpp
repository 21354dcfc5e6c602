#pragma once
/// Internal: the CSV fuzz entry point shared by the libFuzzer target (tests/fuzz/identification)
/// and the g++ corpus/mutation test. Parses the bytes as a trial CSV and, if that succeeds,
/// builds the regression (derivatives included) for every plausible regressor set. Returns
/// normally on valid input and on core::InputError; anything else (a crash, another exception,
/// a non-finite regression value) is a bug.

#include <cstddef>
#include <cstdint>

namespace hvt::identification::internal {

/// Returns 0 if the input was accepted, 1 if it was rejected with core::InputError.
int FuzzCsvEntry(const uint8_t* data, std::size_t size);

}  // namespace hvt::identification::internal
