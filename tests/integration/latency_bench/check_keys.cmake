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
# --baseline: ddsperf brackets the pairs (before, after), cyclictest, the target ratios.
execute_process(COMMAND ${BENCH} --duration 1 --pairs cyclonedds_cyclonedds --no-rt --quiet
                        --baseline --json ${OUT}.baseline.json
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "latency_bench --baseline failed (${rc}): ${out} ${err}")
endif()
file(READ ${OUT}.baseline.json j)
foreach(path "baseline;ddsperf_rtt_us;p50" "baseline;ddsperf_rtt_us;before;p50"
    "baseline;ddsperf_rtt_us;after;p50" "baseline;cyclictest_us;over_1ms" "ratio_p50" "ratio_p99")
  string(JSON v ERROR_VARIABLE e GET "${j}" ${path})
  if(e)
    message(FATAL_ERROR "--baseline: missing key ${path}: ${e}")
  endif()
endforeach()
# --vr-server: vr_server answers both users' poses; the contact round trip is reported.
execute_process(COMMAND ${BENCH} --duration 1 --pairs cyclonedds_cyclonedds --no-rt --quiet
                        --vr-server --json ${OUT}.vr.json
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "latency_bench --vr-server failed (${rc}): ${out} ${err}")
endif()
file(READ ${OUT}.vr.json j)
foreach(path "contact_latency_us;p99" "pairs;cyclonedds_cyclonedds;contact_latency_us;p50"
    "pairs;cyclonedds_cyclonedds;vr_server;query_us;p99")
  string(JSON v ERROR_VARIABLE e GET "${j}" ${path})
  if(e)
    message(FATAL_ERROR "--vr-server: missing key ${path}: ${e}")
  endif()
endforeach()
message(STATUS "latency_bench smoke: all keys present")
