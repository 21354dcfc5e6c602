# ctest script: runs one libFuzzer target for SECONDS seconds (fixed seed) on a copy of its
# seed corpus, so that new corpus entries never land in the source tree. A crash, sanitizer
# report, timeout or leak fails the test; the reproducer is left in OUT_DIR.
# Inputs: BINARY, CORPUS, OUT_DIR, SECONDS.
if(NOT EXISTS "${BINARY}")
  message("HVT_SKIP: ${BINARY} was not built (no clang or libFuzzer runtime)")
  return()
endif()
set(work "${OUT_DIR}/corpus")
file(REMOVE_RECURSE "${work}")
file(MAKE_DIRECTORY "${work}")
file(COPY "${CORPUS}/" DESTINATION "${work}")
execute_process(
  COMMAND ${CMAKE_COMMAND} -E env "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_LIST_DIR}/lsan.supp"
          "${BINARY}" -max_total_time=${SECONDS} -seed=1 -max_len=4096 -timeout=10
          -rss_limit_mb=1024 "-artifact_prefix=${OUT_DIR}/" "${work}"
  RESULT_VARIABLE run_rc OUTPUT_VARIABLE run_out ERROR_VARIABLE run_err)
string(REGEX MATCH "#[0-9]+[ \t]+DONE[^\n]*" done_line "${run_err}")
message("libFuzzer: ${done_line}")
if(NOT run_rc EQUAL 0)
  message(FATAL_ERROR "libFuzzer found a failure (rc ${run_rc}):\n${run_err}")
endif()
