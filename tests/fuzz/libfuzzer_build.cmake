# ctest script: configures one clang sub-build of the source tree with HVT_BUILD_FUZZERS=ON
# (libraries instrumented for libFuzzer, ASan and UBSan; no DDS vendor, no tests, no nodes
# beyond what the fuzzers link) and builds every fuzz target once (hvt_fuzzers). Incremental:
# a second run only rebuilds what changed. Prints "HVT_SKIP:" (the test's
# SKIP_REGULAR_EXPRESSION) when clang or its libFuzzer runtime is missing.
# Inputs: CLANG, CLANGXX, SOURCE_DIR, BINARY_DIR, GENERATOR, LAUNCHER (may be empty).
if(NOT CLANGXX OR NOT EXISTS "${CLANGXX}" OR NOT CLANG OR NOT EXISTS "${CLANG}")
  message("HVT_SKIP: clang/clang++ not found; install clang and libclang-rt-14-dev to run libFuzzer")
  return()
endif()
file(MAKE_DIRECTORY "${BINARY_DIR}")
# Probe the fuzzer runtime with an empty target first.
file(WRITE "${BINARY_DIR}/probe.cpp"
  "#include <cstdint>\n#include <cstddef>\nextern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n")
execute_process(COMMAND "${CLANGXX}" -fsanitize=fuzzer "${BINARY_DIR}/probe.cpp"
  -o "${BINARY_DIR}/probe" RESULT_VARIABLE probe_rc OUTPUT_QUIET ERROR_VARIABLE probe_err)
if(NOT probe_rc EQUAL 0)
  message("HVT_SKIP: clang++ cannot link -fsanitize=fuzzer (install libclang-rt-14-dev): ${probe_err}")
  return()
endif()
set(launcher "")
if(LAUNCHER)
  set(launcher -DCMAKE_C_COMPILER_LAUNCHER=${LAUNCHER} -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
# -O1 (as libFuzzer's documentation builds its targets) and line tables only: symbolized stack
# traces with file:line at 0.74 of -O2 -g's compile time (docs/measurements/build-time.md).
set(FUZZ_FLAGS "-O1 -gline-tables-only -DNDEBUG")
if(NOT EXISTS "${BINARY_DIR}/CMakeCache.txt")
  execute_process(
    COMMAND ${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${BINARY_DIR}" -G "${GENERATOR}"
      -DCMAKE_C_COMPILER=${CLANG} -DCMAKE_CXX_COMPILER=${CLANGXX} ${launcher}
      -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_C_FLAGS_RELWITHDEBINFO=${FUZZ_FLAGS}"
      "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=${FUZZ_FLAGS}" -DHVT_BUILD_FUZZERS=ON -DHVT_BUILD_TESTS=OFF
      -DHVT_BUILD_BENCHMARKS=OFF -DHVT_WITH_FASTDDS=OFF -DHVT_WITH_CYCLONEDDS=OFF
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    file(REMOVE "${BINARY_DIR}/CMakeCache.txt")
    message(FATAL_ERROR "configuring the libFuzzer sub-build failed:\n${out}\n${err}")
  endif()
endif()
cmake_host_system_information(RESULT jobs QUERY NUMBER_OF_LOGICAL_CORES)
execute_process(COMMAND ${CMAKE_COMMAND} --build "${BINARY_DIR}" --target hvt_fuzzers -j ${jobs}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the libFuzzer targets failed:\n${out}\n${err}")
endif()
message("libFuzzer targets built in ${BINARY_DIR}")
