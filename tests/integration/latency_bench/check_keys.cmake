# Runs latency_bench briefly and checks the JSON keys the issue names.
execute_process(COMMAND ${BENCH} --duration 2 --pairs cyclonedds_cyclonedds --no-rt --quiet --json ${OUT}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "latency_bench failed (${rc}): ${out} ${err}")
endif()
file(READ ${OUT} j)
foreach(path
    "pairs;cyclonedds_cyclonedds;oneway_us;p50" "pairs;cyclonedds_cyclonedds;oneway_us;p90"
    "pairs;cyclonedds_cyclonedds;oneway_us;p99" "pairs;cyclonedds_cyclonedds;oneway_us;p999"
    "pairs;cyclonedds_cyclonedds;oneway_us;max" "pairs;cyclonedds_cyclonedds;age_at_use_us;p50"
    "pairs;cyclonedds_cyclonedds;age_at_use_us;p99" "pairs;cyclonedds_cyclonedds;age_at_use_us;max"
    "pairs;cyclonedds_cyclonedds;period_jitter_us;p50" "pairs;cyclonedds_cyclonedds;period_jitter_us;p99"
    "pairs;cyclonedds_cyclonedds;period_jitter_us;max" "pairs;cyclonedds_cyclonedds;missed_deadlines"
    "pairs;cyclonedds_cyclonedds;lost" "pairs;cyclonedds_cyclonedds;loop_allocations")
  string(JSON v ERROR_VARIABLE e GET "${j}" ${path})
  if(e)
    message(FATAL_ERROR "missing key ${path}: ${e}")
  endif()
endforeach()
string(JSON allocs GET "${j}" pairs cyclonedds_cyclonedds loop_allocations)
if(NOT allocs EQUAL 0)
  message(FATAL_ERROR "loop allocations: ${allocs}")
endif()
message(STATUS "latency_bench smoke: all keys present")
