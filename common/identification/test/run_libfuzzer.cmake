# ctest script: builds the CSV libFuzzer target with clang++ and runs it for SECONDS seconds on
# a copy of the corpus. Prints "HVT_SKIP:" (the test's SKIP_REGULAR_EXPRESSION) when clang++
# or its libFuzzer runtime is not installed, so the test is skipped instead of failing.
# Inputs: CLANGXX, OUT_DIR, FUZZ_SOURCE, LIB_SOURCES, INCLUDES, CORPUS, SECONDS.
if(NOT CLANGXX OR NOT EXISTS "${CLANGXX}")
  message("HVT_SKIP: clang++ not found; install clang and libclang-rt-14-dev to run libFuzzer")
  return()
endif()
string(REPLACE "|" ";" LIB_SOURCES "${LIB_SOURCES}")
string(REPLACE "|" ";" INCLUDES "${INCLUDES}")
file(MAKE_DIRECTORY "${OUT_DIR}")
# Probe the fuzzer runtime with an empty target first.
file(WRITE "${OUT_DIR}/probe.cpp"
  "#include <cstdint>\n#include <cstddef>\nextern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n")
execute_process(COMMAND "${CLANGXX}" -fsanitize=fuzzer "${OUT_DIR}/probe.cpp" -o "${OUT_DIR}/probe"
  RESULT_VARIABLE probe_rc OUTPUT_QUIET ERROR_VARIABLE probe_err)
if(NOT probe_rc EQUAL 0)
  message("HVT_SKIP: clang++ cannot link -fsanitize=fuzzer (install libclang-rt-14-dev): ${probe_err}")
  return()
endif()
set(inc_flags "")
foreach(dir IN LISTS INCLUDES)
  list(APPEND inc_flags "-I${dir}")
endforeach()
set(binary "${OUT_DIR}/identification_csv_fuzz")
# Rebuild only when a source or header is newer than the binary.
set(stale TRUE)
if(EXISTS "${binary}")
  set(stale FALSE)
  file(GLOB_RECURSE headers "${CMAKE_CURRENT_LIST_DIR}/../include/*.hpp")
  foreach(src IN LISTS LIB_SOURCES headers FUZZ_SOURCE)
    if("${src}" IS_NEWER_THAN "${binary}")
      set(stale TRUE)
    endif()
  endforeach()
endif()
if(stale)
execute_process(
  COMMAND "${CLANGXX}" -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined
          -fno-sanitize-recover=undefined ${inc_flags} "${FUZZ_SOURCE}" ${LIB_SOURCES}
          -o "${binary}"
  RESULT_VARIABLE build_rc OUTPUT_VARIABLE build_out ERROR_VARIABLE build_err)
if(NOT build_rc EQUAL 0)
  message(FATAL_ERROR "building the libFuzzer target failed:\n${build_out}\n${build_err}")
endif()
endif()
# Work on a copy so that new corpus entries never land in the source tree.
set(work "${OUT_DIR}/corpus")
file(REMOVE_RECURSE "${work}")
file(COPY "${CORPUS}/" DESTINATION "${work}")
execute_process(
  COMMAND "${binary}" -max_total_time=${SECONDS} -seed=1 -max_len=4096 -timeout=10
          -rss_limit_mb=1024 "-artifact_prefix=${OUT_DIR}/" "${work}"
  RESULT_VARIABLE run_rc OUTPUT_VARIABLE run_out ERROR_VARIABLE run_err)
string(REGEX MATCH "#[0-9]+[ \t]+DONE[^\n]*" done_line "${run_err}")
message("libFuzzer: ${done_line}")
if(NOT run_rc EQUAL 0)
  message(FATAL_ERROR "libFuzzer found a failure (rc ${run_rc}):\n${run_err}")
endif()
